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
from photomoments.features.projection import LuminanceProjection
from photomoments.weights import PolynomialWeight

CAM = pm.Camera.default()
#: The principal point off the half-pixel grid: a radial weight is not the same at (±x, ±y)
#: on the pixels, so only the uniform weight takes the quad path.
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
    x and y; off the grid, the uniform weight only) where the SIMD level is AVX-512, the
    fallback for the others."""
    fast = pm.simd_level() == "avx512"
    for cam, even in (
        (CAM, {"radial a=650", "uniform", "radial default"}),
        (OFF_GRID, {"uniform"}),
        (ODD, {"radial a=650", "uniform", "radial default"}),
    ):
        for name, w in weights(cam).items():
            kernel = pm.MomentEngine(cam, 8, w, warn_border=False)._kernel
            assert kernel.fast_path == (fast and name in even), (cam, name)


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
    with pytest.raises(ValueError, match="unmasked"):
        servo.feature.measure_moments(np.zeros((9, 9)), reference=servo.desired)
    plain, _, _ = _servo(4)
    assert sim.fused.fused_step(plain, scene) is not None
    for other in (sim.PlanarScene(TEXTURE, 1.6, renderer="opencv"), sim.PlanarScene(TEXTURE, 1.6, blur=0.5)):
        assert not other.fusable and other.fused_source(CAM, goal) is None
        assert sim.fused.fused_step(plain, other) is None
    desired = scene.render(CAM, goal)
    for feature, interaction in (
        (pm.LuminanceFeature(CAM, depth=1.0), "current"),
        (pm.LuminanceFeature(CAM, depth=1.0), "mean"),
        (pm.LuminanceFeature(CAM, depth=1.0, robust="tukey"), "desired"),
        (pm.LuminanceFeature(CAM, depth=1.0, photometric="affine"), "desired"),
    ):
        assert sim.fused.fused_step(pm.Servo(feature, desired, interaction=interaction), scene) is None
    lum = pm.Servo(pm.LuminanceFeature(CAM, depth=1.0), desired)
    assert lum.feature.fusable and sim.fused.fused_step(lum, scene) is not None
    # A Servo that reads the images itself (it masks what stays still): the image path.
    masking = pm.OccluderMaskServo(pm.MomentFeatures(CAM, dof=4, depth=1.0), desired)
    assert masking.feature.fusable and sim.fused.fused_step(masking, scene) is None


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


@pytest.mark.parametrize("cam", [CAM, OFF_GRID, ODD], ids=["default", "off-grid", "odd"])
@pytest.mark.parametrize("stencil,border", [("5-point", 2), ("visp-7-tap", 10)])
def test_the_luminance_projection_is_the_projection_of_the_rendered_image(cam, stencil, border):
    scene = sim.PlanarScene(TEXTURE, 1.6, background=9.0)
    feature = pm.LuminanceFeature(cam, depth=1.0, stencil=stencil, border=border)
    desired = feature.measure(scene.render(cam, POSES[0]))
    native = feature._native(desired, (0.1, -0.2, 1.0))
    for cMo in POSES:
        expected = native.project(scene.render(cam, cMo))
        got = native.plane_project(*scene.fused_source(cam, cMo))
        assert np.array_equal(got[0], expected[0]) and got[1] == expected[1]


@pytest.mark.parametrize("dof", [4, 6])
def test_a_luminance_run_is_the_same_on_both_paths(dof):
    scene = sim.PlanarScene(scenes.photograph(), 1.6)
    goal = sim.pose((0.0, 0.0, 1.0))
    servo = pm.Servo(pm.LuminanceFeature(CAM, depth=1.0, dof=dof), scene.render(CAM, goal), gain=1.0)
    start = sim.pose((0.01, -0.01, 1.02), (0, 0, 2) if dof == 4 else (0.5, -0.5, 2))
    runs = [sim.simulate(servo, scene, start, goal, iterations=15, dt=0.5, fused=f) for f in (True, False)]
    for field in ("poses", "velocities", "errors", "error_norms"):
        assert np.array_equal(getattr(runs[0], field), getattr(runs[1], field)), field
    assert runs[0].error_norms[-1] < 0.5 * runs[0].error_norms[0]


def test_a_projection_serves_only_the_desired_interaction():
    scene = sim.PlanarScene(TEXTURE, 1.6)
    goal = sim.pose((0.0, 0.0, 1.0))
    feature = pm.LuminanceFeature(CAM, depth=1.0)
    desired = feature.measure(scene.render(CAM, goal))
    native = feature._native(desired, None)
    projection = LuminanceProjection(*native.plane_project(*scene.fused_source(CAM, POSES[1])), native)
    H, g, norm = feature.normal_equations(projection, desired, [(1.0, desired, None)])
    image = feature.measure(scene.render(CAM, POSES[1]), reference=desired)
    H2, g2, norm2 = feature.normal_equations(image, desired, [(1.0, desired, None)])
    assert np.array_equal(H, H2) and np.array_equal(g, g2) and norm == norm2
    with pytest.raises(ValueError, match="serves only"):
        feature.normal_equations(projection, desired, [(1.0, desired, (0.0, 0.0, 2.0))])  # another plane
    with pytest.raises(ValueError, match="serves only"):
        feature.normal_equations(projection, desired, [(0.5, desired, None), (0.5, desired, None)])
    robust = pm.LuminanceFeature(CAM, depth=1.0, robust="tukey")
    with pytest.raises(ValueError, match="serves only"):
        robust.normal_equations(projection, desired, [(1.0, desired, None)])
    with pytest.raises(ValueError, match="g must be 3x3"):
        native.plane_project(scene._mipmap(), np.eye(2))


SENSORS = [
    sim.Sensor(bits=8),
    sim.Sensor(bits=10, gain=1.3, offset=-0.05),
    sim.Sensor(bits=8, flicker=0.01, seed=3),
    sim.Sensor(occlusion=0.05, occlusion_value=0.7, seed=2),
    sim.Sensor(gain=0.6, offset=0.1),
    sim.Sensor(),
]


@pytest.mark.parametrize("k", range(len(SENSORS)))
def test_a_sensor_without_noise_is_applied_in_the_fused_pass(k):
    """Sensor.pixel_ops in the core (rust/pixel_ops.rs): the moments and the luminance sums of
    the captured image, bit for bit, in two frames (the flicker's gain changes with the frame)."""
    sensor, cam = SENSORS[k], CAM
    scene = sim.PlanarScene(scenes.photograph(), 1.6)
    engine = pm.MomentEngine(cam, 8, pm.RadialWeight(a=650.0), warn_border=False)
    feature = pm.LuminanceFeature(cam, depth=1.0)
    native = feature._native(feature.measure(scene.render(cam, POSES[0])), None)
    for frame in (1, 5):
        ops = sensor.pixel_ops(frame, cam.shape)
        assert ops is not None
        image = sensor.capture(scene.render(cam, POSES[1]), frame)
        src = scene.fused_source(cam, POSES[1])
        assert np.array_equal(engine._kernel.plane_moments(*src, ops.native()), engine.moments(image))
        got, expected = native.plane_project(*src, ops.native()), native.project(image)
        assert np.array_equal(got[0], expected[0]) and got[1] == expected[1]
    assert sim.Sensor(bits=8, noise=1 / 255).pixel_ops(1, cam.shape) is None


def test_a_run_through_a_quantizing_sensor_is_the_same_on_both_paths():
    servo, scene, goal = _servo(4)
    start = sim.pose((0.03, -0.02, 1.1), (0, 0, 8))
    for sensor in (sim.Sensor(bits=8, gain=1.2, offset=-0.02), sim.Sensor(bits=8, noise=1 / 255)):
        kw = dict(iterations=25, dt=0.1, sensor=sensor)
        runs = [sim.simulate(servo, scene, start, goal, fused=f, **kw) for f in (True, False)]
        for field in ("poses", "velocities", "errors", "error_norms"):
            assert np.array_equal(getattr(runs[0], field), getattr(runs[1], field)), (sensor, field)


def test_the_benchmarks_pixel_perturbations_in_the_fused_pass():
    from photomoments.app.bench.perturb import Perturbation

    scene = sim.PlanarScene(scenes.photograph(), 1.6)
    engine = pm.MomentEngine(CAM, 8, pm.RadialWeight(a=650.0), warn_border=False)
    src = scene.fused_source(CAM, POSES[1])
    image = scene.render(CAM, POSES[1])
    for text in ("none", "lighting:0.3", "occlusion:0.2", "depth:0.2", "sensor8:0"):
        run = Perturbation.parse(text).for_run(7)
        ops = run.pixel_ops(3, CAM.shape)
        assert ops is not None, text
        assert np.array_equal(engine._kernel.plane_moments(*src, ops.native()), engine.moments(run.current(image, 3)))
    for text in ("lights:1", "blur:1", "sensor8:1"):  # the image path: fields, filters, noise
        assert Perturbation.parse(text).for_run(7).pixel_ops(3, CAM.shape) is None, text


def test_the_invariant_moments_take_the_fused_pass_with_their_squares():
    """photometric="affine": the moments of I and of I² from one render (plane_moments_and_squares)
    are those of the captured image and its square, bit for bit; a lit run is the same on both
    paths."""
    scene = sim.PlanarScene(scenes.photograph(), 1.6)
    goal = sim.pose((0.0, 0.0, 1.0))
    feature = pm.MomentFeatures(CAM, dof=4, depth=1.0, photometric="affine")
    servo = pm.Servo(feature, scene.render(CAM, goal))
    assert feature.fusable and sim.fused.fused_step(servo, scene) is not None
    sensor = sim.Sensor(gain=1.3, offset=0.05, bits=10)
    ops = sensor.pixel_ops(1, CAM.shape)
    image = sensor.capture(scene.render(CAM, POSES[1]), 1)
    m, n = feature.engine._kernel.plane_moments_and_squares(
        feature._squares._kernel, *scene.fused_source(CAM, POSES[1]), ops.native()
    )
    assert np.array_equal(m, feature.engine.moments(image))
    assert np.array_equal(n, feature._squares.moments(np.square(image)))
    with pytest.raises(ValueError, match="squares"):
        feature.measure_moments(m, reference=servo.desired)  # the affine features need them
    start = sim.pose((0.03, -0.02, 1.1), (0, 0, 8))
    runs = [
        sim.simulate(servo, scene, start, goal, iterations=25, dt=0.1, sensor=sensor, fused=f) for f in (True, False)
    ]
    for field in ("poses", "velocities", "errors", "error_norms"):
        assert np.array_equal(getattr(runs[0], field), getattr(runs[1], field)), field
    assert runs[0].error_norms[-1] < 0.5 * runs[0].error_norms[0]
