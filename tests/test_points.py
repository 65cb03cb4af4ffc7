"""Moments of point sets (MomentEngine.moments_of_points, interaction_of_points): against a
NumPy transcription of the definition, the example of issue 18, and finite differences of the
points moved rigidly with the camera (exact SE(3) motion, then projection)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import photomoments as pm
from physics import moved, pose
from reference import radial_weight

CAM = pm.Camera.default()
COLUMNS = ("vx", "vy", "vz", "wx", "wy", "wz")


def object_points(seed: int, n: int, size: float = 0.15) -> np.ndarray:
    """n points (X, Y, 0) of a planar object (m), in its own frame."""
    rng = np.random.default_rng(seed)
    P = np.zeros((n, 3))
    P[:, :2] = rng.uniform(-size, size, (n, 2))
    return P


def project(cMo: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Normalized coordinates (N, 2) of the object points P seen from cMo."""
    Pc = P @ cMo[:3, :3].T + cMo[:3, 3]
    return Pc[:, :2] / Pc[:, 2:]


def plane_of(cMo: np.ndarray) -> tuple[float, float, float]:
    n, t = cMo[:3, 2], cMo[:3, 3]
    d = float(n @ t)
    return n[0] / d, n[1] / d, n[2] / d


def reference_moments(xy, masses, order, a):
    """Σ_k μ_k w_k x_k^p y_k^q, w = exp(-a r⁴) (eq. 25), one moment and one point at a time,
    and the scale of its rounding: Σ |terms| (1 + z), z = a r⁴ (an ulp of the exponent is
    z ulps of w, and the library rounds a r⁴ in another order)."""
    n = order + 1
    m, scale = np.zeros((n, n)), np.zeros((n, n))
    w = radial_weight(xy[:, 0], xy[:, 1], a)
    z = a * (xy[:, 0] ** 2 + xy[:, 1] ** 2) ** 2
    for p in range(n):
        for q in range(n - p):
            for (x, y), mu, wk, zk in zip(xy, masses, w, z, strict=True):
                t = mu * wk * x**p * y**q
                m[p, q] += t
                scale[p, q] += abs(t) * (1 + zk)
    return m, scale


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 30),
    order=st.integers(0, 9),
    weighted=st.booleans(),
    masses=st.booleans(),
)
def test_moments_of_points_follow_the_definition(seed, n, order, weighted, masses):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-0.5, 0.5, (n, 2))
    mu = rng.uniform(0, 3, n) if masses else np.ones(n)
    a = float(rng.uniform(0, 3000)) if weighted else 0.0
    engine = pm.MomentEngine(CAM, order, pm.RadialWeight(a) if weighted else None, warn_border=False)
    m = engine.moments_of_points(xy, mu if masses else None)
    ref, scale = reference_moments(xy, mu, order, a)
    assert m.shape == (order + 1, order + 1) and m.dtype == np.float64
    p, q = np.indices(m.shape)
    assert (m[p + q > order] == 0).all()
    # measured: worst 4.4e-16 of the scale over 3000 examples (the matrix product sums in
    # another order than the loop)
    assert (np.abs(m - ref) <= 4e-15 * scale).all()


def test_the_layout_is_the_engines_for_images():
    # A point on a pixel centre with mass dA is that pixel of an image: the same moments.
    engine = pm.MomentEngine(CAM, 4, pm.RadialWeight(2500.0))
    img = np.zeros(CAM.shape)
    img[100, 400], img[300, 150] = 1.0, 2.5
    x, y = CAM.pixel_to_normalized(np.array([400.0, 150.0]), np.array([100.0, 300.0]))
    m = engine.moments_of_points(np.stack([x, y], axis=1), np.array([1.0, 2.5]) * CAM.pixel_area)
    # measured: 2.6e-17 of the largest moment (two terms, summed in another order)
    np.testing.assert_allclose(m, engine.moments(img), rtol=0, atol=2.5e-16 * np.abs(m).max())


def test_the_example_of_issue_18():
    # Points (1, 1), (2, 2) at Z = 1: L[y_g] = mean of the points' L_y rows, ωx 1 + mean(y²) =
    # 3.5 (ViSP's vpFeatureMomentGravityCenter on a DISCRETE object: [0, -1, 1.5, 3.5, -2.5,
    # -1.5]); the dense formula of the same moments reads 1 + y_g² + 4 μ02/m00 = 4.25.
    xy, plane = np.array([[1.0, 1.0], [2.0, 2.0]]), (0.0, 0.0, 1.0)
    engine = pm.MomentEngine(CAM, 1)
    m, L = engine.moments_of_points(xy), engine.interaction_of_points(xy, plane)
    yg = m[0, 1] / m[0, 0]
    L_yg = (L[2] - yg * L[0]) / m[0, 0]
    np.testing.assert_array_equal(L_yg, [0.0, -1.0, 1.5, 3.5, -2.5, -1.5])
    m2 = pm.MomentEngine(CAM, 2).moments_of_points(xy)
    Ld = pm.interaction_matrix(m2, 1, plane, pm.UniformWeight())
    assert (Ld[2, 3] - yg * Ld[0, 3]) / m2[0, 0] == 4.25
    assert not L[0].any() and Ld[0].any()  # m00 of points is constant; the dense one is not


