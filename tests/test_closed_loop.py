"""Moment features in the loop: their interaction matrices against finite differences through
the simulator, convergence from the paper's displacements, and bad images."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.app import scenes
from photomoments.app.scenes import target_on_black


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pm.BorderLeakWarning)
        yield


def full_texture_scene():
    return sim.PlanarScene(pm.bundled_image(), 1.6)


# Worst row error measured: wpm6 0.015 %, wpm4 0.015 %, uwpm6 0.55 % (row r_P1), uwpm4 0.024 %:
# the cv2 renderer's interpolation and the target's mip-map, not the formulas
# (tests/test_physics.py renders the texture exactly and gets 0.01 %).
@pytest.mark.parametrize(
    "name,tol,options",
    [
        ("wpm6", 1.5e-3, {}),
        ("wpm4", 1.5e-3, {}),
        ("uwpm6", 1.5e-2, {}),
        ("uwpm4", 2.5e-3, {}),
        ("wpm6", 1.5e-3, {"orientation": "full-turn"}),  # measured 1.5e-4
        ("wpm6", 1.5e-3, {"shift": 0.3}),  # measured 1.5e-4
    ],
)
def test_feature_interaction_matches_finite_differences_through_the_simulator(name, tol, options):
    """L_s = (∂s/∂m) L_m against central differences of s over small camera motions."""
    cam = pm.Camera.default()
    if name.startswith("wpm"):
        scene, weight = full_texture_scene(), pm.RadialWeight(a=2500.0)  # vanishes on the border
        cMo = sim.pose((0.02, -0.01, 1.0), (5, -4, 10))
    else:
        scene, weight = sim.PlanarScene(target_on_black() * 255.0, 0.5), pm.UniformWeight()
        cMo = sim.pose((0.01, 0.015, 1.0), (8, -6, 15))
    feat = pm.MomentFeatures(cam, dof=int(name[-1]), weight=weight, depth=1.0, **options)
    img = scene.render(cam, cMo)
    if name.startswith("uwpm"):
        assert max(img[0].max(), img[-1].max(), img[:, 0].max(), img[:, -1].max()) == 0, "target inside the view"
    ref = feat.measure(img)
    L = feat.interaction(ref, scene.plane(cMo))
    h = 1e-3
    fd = np.empty_like(L)
    for j in range(6):
        v = np.zeros(6)
        v[j] = 1.0
        sp = feat.measure(scene.render(cam, sim.move(cMo, v, h)), reference=ref)
        sm = feat.measure(scene.render(cam, sim.move(cMo, v, -h)), reference=ref)
        fd[:, j] = feat.error(sp, sm) / (2 * h)  # the α difference wrapped modulo π
    err = np.abs(L - fd).max(axis=1) / np.abs(fd).max(axis=1)
    assert err.max() < tol, f"{name}: worst row {feat.names[int(err.argmax())]} {err.max():.3%}\n{L}\n{fd}"


def test_wpm4_converges_from_25_degrees_and_10_cm_to_1e_12():
    # With the exact renderer the loop goes on shrinking ‖e‖ below the paper's 1e-10, to 1e-12
    # in 255 iterations (the OpenCV renderer stalls near 2e-11 and never gets there).
    cam = pm.Camera.default()
    scene = full_texture_scene()
    cdMo = sim.pose((0, 0, 1.0))
    start = sim.move(cdMo, [0.1, 0, 0, 0, 0, math.radians(25)], 1.0)
    servo = pm.Servo(cam, scene.render(cam, cdMo), features="wpm4", depth=1.0, interaction="current", gain=1.0)
    tr = sim.simulate(servo, scene, start, cdMo, iterations=300, dt=0.1, threshold=1e-12)
    assert tr.converged and tr.iterations == 255, (tr.status, tr.iterations, tr.error_norms[-1])
    assert tr.final_translation_error < 2.5e-12 and tr.final_rotation_error_deg < 5e-10  # 2.5e-13 m, 4.6e-11 deg
    rate = np.diff(np.log(tr.error_norms))
    assert np.all(rate < 0), "the error decreases monotonically, all the way"
    # exponentially, at 1 - λ dt per step: the median log-rate is measured 1.6e-4 from log(0.9)
    assert np.median(rate) == pytest.approx(math.log(1 - 0.1), abs=7e-4)


def test_uwpm6_converges_from_the_papers_iv_a_displacement():
    """Section IV-A: UWPM, 6 dof, L̂ = L_s(s(t), Z(t)), λ = 1, from a displacement of
    |t| = (1, 1, 1) m and R = (25°, 10°, 55°) to a fronto-parallel goal at 1.5 m. The paper
    gives no signs; t = (-1, 1, -1) keeps the target inside the view all along (as IV-A needs)."""
    cam = pm.Camera.default()
    scene = sim.PlanarScene(target_on_black(), 0.8)
    cdMo = sim.pose((0, 0, 1.5))
    start = np.linalg.inv(sim.pose((-1.0, 1.0, -1.0), (25, 10, 55))) @ cdMo
    servo = pm.Servo(cam, scene.render(cam, cdMo), features="uwpm6", depth=1.5, interaction="current", gain=1.0)
    tr = sim.simulate(servo, scene, start, cdMo, iterations=400, dt=0.1)
    assert tr.converged, (tr.status, tr.error_norms[-1])
    assert tr.iterations == 234  # to ‖e‖ < 1e-10 (243 with the OpenCV renderer)
    assert tr.final_translation_error < 2.5e-8 and tr.final_rotation_error_deg < 9e-7  # measured 2.5e-9 m, 9.1e-8 deg
    for pose in tr.poses[::10]:  # information persistence: the target never touches the border
        img = scene.render(cam, pose)
        assert max(img[0].max(), img[-1].max(), img[:, 0].max(), img[:, -1].max()) == 0
    rate = np.diff(np.log(tr.error_norms[tr.error_norms > 1e-7]))
    assert np.all(rate < 0) and np.median(rate) == pytest.approx(math.log(0.9), abs=3e-3)  # measured 3.6e-4 off


def test_bad_images_give_a_status_or_an_error():
    cam = pm.Camera.default()
    scene = full_texture_scene()
    desired = scene.render(cam, sim.pose((0, 0, 1.0)))
    servo = pm.Servo(cam, desired, features="wpm6", depth=1.0)
    step = servo.step(np.zeros(cam.shape, np.float32))
    assert step.status == pm.Status.LOST and np.all(step.velocity == 0) and step.error_norm == math.inf
    with pytest.raises(ValueError, match="shape"):
        servo.step(np.zeros((10, 10)))
    bad = desired.copy()
    bad[3, 4] = np.nan
    with pytest.raises(ValueError, match=r"NaN.*row 3, column 4"):
        servo.step(bad)
    ok = servo.step(desired)
    assert ok.status == "ok" and ok.error_norm == 0 and np.all(ok.velocity == 0)
    with pytest.raises(ValueError, match="nothing in view"):
        pm.Servo(cam, np.zeros(cam.shape), features="uwpm4")
    with pytest.raises(TypeError, match="reference must be a MomentMeasurement"):
        servo.feature.measure(desired, reference=pm.LuminanceFeature(cam).measure(desired))


@pytest.mark.parametrize("turn", [10.0, 89.0, 91.0, 150.0, 179.0, -170.0])
def test_alpha_over_a_full_turn_reads_the_turn(turn):
    # The paper's α is defined modulo π: a 150-degree turn reads -30. The full-turn α reads
    # the turn (measured within 0.32 degrees on the photograph: the image is not a rigid shape).
    cam = pm.Camera.default()
    scene = scenes.scene("photo")
    readings = {}
    for orientation in ("paper", "full-turn"):
        feat = pm.MomentFeatures(cam, dof=4, depth=1.8, orientation=orientation)
        des = feat.measure(scene.render(cam, sim.pose((0, 0, 1.8))))
        cur = feat.measure(scene.render(cam, sim.pose((0, 0, 1.8), (0, 0, turn))), reference=des)
        readings[orientation] = math.degrees(feat.error(cur, des)[3])
    assert readings["full-turn"] == pytest.approx(turn, abs=1.5)
    paper = (turn + 90) % 180 - 90
    assert readings["paper"] == pytest.approx(paper, abs=1.5)
