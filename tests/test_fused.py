"""The fused render-and-measure pass (rust/quad.rs raw_moments_rendered, sim/fused.py): the
moments of a scene without its image are the moments of its image, bit for bit, on the AVX-512
quad path and on the fallback (another weight, another principal point, a lower SIMD level:
.ci/run runs this file at each), and a simulated run does not depend on the path."""

from __future__ import annotations

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.app import scenes
from photomoments.weights import PolynomialWeight

CAM = pm.Camera.default()
#: The principal point off the half-pixel grid: the moments fold no rows, no quad path.
OFF_GRID = pm.Camera(640, 480, 800.0, 790.0, 321.3, 238.6)
ODD = pm.Camera(161, 97, 200.0, 200.0, 80.0, 48.0)

TEXTURE = (np.random.default_rng(3).random((120, 160)) * 255).astype(np.float32)

# Fronto-parallel and magnified; tilted; past the texture's edge; far (minified: level blends).
POSES = [
    sim.pose((0.0, 0.0, 1.0)),
    sim.pose((0.02, -0.03, 1.1), (8, -12, 25)),
    sim.pose((0.5, 0.3, 0.9), (0, 0, -40)),
    sim.pose((0.01, 0.02, 6.0), (5, 3, 10)),
]


def weights(cam):
    return {
        "radial a=650": pm.RadialWeight(a=650.0),
        "uniform": None,
        "radial default": pm.RadialWeight.for_camera(cam),
        # Odd in x: not the same at (±x, ±y), so the quad path does not apply.
        "asymmetric": PolynomialWeight({(0, 0): 1.0, (1, 0): 0.3}),
    }


@pytest.mark.parametrize("cam", [CAM, OFF_GRID, ODD], ids=["default", "off-grid", "odd"])
@pytest.mark.parametrize("k", range(len(POSES)))
@pytest.mark.parametrize("antialias", [True, False])
def test_scene_moments_are_the_moments_of_the_rendered_image(cam, k, antialias):
    scene = sim.PlanarScene(TEXTURE, 1.6, background=9.0, antialias=antialias)
    for name, w in weights(cam).items():
        for order in (3, 8):
            engine = pm.MomentEngine(cam, order, w, warn_border=False)
            expected = engine.moments(scene.render(cam, POSES[k]))
            got = scene.moments(engine, POSES[k])
            assert got.dtype == np.float64 and got.shape == expected.shape
            assert np.array_equal(got, expected), (name, order, np.abs(got - expected).max())


def test_which_pass_the_cases_take():
    """The cases above cover both passes: the quad path (the default camera, a weight even in
    x and y) where the SIMD level is AVX-512, the fallback for the others."""
    fast = pm.simd_level() == "avx512"
    for cam, expected in ((CAM, fast), (OFF_GRID, False), (ODD, fast)):
        for name, w in weights(cam).items():
            kernel = pm.MomentEngine(cam, 8, w, warn_border=False)._kernel
            assert kernel.fast_path == (expected and name != "asymmetric"), (cam, name)


def test_blur_and_the_opencv_renderer_measure_their_image():
    for scene in (
        sim.PlanarScene(TEXTURE, 1.6, blur=0.8),
        sim.PlanarScene(TEXTURE, 1.6, renderer="opencv"),
    ):
        engine = pm.MomentEngine(CAM, 8, pm.RadialWeight(a=650.0), warn_border=False)
        assert np.array_equal(scene.moments(engine, POSES[1]), engine.moments(scene.render(CAM, POSES[1])))


def test_bad_input_to_scene_moments():
    scene = sim.PlanarScene(TEXTURE, 1.6)
    with pytest.raises(TypeError, match=r"engine must be a photomoments\.MomentEngine"):
        scene.moments(CAM, POSES[0])
    engine = pm.MomentEngine(CAM, 8)
    with pytest.raises(ValueError, match="behind the scene plane"):
        scene.moments(engine, sim.pose((0.0, 0.0, -1.0)))
    with pytest.raises(ValueError, match="g must be 3x3"):
        engine._kernel.plane_moments(scene._mipmap(), np.eye(2))
    with pytest.raises(ValueError, match="homography must be finite"):
        engine._kernel.plane_moments(scene._mipmap(), np.full((3, 3), np.nan))


def _servo(dof, a=650.0, mask=None):
    scene = sim.PlanarScene(scenes.photograph(), 1.6, background=0.0)
    goal = sim.pose((0.0, 0.0, 1.0))
    feature = pm.MomentFeatures(CAM, dof=dof, weight=pm.RadialWeight(a=a), depth=1.0, mask=mask, warn_border=False)
    return pm.Servo(feature, scene.render(CAM, goal), gain=1.0), scene, goal


@pytest.mark.parametrize("dof", [4, 6])
def test_a_simulated_run_is_the_same_on_both_paths(dof):
    servo, scene, goal = _servo(dof)
    start = sim.pose((0.03, -0.02, 1.1), (0, 0, 8)) if dof == 4 else sim.pose((0.01, -0.01, 1.03), (1, -1, 3))
    runs = [sim.simulate(servo, scene, start, goal, iterations=40, dt=0.1, fused=f) for f in (True, False)]
    assert runs[0].iterations == runs[1].iterations == 40
    for field in ("poses", "velocities", "errors", "error_norms"):
        assert np.array_equal(getattr(runs[0], field), getattr(runs[1], field)), field
    assert runs[0].statuses == runs[1].statuses
    assert runs[0].final_translation_error < 0.5 * np.linalg.norm(start[:3, 3] - goal[:3, 3])


def test_a_lost_target_stops_both_paths_alike():
    """The camera turned away from the plane: nothing of it in view, status lost on both."""
    servo, scene, goal = _servo(4)
    away = sim.pose((30.0, 0.0, 1.0))
    runs = [sim.simulate(servo, scene, away, goal, iterations=5, fused=f) for f in (True, False)]
    assert [str(r.status) for r in runs] == ["lost", "lost"]
    assert np.array_equal(runs[0].poses, runs[1].poses)


def test_features_that_need_the_pixels_keep_the_image_path():
    mask = np.ones(CAM.shape)
    mask[:40] = 0
    servo, scene, goal = _servo(4, mask=mask)
    assert not servo.feature.fusable
    assert sim.fused.fused_step(servo, scene) is None
    with pytest.raises(ValueError, match="raw, unmasked"):
        servo.feature.measure_moments(np.zeros((9, 9)), reference=servo.desired)
    plain, _, _ = _servo(4)
    assert sim.fused.fused_step(plain, scene) is not None
    assert sim.fused.fused_step(plain, sim.PlanarScene(TEXTURE, 1.6, renderer="opencv")) is not None
    lum = pm.Servo(pm.LuminanceFeature(CAM, depth=1.0), scene.render(CAM, goal))
    assert sim.fused.fused_step(lum, scene) is None


def test_bad_input_to_the_fused_entries():
    servo, scene, goal = _servo(4)
    with pytest.raises(TypeError, match="fused must be True or False"):
        sim.simulate(servo, scene, goal, goal, iterations=1, fused="yes")
    with pytest.raises(TypeError, match="reference must be a MomentMeasurement"):
        servo.feature.measure_moments(np.zeros((9, 9)), reference=None)
    with pytest.raises(TypeError, match="current must be a Measurement"):
        servo.step_measurement(np.zeros(4))
    lost = servo.step_measurement(None)
    assert str(lost.status) == "lost" and not lost.velocity.any()
    with pytest.raises(pm.TargetLost):
        servo.feature.measure_moments(np.zeros((9, 9)), reference=servo.desired)
