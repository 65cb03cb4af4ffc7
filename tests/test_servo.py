"""The control law (`Servo`) apart from any real feature: toy features written here show that a
new feature family needs no change to servo.py, and pin the law's algebra and statuses."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.features import SCARA_DOF, LuminanceFeature, MomentFeatures


class Vector(pm.Measurement):
    def __init__(self, s):
        self.s = np.asarray(s, dtype=np.float64)


class Centroid(pm.VisualFeature):
    """A toy feature family: the intensity centroid (x_g, y_g), steered by the pan and tilt
    rotations ωx, ωy with the rotational part of a point's interaction matrix."""

    names = ("xg", "yg")
    dof = (3, 4)

    def __init__(self, camera):
        self.camera = camera
        self.x, self.y = camera.grid()

    def measure(self, image, *, reference=None):
        img = np.asarray(image, dtype=np.float64)
        m00 = img.sum()
        if not m00 > 0:
            raise pm.TargetLost("a black image")
        return Vector([(img * self.x).sum() / m00, (img * self.y).sum() / m00])

    def error(self, current, desired):
        return current.s - desired.s

    def interaction(self, measurement, plane=None):
        x, y = measurement.s
        return np.array([[0, 0, 0, x * y, -(1 + x * x), y], [0, 0, 0, 1 + y * y, -x * y, -x]], dtype=np.float64)


def blob_scene():
    yy, xx = np.mgrid[0:200, 0:200] / 200 - 0.5
    return sim.PlanarScene(np.exp(-((xx / 0.15) ** 2 + ((yy + 0.05) / 0.1) ** 2)), 1.0)


def test_a_new_feature_family_needs_no_change_to_the_law():
    cam = pm.Camera.default()
    scene = blob_scene()
    cdMo = sim.pose((0, 0, 1.5))
    start = sim.move(cdMo, [0, 0, 0, math.radians(4), math.radians(-3), 0], 1.0)  # pan and tilt away
    servo = pm.Servo(Centroid(cam), scene.render(cam, cdMo), gain=1.0)
    tr = sim.simulate(servo, scene, start, cdMo, iterations=300, dt=0.1, threshold=1e-9)
    assert tr.converged and tr.status == pm.Status.OK, (tr.status, tr.error_norms[-1])
    assert np.all(tr.velocities[:, :3] == 0) and np.all(tr.velocities[:, 5] == 0)  # only ωx, ωy move
    # Two rotations fix the centroid, not the pose: the run ends turned 6.8e-4 deg (measured).
    assert tr.final_rotation_error_deg < 2e-3
    rate = np.diff(np.log(tr.error_norms))
    assert np.median(rate) == pytest.approx(math.log(0.9), abs=3e-3)  # e decays as (1 - λ dt)^k; measured 1.4e-3 off


class Linear(pm.VisualFeature):
    """s is the image itself (a k-pixel camera), L = M (1 + s[0]): the law's algebra in closed form."""

    def __init__(self, M, dof=tuple(range(6)), damping=0.0):
        self.M = np.asarray(M, dtype=np.float64)
        self.camera = pm.Camera(len(self.M), 1, 1.0, 1.0, 0.0, 0.0)
        self.names = tuple(f"s{i}" for i in range(len(self.M)))
        self.dof, self.damping = tuple(dof), damping

    def measure(self, image, *, reference=None):
        return Vector(np.asarray(image, dtype=np.float64).ravel())

    def error(self, current, desired):
        return current.s - desired.s

    def interaction(self, measurement, plane=None):
        return self.M * (1.0 + measurement.s[0])


RNG = np.random.default_rng(5)
M6 = RNG.normal(size=(6, 6)) + 3 * np.eye(6)
DESIRED = np.zeros((1, 6))
CURRENT = RNG.normal(size=(1, 6)) * 0.1


def test_gauss_newton_is_the_inverse_of_the_interaction_matrix():
    step = pm.Servo(Linear(M6), DESIRED, gain=0.7).step(CURRENT)
    e = CURRENT.ravel()
    np.testing.assert_allclose(step.velocity, -0.7 * np.linalg.solve(M6, e), rtol=5e-15, atol=0)  # measured 5.2e-16
    assert step.status == "ok" and step.error_norm == pytest.approx(np.linalg.norm(e), rel=1e-15)
    np.testing.assert_array_equal(step.error, e)
    np.testing.assert_array_equal(step.features, e)


@pytest.mark.parametrize("interaction", ["current", "mean"])
def test_current_and_mean_interaction(interaction):
    Lc, Ls = M6 * (1 + CURRENT[0, 0]), M6
    L = Lc if interaction == "current" else 0.5 * (Lc + Ls)
    step = pm.Servo(Linear(M6), DESIRED, interaction=interaction).step(CURRENT)
    np.testing.assert_allclose(step.velocity, -np.linalg.solve(L, CURRENT.ravel()), rtol=4e-14)  # measured 4.3e-15