def fd_rows(engine, P, cMo, h, masses=None):
    """Five-point central differences, (8 (m(h) - m(-h)) - (m(2h) - m(-2h))) / 12h, of the
    points' moments (rows in moment_indices order) through camera motions along each of the
    six twist components: truncation h⁴ f⁽⁵⁾/30."""
    cols = []
    for j in range(6):
        xi = np.zeros(6)
        xi[j] = 1.0
        m = {k: engine.moments_of_points(project(moved(cMo, xi, k * h), P), masses) for k in (-2, -1, 1, 2)}
        d = (8 * (m[1] - m[-1]) - (m[2] - m[-2])) / (12 * h)
        cols.append([d[p, q] for p, q in pm.moment_indices(engine.order)])
    return np.array(cols).T


def row_error(L, Lfd):
    """max over rows of max_j |L - L_fd| / max_j |L_fd|; a row whose differences are all zero
    (L[m00] of unit-weight points) against the largest entry of L_fd."""
    scale = np.abs(Lfd).max(axis=1)
    scale[scale == 0] = np.abs(Lfd).max()
    return float((np.abs(L - Lfd).max(axis=1) / scale).max())


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(3, 12),
    weight=st.sampled_from(["uniform", "radial", "polynomial"]),
    angles=st.tuples(st.floats(-30, 30), st.floats(-30, 30), st.floats(-180, 180)),
    t=st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1), st.floats(0.5, 2.0)),
)
def test_point_moments_match_finite_differences(seed, n, weight, angles, t):
    w = {
        "uniform": pm.UniformWeight(),
        "radial": pm.RadialWeight(300.0),
        "polynomial": pm.PolynomialWeight({(2, 0): 2.0, (1, 1): -1.0, (0, 3): 4.0}, k=0.5),
    }[weight]
    engine = pm.MomentEngine(CAM, 4, w, warn_border=False)
    P = object_points(seed, n)
    cMo = pose(*angles, t)
    masses = np.random.default_rng(seed).uniform(0.5, 2.0, n)
    xy = project(cMo, P)
    L = engine.interaction_of_points(xy, plane_of(cMo), masses)
    assert L.shape == (15, 6)
    # h = 1e-4, the five-point stencil: the error is its truncation (it falls as h⁴: 6e-6 at
    # h = 1e-3, 6e-10 at 1e-4; rounding takes over below 3e-5). measured: worst 2.3e-10 of
    # the row over 4000 examples. n >= 3: the one row of a single point can nearly vanish (a
    # stationary point of w x^p y^q), and its error relative to itself is then the truncation
    # alone (2.7e-6 measured for n = 1).
    assert row_error(L, fd_rows(engine, P, cMo, 1e-4, masses)) < 2e-9


def test_the_finite_difference_check_can_fail():
    # The dense formula of the same moments misses the points' motion: the check sees it.
    P, cMo = object_points(1, 6), pose(10, -5, 30, (0.02, 0.01, 1.0))
    xy, plane = project(cMo, P), plane_of(cMo)
    e3, e4 = pm.MomentEngine(CAM, 3), pm.MomentEngine(CAM, 4)
    Lfd = fd_rows(e3, P, cMo, 1e-4)
    assert row_error(e3.interaction_of_points(xy, plane), Lfd) < 2e-9
    dense = pm.interaction_matrix(e4.moments_of_points(xy), 3, plane, pm.UniformWeight())
    assert row_error(dense, Lfd) > 0.1  # measured 2.0 (9.2e-13 for the points' L)


@pytest.mark.parametrize(
    "xy,masses,exc,match",
    [
        (np.zeros((3, 3)), None, ValueError, r"xy must be an \(N, 2\) array"),
        (np.zeros(2), None, ValueError, r"\(N, 2\)"),
        (np.zeros((0, 2)), None, ValueError, "no points"),
        ([[0.0, np.nan]], None, ValueError, "xy must be finite: point 0"),
        ([[0.0, 1.0], [np.inf, 0.0]], None, ValueError, "point 1"),
        (np.zeros((2, 2), complex), None, TypeError, "xy must hold real numbers"),
        ([["a", "b"]], None, TypeError, "xy"),
        (np.zeros((2, 2)), [1.0], ValueError, r"masses must have shape \(2,\)"),
        (np.zeros((2, 2)), [1.0, -1.0], ValueError, r"masses\[1\] = -1.0"),
        (np.zeros((2, 2)), [1.0, np.nan], ValueError, "masses must be finite"),
        (np.zeros((2, 2)), ["a", "b"], TypeError, "masses"),
    ],
)
def test_bad_points_name_the_argument(xy, masses, exc, match):
    engine = pm.MomentEngine(CAM, 2)
    with pytest.raises(exc, match=match):
        engine.moments_of_points(xy, masses)
    with pytest.raises(exc, match=match):
        engine.interaction_of_points(xy, (0, 0, 1), masses)


def test_bad_planes_weights_and_overflow_are_errors():
    engine = pm.MomentEngine(CAM, 3)
    with pytest.raises(TypeError, match="plane"):
        engine.interaction_of_points([[0.1, 0.2]], (0, 1))
    with pytest.raises(ValueError, match="plane"):
        engine.interaction_of_points([[0.1, 0.2]], (0, np.nan, 1))
    with pytest.raises(ValueError, match="overflow"):
        engine.moments_of_points([[1e200, 1.0]])
    with pytest.raises(ValueError, match="overflow"):
        engine.interaction_of_points([[1e100, 1.0]], (0, 0, 1))
    mapped = pm.MomentEngine(CAM, 3, pm.WeightMap(np.ones(CAM.shape)))
    with pytest.raises(pm.ClosedFormError, match="pixels only, not at points"):
        mapped.moments_of_points([[0.1, 0.2]])
