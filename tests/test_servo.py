"""The planar simulator and the servo object (first part of the servo layer)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.control import Servo


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pm.BorderLeakWarning)
        yield


def series_exp(v):
    """exp of the 4x4 twist matrix by its power series."""
    T = np.zeros((4, 4))
    T[:3, :3] = sim.skew(v[3:])
    T[:3, 3] = v[:3]
    out, term = np.eye(4), np.eye(4)
    for k in range(1, 30):
        term = term @ T / k
        out = out + term
    return out


@pytest.mark.parametrize("v", [[0.1, -0.2, 0.3, 0.4, -0.5, 0.6], [0.1, 0, 0, 0, 0, 0], [0, 0, 0, 1e-10, 0, 0], [0.2, 0.1, -0.3, 0, 0, 2.5]])
def test_exp_se3_is_the_matrix_exponential(v):
    np.testing.assert_allclose(sim.exp_se3(v), series_exp(np.array(v, float)), atol=1e-12)


def test_plane_parameters_match_back_projected_depth():
    scene = sim.PlanarScene(np.ones((10, 20)), 2.0)
    cMo = sim.pose((0.1, -0.05, 1.5), (12, -20, 30))
    A, B, C = scene.plane(cMo)
    R, t = cMo[:3, :3], cMo[:3, 3]
    for xo, yo in [(0.3, 0.2), (-0.5, 0.1), (0.0, -0.4)]:
        Xc = R @ [xo, yo, 0.0] + t
        x, y = Xc[0] / Xc[2], Xc[1] / Xc[2]
        assert 1 / Xc[2] == pytest.approx(A * x + B * y + C, rel=1e-12)
    with pytest.raises(ValueError, match="behind"):
        scene.plane(sim.pose((0, 0, -1.0)))


def test_render_fronto_parallel_maps_texture_centre_to_principal_point():
    cam = pm.Camera.default()
    tex = np.zeros((101, 101), np.float32)
    tex[50, 50] = 255.0
    scene = sim.PlanarScene(tex, 0.101)  # 1 mm texture pixels
    img = scene.render(cam, sim.pose((0, 0, 0.8)))  # 1 mm = 1 image pixel at Z = 0.8
    r, c = np.unravel_index(np.argmax(img), img.shape)
    assert (r, c) == (240, 320)
    assert sim.pose_error(sim.pose((0, 0, 1)), sim.move(sim.pose((0, 0, 1)), [0, 0, 0, 0, 0, 0.1], 1.0))[1] == pytest.approx(math.degrees(0.1))


def full_texture_scene():
    return sim.PlanarScene(pm.bundled_image(), 1.6)


def test_wpm4_converges_from_25_degrees_and_10_cm():
    cam = pm.Camera.default()
    scene = full_texture_scene()
    cdMo = sim.pose((0, 0, 1.0))
    start = sim.move(cdMo, [0.1, 0, 0, 0, 0, math.radians(25)], 1.0)
    servo = Servo(cam, scene.render(cam, cdMo), features="wpm4", depth=1.0, interaction="current", gain=1.0)
    tr = sim.simulate(servo, scene, start, cdMo, iterations=300, dt=0.1)
    assert tr.converged, (tr.statuses[-1], tr.error_norms[-1])
    assert tr.final_translation_error < 1e-3 and tr.final_rotation_error_deg < 0.1
    big = tr.error_norms[tr.error_norms > 1e-7]  # above the noise of the renderer's interpolation
    rate = np.diff(np.log(big))
    assert np.all(rate < 0), "the error decreases monotonically"
    assert np.median(rate) == pytest.approx(math.log(1 - 0.1), abs=0.01), "exponentially, at 1 - λ dt per step"


def test_bad_images_give_status_or_value_error():
    cam = pm.Camera.default()
    scene = full_texture_scene()
    desired = scene.render(cam, sim.pose((0, 0, 1.0)))
    servo = Servo(cam, desired, features="wpm6", depth=1.0)
    step = servo.step(np.zeros(cam.shape, np.float32))
    assert step.status == "lost" and np.all(step.velocity == 0) and np.all(np.isfinite(step.velocity))
    with pytest.raises(ValueError, match="shape"):
        servo.step(np.zeros((10, 10)))
    bad = desired.copy()
    bad[3, 4] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        servo.step(bad)
    ok = servo.step(desired)
    assert ok.status == "ok" and ok.error_norm < 1e-12 and np.all(np.isfinite(ok.velocity))
    with pytest.raises(ValueError, match="unknown features"):
        Servo(cam, desired, features="sift")
    with pytest.raises(ValueError, match="unknown interaction"):
        Servo(cam, desired, interaction="best")
    for bad in [(1.0, 1.0, 5.0), (1.0, 2.0, 5.0), (1.0, 0.5), (1.0, 0.5, float("nan")), "fast"]:
        with pytest.raises(ValueError, match="adaptive_gain"):
            Servo(cam, desired, adaptive_gain=bad)
    assert Servo(cam, desired, adaptive_gain=(4.0, 0.4, 30.0)).step(desired).status == "ok"
    with pytest.raises(ValueError, match="nothing in view"):
        Servo(cam, np.zeros(cam.shape), features="uwpm4")