def test_pseudo_inverse_when_the_feature_is_not_square():
    M = RNG.normal(size=(9, 6))
    cur = RNG.normal(size=(1, 9))
    step = pm.Servo(Linear(M), np.zeros((1, 9))).step(cur)
    np.testing.assert_allclose(step.velocity, -np.linalg.lstsq(M, cur.ravel(), rcond=None)[0], rtol=1e-13)  # 1.0e-14
    few = pm.Servo(Linear(M[:2], dof=(3, 4)), np.zeros((1, 2))).step(cur[:, :2])  # 2 rows, 2 dof
    want = -np.linalg.solve(M[:2, [3, 4]], cur[0, :2])
    np.testing.assert_allclose(few.velocity, [0, 0, 0, want[0], want[1], 0], rtol=2e-15, atol=0)  # 1.2e-16


def test_levenberg_marquardt_damps_the_normal_equations():
    M = RNG.normal(size=(9, 6))
    cur = RNG.normal(size=(1, 9))
    H = M.T @ M
    want = -2.0 * np.linalg.solve(H + 0.1 * np.diag(np.diag(H)), M.T @ cur.ravel())
    for servo in (
        pm.Servo(Linear(M), np.zeros((1, 9)), gain=2.0, mu=0.1),
        pm.Servo(Linear(M, damping=0.1), np.zeros((1, 9)), gain=2.0),
    ):
        np.testing.assert_allclose(servo.step(cur).velocity, want, rtol=5e-15)  # measured 4.9e-16


def test_scara_dof_leave_the_other_components_zero():
    step = pm.Servo(Linear(M6[:4], dof=SCARA_DOF), np.zeros((1, 4))).step(CURRENT[:, :4])
    want = -np.linalg.solve(M6[:4][:, list(SCARA_DOF)], CURRENT[0, :4])
    np.testing.assert_allclose(step.velocity[list(SCARA_DOF)], want, rtol=3e-14)  # measured 2.7e-15
    assert step.velocity[3] == 0 and step.velocity[4] == 0


def test_adaptive_gain_is_visps():
    lam0, lam_inf, slope = 4.0, 0.4, 30.0
    step = pm.Servo(Linear(M6), DESIRED, adaptive_gain=(lam0, lam_inf, slope)).step(CURRENT)
    n = np.linalg.norm(CURRENT)
    lam = (lam0 - lam_inf) * math.exp(-slope * n / (lam0 - lam_inf)) + lam_inf
    np.testing.assert_allclose(step.velocity, -lam * np.linalg.solve(M6, CURRENT.ravel()), rtol=5e-15)  # 4.8e-16
    for bad in [(1.0, 1.0, 5.0), (1.0, 2.0, 5.0), (1.0, 0.5), (1.0, 0.5, float("nan")), "fast"]:
        with pytest.raises(ValueError, match="adaptive_gain"):
            pm.Servo(Linear(M6), DESIRED, adaptive_gain=bad)


def test_statuses_are_explicit_and_the_velocity_zero():
    lost = pm.Servo(Centroid(pm.Camera(8, 6, 10.0, 10.0, 4.0, 3.0)), np.ones((6, 8))).step(np.zeros((6, 8)))
    assert lost.status == pm.Status.LOST and np.all(lost.velocity == 0) and np.isnan(lost.error).all()
    singular = M6.copy()
    singular[:, 3] = singular[:, 4]  # two equal columns: rank 5
    for interaction in ("desired", "current"):
        st = pm.Servo(Linear(singular), DESIRED, interaction=interaction).step(CURRENT)
        assert st.status == pm.Status.SINGULAR and np.all(st.velocity == 0)
    broken = M6.copy()
    broken[0, 0] = np.nan
    st = pm.Servo(Linear(broken), DESIRED).step(CURRENT)
    assert st.status == pm.Status.NON_FINITE and np.all(st.velocity == 0)
    st = pm.Servo(Linear(M6), DESIRED).step(np.full((1, 6), np.inf))
    assert st.status == "non-finite" and np.all(st.velocity == 0)
    assert f"{st.status}" == "non-finite" and str(sim.StopReason.LEFT_SCENE) == "left-scene"


def test_the_shortcut_builds_the_named_feature():
    cam = pm.Camera.default()
    desired = pm.bundled_image()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pm.BorderLeakWarning)
        wpm = pm.Servo(cam, desired, features="wpm6", depth=1.5)
        uwpm = pm.Servo(cam, desired, features="uwpm4")
    assert isinstance(wpm.feature, MomentFeatures) and wpm.feature.weight == pm.RadialWeight(650.0)
    assert wpm.feature.depth == 1.5 and wpm.feature.dof == (0, 1, 2, 3, 4, 5) and wpm.mu == 0
    assert uwpm.feature.weight == pm.UniformWeight() and uwpm.feature.dof == SCARA_DOF
    lum = pm.Servo(cam, desired, features="luminance", dof=4, border=12)
    assert isinstance(lum.feature, LuminanceFeature) and lum.feature.border == 12 and lum.mu == 0.01
    assert wpm.L_star is not None and wpm.L_star.shape == (6, 6)
    with pytest.raises(ValueError, match="read-only"):
        wpm.L_star[0, 0] = 1.0
    np.testing.assert_array_equal(wpm.s_star, wpm.desired.s)


