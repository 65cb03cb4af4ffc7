"""PointMomentFeatures: servoing on segmented points. L_s against finite differences of the
features of points moved rigidly with the camera, the values against their definitions, the
lost and bad cases, and a closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import photomoments as pm
from photomoments.features import wrap_alpha
from physics import moved, pose
from test_points import CAM, object_points, plane_of, project

DESIRED = pose(0, 0, 0, (0.0, 0.0, 0.8))


def fd_features(f, desired, P, cMo, h):
    """(k, 6) five-point central differences of s through camera motions along each twist
    component (tests/test_points.py's fd_rows), and whether α jumped by π (crossed the edge
    of its range) inside the stencil: then the 6-dof shift points jump to the other side of
    the centroid with it, and r_P1, r_P2 with them."""
    cols, jumped = [], False
    for j in range(6):
        xi = np.zeros(6)
        xi[j] = 1.0
        s = {k: f.measure(project(moved(cMo, xi, k * h), P), reference=desired).s for k in (-2, -1, 1, 2)}
        d1, d2 = s[1] - s[-1], s[2] - s[-2]
        jumped |= max(abs(d1[-1]), abs(d2[-1])) > 1.0
        d1[-1], d2[-1] = wrap_alpha(d1[-1]), wrap_alpha(d2[-1])
        cols.append((8 * d1 - d2) / (12 * h))
    return np.array(cols).T, jumped


OPTIONS = [
    dict(dof=4),
    dict(dof=6),
    dict(dof=6, shift="paper"),
    dict(dof=6, shift=0.05),
    dict(dof=6, shift_mode="fixed"),
    dict(dof=6, orientation="full-turn", weight=pm.RadialWeight(300.0)),
    dict(dof=4, weight=pm.RadialWeight(300.0)),
]


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(5, 12),
    options=st.sampled_from(range(len(OPTIONS))),
    angles=st.tuples(st.floats(-25, 25), st.floats(-25, 25), st.floats(-60, 60)),
    t=st.tuples(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05), st.floats(0.6, 1.5)),
)
def test_L_s_matches_finite_differences(seed, n, options, angles, t):
    f = pm.PointMomentFeatures(CAM, units="normalized", depth=0.8, **OPTIONS[options])
    P = object_points(seed, n)
    desired = f.measure(project(DESIRED, P))
    cMo = pose(*angles, t)
    cur = f.measure(project(cMo, P), reference=desired)
    L = f.interaction(cur, plane_of(cMo))
    # The step follows the features' rate ρ = max_i |L_i| / max(|s_i|, 1): near a pole of
    # r = Φ1/Φ2, or a nearly isotropic set (α undefined), ρ reaches 1e4 and a fixed step of
    # 1e-4 measured errors up to 1.5e-4 (the truncation, ~(ρ h)⁴).
    rho = max(1.0, float((np.abs(L).max(axis=1) / np.maximum(np.abs(cur.s), 1.0)).max()))
    Lfd, jumped = fd_features(f, desired, P, cMo, min(1e-4, 1e-3 / rho))
    assume(not jumped)  # 2 of 4000 examples: r_P1, r_P2 are discontinuous there
    err = np.abs(L - Lfd).max(axis=1) / np.abs(Lfd).max(axis=1)
    # measured: worst 2.3e-8 of the row over 4000 examples (r_P1 near a pole, ρ = 2600)
    assert err.max() < 2e-7, (OPTIONS[options], err)


def test_the_finite_difference_check_can_fail():
    # The dense chain rule (the dense L_m of the same moments) is off by far.
    f = pm.PointMomentFeatures(CAM, dof=6, units="normalized", depth=0.8)
    P, cMo = object_points(3, 8), pose(10, -8, 20, (0.02, -0.01, 1.0))
    desired = f.measure(project(DESIRED, P))
    cur = f.measure(project(cMo, P), reference=desired)
    Lfd, _ = fd_features(f, desired, P, cMo, 1e-4)
    m = pm.MomentEngine(CAM, 4).moments_of_points(project(cMo, P))
    dense = cur.ds_dm @ pm.interaction_matrix(m, 3, plane_of(cMo), pm.UniformWeight())
    point = f.interaction(cur, plane_of(cMo))
    rel = lambda L: float((np.abs(L - Lfd).max(axis=1) / np.abs(Lfd).max(axis=1)).max())  # noqa: E731
    assert rel(point) < 3e-10 and rel(dense) > 0.1  # measured 2.7e-11 and 5.4


def test_values_follow_the_definitions():
    f = pm.PointMomentFeatures(CAM, dof=4, units="normalized", depth=0.8)
    P = object_points(5, 7)
    xy_star, xy = project(DESIRED, P), project(pose(5, -5, 15, (0.01, 0.02, 1.1)), P)
    desired = f.measure(xy_star)
    cur = f.measure(xy, reference=desired)

    def area(v):
        return ((v - v.mean(axis=0)) ** 2).sum()

    an = 0.8 * math.sqrt(area(xy_star) / area(xy))
    xg, yg = xy.mean(axis=0)
    d = xy - xy.mean(axis=0)
    alpha = 0.5 * math.atan2(2 * (d[:, 0] * d[:, 1]).sum(), (d[:, 0] ** 2 - d[:, 1] ** 2).sum())
    # measured: equal (0); 2.2e-16 (one ulp) allows another order of summation
    np.testing.assert_allclose(cur.s, [xg * an, yg * an, an, alpha], rtol=2.2e-16, atol=0)
    assert desired.s[2] == 0.8 and cur.area_star == desired.area  # a_n* = Z* by definition
    # m00 (the number of points) does not enter: twice every point, the same features.
    twice = f.measure(np.vstack([xy, xy]), reference=f.measure(np.vstack([xy_star, xy_star])))
    np.testing.assert_allclose(twice.s, cur.s, rtol=2.2e-16, atol=0)  # measured equal


def test_pixel_units_and_masses():
    P = object_points(2, 6)
    xy = project(pose(4, 3, 10, (0.0, 0.01, 0.9)), P)
    u, v = CAM.normalized_to_pixel(xy[:, 0], xy[:, 1])
    fn = pm.PointMomentFeatures(CAM, dof=6, units="normalized")
    fp = pm.PointMomentFeatures(CAM, dof=6)  # pixels, the default
    # measured: 1.5e-15 relative (x = (u - u0) / px rounds twice)
    np.testing.assert_allclose(fp.measure(np.stack([u, v], axis=1)).s, fn.measure(xy).s, rtol=1.5e-14)
    # A third column of masses: a point of mass 2 is two points.
    heavy = fn.measure(np.column_stack([xy, [2.0, 1, 1, 1, 1, 1]]))
    np.testing.assert_allclose(heavy.s, fn.measure(np.vstack([xy, xy[:1]])).s, rtol=4e-15)  # measured 3.9e-16


def test_lost_and_bad_cases():
    f = pm.PointMomentFeatures(CAM, dof=4, units="normalized")
    P = object_points(4, 5)
    xy = project(DESIRED, P)
    with pytest.raises(pm.TargetLost, match="no extent"):
        f.measure([[0.1, 0.2]])  # one point: no area
    with pytest.raises(pm.TargetLost, match="no extent"):
        f.measure(np.column_stack([xy, np.zeros(5)]))  # no mass
    servo = pm.Servo(f, xy)
    assert servo.step(np.tile([[0.05, -0.02]], (5, 1))).status == "lost"  # the points coincide
    assert servo.step(xy).status == "ok" and not servo.step(xy).velocity.any()
    with pytest.raises(ValueError, match=r"xy must be an \(N, 2\)"):
        f.measure(np.zeros((3, 4)))
    with pytest.raises(TypeError, match="reference must be a PointMeasurement"):
        f.measure(xy, reference=pm.Measurement())
    with pytest.raises(TypeError, match="measurement must be a PointMeasurement"):
        f.interaction(pm.Measurement())
    with pytest.raises(ValueError, match="units must be one of pixel, normalized"):
        pm.PointMomentFeatures(CAM, units="mm")
    with pytest.raises(pm.ClosedFormError, match="WeightMap"):
        pm.PointMomentFeatures(CAM, weight=pm.WeightMap(np.ones(CAM.shape)))
    with pytest.raises(ValueError, match="shift_mode"):
        pm.PointMomentFeatures(CAM, shift="paper", shift_mode="fixed")
    with pytest.raises(ValueError, match="features are undefined"):
        # a square: μ11 = 0 = μ20 - μ02, α undefined; symmetric, Φ2 = 0
        pm.PointMomentFeatures(CAM, dof=6, units="normalized").measure([[1, 1], [-1, 1], [-1, -1], [1, -1.0]])


@pytest.mark.parametrize("dof", [4, 6])
def test_a_closed_loop_on_points_converges(dof):
    # The camera moved exactly (SE(3)) by each velocity for dt; desired L (the default).
    f = pm.PointMomentFeatures(CAM, dof=dof, depth=0.8)
    P = object_points(7, 9)

    def pixels(cMo):
        x = project(cMo, P)
        return np.stack(CAM.normalized_to_pixel(x[:, 0], x[:, 1]), axis=1)

    servo = pm.Servo(f, pixels(DESIRED), gain=1.0)
    # 4 dof: 25° about the optical axis and 5 cm; 6 dof: a smaller start, inside the basin
    # (docs/features.md: 26 of 40 random 6-dof starts converge, 40 of 40 for 4 dof)
    start = pose(0, 0, 25, (0.04, -0.03, 1.0)) if dof == 4 else pose(3, -2, 10, (0.01, -0.01, 0.9))
    cMo = start
    for _ in range(120):
        step = servo.step(pixels(cMo))
        assert step.status == "ok"
        cMo = moved(cMo, step.velocity, 0.1)
    dT = np.linalg.inv(cMo) @ DESIRED
    t_err = float(np.linalg.norm(dT[:3, 3]))
    r_err = math.degrees(math.acos(np.clip((np.trace(dT[:3, :3]) - 1) / 2, -1, 1)))
    # λ dt = 0.1: the error falls ~0.9 a step, 3e-6 of the start after 120 steps. measured:
    # 4 dof 6.6e-7 m, 8.1e-5°; 6 dof 3.2e-7 m, 3.3e-5°
    tol_t, tol_r = (6e-6, 8e-4) if dof == 4 else (3e-6, 3e-4)
    assert t_err < tol_t and r_err < tol_r, (t_err, r_err)