@pytest.mark.parametrize(
    "kw,exc,match",
    [
        (dict(features="sift"), ValueError, "features must be one of wpm6, wpm4"),
        (dict(interaction="best"), ValueError, "interaction must be one of current, desired, mean"),
        (dict(features="luminance", weight=pm.UniformWeight()), ValueError, "weight: options of the moment features"),
        (dict(features="wpm6", orientation="fullturn"), ValueError, "orientation must be one of paper, full-turn"),
        (dict(features="wpm6", shift_mode="Fixed"), ValueError, "shift_mode must be one of scaled, fixed"),
        (dict(features="luminance", stencil="5point"), ValueError, "stencil must be one of"),
        (dict(features="wpm6", border=5), ValueError, "border"),
        (dict(features="wpm4", dof=6), ValueError, "4 dof"),
        (dict(gain=0.0), ValueError, "gain"),
        (dict(gain=True), TypeError, "gain"),
        (dict(mu=-1.0), ValueError, "mu"),
        (dict(desired_plane=(0, 0)), TypeError, "desired_plane"),
    ],
)
def test_bad_options(kw, exc, match):
    with pytest.raises(exc, match=match):
        pm.Servo(pm.Camera.default(), pm.bundled_image(), **kw)


def test_feature_objects_own_their_options():
    # A feature object's options are its own: the law's constructor takes none of them.
    with pytest.raises(TypeError, match="unexpected keyword argument 'weight'"):
        pm.Servo(Linear(M6), DESIRED, weight=pm.UniformWeight(), depth=2.0)
    with pytest.raises(TypeError, match="feature must be a VisualFeature"):
        pm.Servo("wpm6", DESIRED)


def test_the_square_solve_against_numpy():
    # _core.solve_square (the law's k x k step) against NumPy's inverse, and what it refuses.
    from photomoments import _core

    rng = np.random.default_rng(7)
    for k in (1, 4, 6):
        L = rng.normal(size=(k, k)) + 3 * np.eye(k)
        e = rng.normal(size=k)
        want = -0.7 * np.linalg.inv(L) @ e
        got = _core.solve_square(L, e, 0.7, 1e12)
        assert got is not None
        np.testing.assert_allclose(got, want, rtol=2e-15, atol=0)  # measured: 2.1e-16 of the largest
    assert _core.solve_square(np.ones((3, 3)), np.ones(3), 1.0, 1e12) is None  # singular
    assert _core.solve_square(np.diag([1.0, 1e-13]), np.ones(2), 1.0, 1e12) is None  # condition 1e13
    assert _core.solve_square(np.diag([1.0, np.nan]), np.ones(2), 1.0, 1e12) is None
    with pytest.raises(ValueError, match="square"):
        _core.solve_square(np.ones((2, 3)), np.ones(2), 1.0, 1e12)


class Linear32(Linear):
    """The same feature returning float32 arrays, as a user's might."""

    def error(self, current, desired):
        return (current.s - desired.s).astype(np.float32)

    def interaction(self, measurement, plane=None):
        return super().interaction(measurement, plane).astype(np.float32)


def test_a_float32_feature_and_an_overflowing_step():
    # A feature in float32 steps as in float64 (to float32 rounding); a step whose velocity
    # overflows reports "non-finite", not "singular".
    for interaction in ("current", "mean", "desired"):
        v32 = pm.Servo(Linear32(M6), DESIRED, gain=0.7, interaction=interaction).step(CURRENT)
        v64 = pm.Servo(Linear(M6), DESIRED, gain=0.7, interaction=interaction).step(CURRENT)
        assert v32.status == "ok"
        np.testing.assert_allclose(v32.velocity, v64.velocity, rtol=1e-5)
    huge = pm.Servo(Linear(M6 * 1e-3), DESIRED, gain=1e306, interaction="current").step(CURRENT * 1e3)  # |v| ~ 9e308
    assert huge.status == "non-finite" and np.array_equal(huge.velocity, np.zeros(6))
    from photomoments import _core

    for gain, cond, name in [(np.nan, 1e12, "gain"), (1.0, np.nan, "max_condition"), (1.0, -1.0, "max_condition")]:
        with pytest.raises(ValueError, match=name):
            _core.solve_square(M6, np.ones(6), gain, cond)
