"""Physics check of the closed-form interaction matrices against the camera motion itself.

For every moment m_pq with p + q <= 3, the analytic row L_pq returned by
`pm.interaction_matrix` (eqs. 23 / 28 / the general polynomial weight) must equal the central
finite difference of the moments of images rendered after small camera motions:

    L_fd[:, j] = (m(c'Mo(+h e_j)) - m(c'Mo(-h e_j))) / (2 h),   c'Mo = inv(expSE3(xi h)) @ cMo

within a tolerance per test, about 5x the worst row error measured with the right formula
(1.1e-4 to 2.2e-4 of the row's largest entry: the central difference's truncation error).
Images are rendered by point sampling an analytic, smooth texture f(X_o, Y_o) defined on the
object plane z_o = 0 (no image interpolation), so the only differences between the two sides
are (i) the Riemann sum over pixels, (ii) the finite-difference truncation error and (iii)
whatever the closed form neglects (the contour integral of Green's theorem when w I does not
vanish on the image border).

Conventions are ViSP's: x right, y down, z forward; v = (vx, vy, vz, wx, wy, wz) in the camera
frame; cMo is the object frame expressed in the camera frame; 1/Z = A x + B y + C.

Nothing here uses the library's formulas: the renderer, the SE(3) exponential and the plane
parameters are written from scratch and are themselves checked (first tests) against the
classic point interaction matrix, a power-series matrix exponential and back-projected depths.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import photomoments as pm
from physics import (
    _GRID,
    CAM,
    COLUMNS,
    FULL,
    ORDER,
    PATCH,
    POSE_FULL,
    POSE_PATCH,
    ROWS,
    TOL_UWPM,
    H,
    Texture,
    analytic_and_fd,
    back_project,
    engine_for,
    exp_se3,
    fd_interaction,
    gradient_moment_row_matrix,
    hat,
    moved,
    plane_params,
    pose,
    render,
    render_stack,
    report,
    row_errors,
)


@pytest.fixture(scope="module")
def patch_stack():
    return render_stack(POSE_PATCH, PATCH)


@pytest.fixture(scope="module")
def full_stack():
    return render_stack(POSE_FULL, FULL)


# --------------------------------------------------------------------------- self-checks


def test_exp_se3_matches_power_series():
    rng = np.random.default_rng(0)
    for _ in range(5):
        xi = rng.normal(size=6) * 0.7
        X = np.zeros((4, 4))
        X[:3, :3] = hat(xi[3:])
        X[:3, 3] = xi[:3]
        # scaling and squaring of the Taylor series: independent of Rodrigues
        Y = X / 2**8
        E, term = np.eye(4), np.eye(4)
        for k in range(1, 20):
            term = term @ Y / k
            E = E + term
        for _ in range(8):
            E = E @ E
        # measured 2.2e-14 (2.4e-14 with OpenBLAS's Nehalem kernels): the 8 squarings' rounding
        np.testing.assert_allclose(exp_se3(xi), E, rtol=0, atol=2e-13)
    np.testing.assert_array_equal(exp_se3(np.zeros(6)), np.eye(4))  # exact: W = 0, R = V = I


def test_motion_convention_is_visps_point_interaction_matrix():
    """Moving the camera with `moved` makes a point's normalized coordinates move as the
    classic L_x = [[-1/Z, 0, x/Z, xy, -(1+x²), y], [0, -1/Z, y/Z, 1+y², -xy, -x]]."""
    oP = np.array([0.07, -0.05, 0.0, 1.0])
    for cMo in (POSE_PATCH, POSE_FULL):

        def proj(M):
            c = M @ oP
            return np.array([c[0] / c[2], c[1] / c[2]]), c[2]

        (x, y), Z = proj(cMo)
        Lx = np.array(
            [
                [-1 / Z, 0, x / Z, x * y, -(1 + x * x), y],
                [0, -1 / Z, y / Z, 1 + y * y, -x * y, -x],
            ]
        )
        Lfd = np.empty((2, 6))
        for j in range(6):
            e = np.zeros(6)
            e[j] = 1.0
            Lfd[:, j] = (proj(moved(cMo, e, H))[0] - proj(moved(cMo, e, -H))[0]) / (2 * H)
        np.testing.assert_allclose(Lfd, Lx, rtol=0, atol=1e-6)  # measured 3.4e-7: truncation, ~h^2


def test_plane_parameters_match_back_projected_depth():
    x, y = _GRID
    for cMo in (POSE_PATCH, POSE_FULL):
        A, B, C = plane_params(cMo)
        Z, Xo, Yo = back_project(cMo, x, y)
        # measured (with numpy's AVX-512 and baseline loops, OpenBLAS's SkylakeX, Haswell and
        # Nehalem kernels): 2.8e-16 relative; x 2.8e-16, y 2.8e-16 absolute; Z 3.6e-16 relative
        np.testing.assert_allclose(1.0 / Z, A * x + B * y + C, rtol=2.5e-15, atol=0)
        # the back-projected points lie on the plane and re-project onto their pixels
        P = cMo @ np.stack([Xo, Yo, np.zeros_like(Xo), np.ones_like(Xo)]).reshape(4, -1)
        np.testing.assert_allclose(P[0] / P[2], x.ravel(), rtol=0, atol=2.5e-15)
        np.testing.assert_allclose(P[1] / P[2], y.ravel(), rtol=0, atol=2.5e-15)
        np.testing.assert_allclose(P[2], Z.ravel(), rtol=3e-15, atol=0)
        # measured |A| = 0.34, 0.28 and |B| = 0.27, 0.20 for the two poses
        assert abs(A) > 0.1 and abs(B) > 0.1, f"the pose must be tilted, got A={A:.3g} B={B:.3g}"


def test_rendered_constant_patch_has_the_exact_area():
    """m00 and the centroid of a smooth constant patch on a fronto-parallel plane at depth Z:
    ∬ exp(-(r/σ)^4) dA = π σ² √π / 2 on the plane, divided by Z² in the image."""
    sigma, Z, tx, ty = 0.1, 1.2, 0.05, -0.03
    tex = Texture(seed=0, n=0, half_x=1, half_y=1, c0=1.0, window_radius=sigma)
    img = render(pose(0, 0, 0, [tx, ty, Z]), tex)
    m = engine_for(pm.UniformWeight(), 1).moments(img)
    area = math.pi * sigma**2 * math.sqrt(math.pi) / 2 / Z**2
    # The Riemann sum of a smooth patch that vanishes well inside the view is exact but for
    # rounding. Measured on every kernel: 4.4e-16, 1.1e-16 (0 with AVX-512) and 2.2e-16.
    assert m[0, 0] == pytest.approx(area, rel=4e-15)
    assert m[1, 0] / m[0, 0] == pytest.approx(tx / Z, rel=1e-15)
    assert m[0, 1] / m[0, 0] == pytest.approx(ty / Z, rel=2e-15)


def test_scenes_are_as_intended(patch_stack, full_stack):
    # the patch fades to black well inside the view in every perturbed image
    ring = np.concatenate([patch_stack[:, 0], patch_stack[:, -1], patch_stack[:, :, 0], patch_stack[:, :, -1]], axis=1)
    # measured 3.4e-13 of the peak
    assert ring.max() < 2e-12 * patch_stack.max(), f"patch reaches the border: {ring.max():.3g}"
    # the full texture is bright on the border, where it enters and leaves the view (measured
    # >= 0.316 on the four edges)
    assert full_stack[0, 0].min() > 0.25 and full_stack[0, -1].min() > 0.25
    assert full_stack[0, :, 0].min() > 0.25 and full_stack[0, :, -1].min() > 0.25
    # and it moves: the perturbed images differ from the central one (measured >= 7.8e-3)
    assert np.all(np.abs(full_stack[1:] - full_stack[0]).max(axis=(1, 2)) > 1e-3)


# --------------------------------------------------------------------------- the physics


def test_uwpm_matches_finite_differences(patch_stack):
    """Eq. (23), uniform weight, textured patch on a black surround, tilted plane."""
    La, Lfd = analytic_and_fd(pm.UniformWeight(), patch_stack, POSE_PATCH, ORDER + 1)
    rel = row_errors(La, Lfd)
    assert rel.max() <= TOL_UWPM, report(La, Lfd, "UWPM, eq. (23)", TOL_UWPM)


# name: (weight, tolerance of its row check on FULL at POSE_FULL, ~5x the worst row error measured)
WEIGHTED = {
    "radial a=2500 (eq. 28)": (pm.RadialWeight(a=2500.0), 6e-4),  # measured 1.24e-4
    "polynomial x^4, y^4": (pm.PolynomialWeight({(4, 0): 1500.0, (0, 4): 4500.0}), 1e-3),  # measured 2.15e-4
    "polynomial radial r^2, r^4": (pm.PolynomialWeight.radial([20.0, 2000.0]), 6e-4),  # measured 1.20e-4
    # not symmetric: odd and mixed terms exercise every i, j of the general closed form
    "polynomial general": (
        pm.PolynomialWeight(
            {(4, 0): 1500.0, (0, 4): 4500.0, (2, 2): 800.0, (3, 0): 60.0, (1, 1): 15.0, (0, 1): -3.0, (1, 0): 4.0}
        ),
        8e-4,  # measured 1.61e-4
    ),
}
TOL_A2500 = WEIGHTED["radial a=2500 (eq. 28)"][1]


@pytest.mark.parametrize("name", list(WEIGHTED))
def test_weighted_moments_match_finite_differences(name, full_stack):
    """Weights vanishing on the border, dense texture crossing the border, tilted plane."""
    weight, tol = WEIGHTED[name]
    leak = weight.border_leak(CAM)
    # measured 2.2e-9, 2.7e-16, 2.0e-8 and 3.4e-15 for the four weights
    assert leak < 1e-7, f"{weight!r} leaks {leak:.2g} of its peak on the border"
    La, Lfd = analytic_and_fd(weight, full_stack, POSE_FULL, ORDER + 5)
    rel = row_errors(La, Lfd)
    assert rel.max() <= tol, report(La, Lfd, name, tol)


# --------------------------------------------------------------------------- sensitivity


def test_check_fails_with_the_wrong_weight_formula(full_stack):
    """The check can fail: eq. (23) (uniform) applied to radially weighted moments is far off."""
    weight, tol = WEIGHTED["radial a=2500 (eq. 28)"]
    engine = engine_for(weight, ORDER + 5)
    m, Lfd = fd_interaction(engine, full_stack)
    La_wrong = pm.interaction_matrix(m, ORDER, plane_params(POSE_FULL), pm.UniformWeight())
    rel = row_errors(La_wrong, Lfd)
    # measured 32.7 (every row >= 1.08), against 1.24e-4 with eq. (28): 5e4 x its tolerance
    assert rel.max() > 1e4 * tol, report(La_wrong, Lfd, "uniform formula on radial moments", tol)
    # and the ωz column, which the radial weight leaves unchanged, still agrees: measured 1.2e-9
    # of the largest entry (the same as eq. (28)'s, whose ωz column it is)
    assert np.max(np.abs(La_wrong[:, 5] - Lfd[:, 5])) <= 6e-9 * np.max(np.abs(Lfd), axis=1).max()


def test_check_fails_with_a_fronto_parallel_plane(patch_stack):
    """The check sees the tilt: dropping A and B (a fronto-parallel plane at the same depth
    of the principal ray) breaks some translational entries."""
    _, _, C = plane_params(POSE_PATCH)
    engine = engine_for(pm.UniformWeight(), ORDER + 1)
    m, Lfd = fd_interaction(engine, patch_stack)
    La_flat = pm.interaction_matrix(m, ORDER, (0.0, 0.0, C), pm.UniformWeight())
    rel = row_errors(La_flat, Lfd)
    # measured 0.186, against 1.11e-4 with the tilted plane (test_uwpm_matches_finite_differences)
    assert rel.max() > 100 * TOL_UWPM, report(La_flat, Lfd, "plane (0, 0, C) for a tilted plane", TOL_UWPM)


def test_check_fails_for_uwpm_when_content_crosses_the_border(full_stack):
    """The check sees the information-persistence assumption: eq. (23) on the full texture
    (bright content on the border, uniform weight) is far off."""
    engine = engine_for(pm.UniformWeight(), ORDER + 1)
    m, Lfd = fd_interaction(engine, full_stack)
    La = pm.interaction_matrix(m, ORDER, plane_params(POSE_FULL), pm.UniformWeight())
    rel = row_errors(La, Lfd)
    # measured: the best row 2.13, the worst 19.9, against 1.11e-4 on the patch
    assert rel.min() > 1000 * TOL_UWPM, report(La, Lfd, "UWPM on a texture crossing the border", TOL_UWPM)


# --------------------------------------------------------------------------- known limitation


def test_known_limitation_border_leak_of_a650(full_stack):
    """KNOWN LIMITATION (docs/paper-notes.md, "The border assumption, and the choice of `a`"):
    the paper's a = 650 leaves w = 0.0056 on the middle of the bottom edge (0.0052 on the top one) of the
    default camera. Eq. (28) drops the contour integral of Green's theorem, so on a texture
    that crosses the border some entries are off, the vy and ωx entries of L[m01] among them.
    This test documents it; making it pass the row check is not a goal (use a = 2500).

    Measured here (texture FULL, POSE_FULL): L[m01] vy off by 3.1 %, ωx by 3.3 % (every other
    entry of that row < 0.02 %), worst row m03 at 14 %. Another texture was reported to give
    "about 50 %" for vy and ωx of L[m01]: that is not reproduced. The size depends on the brightness along the top and
    bottom edges relative to the texture's gradients: the bundled texture (scenes.dense_texture,
    rendered analytically) gives 2.7 % / 3.0 % fronto-parallel at Z = 1 m and 14 % / 13 %
    at POSE_FULL. So the test asserts what holds robustly: those two entries are off by more
    than 10x the a = 2500 row tolerance (10 x 6e-4 = 0.6 %) and > 3000x more than with
    a = 2500 (measured 1.2e4x and 3.5e4x: 2.6e-6 and 9.4e-7 there); the a = 650 matrix fails
    the row check by more than 50x that tolerance (measured 0.139, 230x); and eq. (15) with
    true gradient moments (no contour integral dropped) agrees with the finite differences to
    3e-4 (measured 6.1e-5), so the error is the closed form's, not the finite differences'.
    """
    weight = pm.RadialWeight(a=650.0)
    # the bottom row of pixel centres is at y = 239/800 = 0.29875: w = exp(-650 y^4) = 0.0056
    # measured 6.7e-16 relative (8.9e-16 with numpy's non-AVX-512 exp)
    assert weight.border_leak(CAM) == pytest.approx(math.exp(-650 * (239 / 800) ** 4), rel=5e-15)
    with pytest.warns(pm.BorderLeakWarning):
        engine = pm.MomentEngine(CAM, ORDER + 5, weight)
    m, Lfd = fd_interaction(engine, full_stack)
    La = pm.interaction_matrix(m, ORDER, plane_params(POSE_FULL), weight)
    rel = row_errors(La, Lfd)
    # measured 0.139 (row m03), against 1.24e-4 with a = 2500 on the same images
    assert rel.max() > 50 * TOL_A2500, report(La, Lfd, "a = 650 was expected to fail the row check", TOL_A2500)

    La2500, Lfd2500 = analytic_and_fd(pm.RadialWeight(a=2500.0), full_stack, POSE_FULL, ORDER + 5)
    k = ROWS.index((0, 1))
    for name in ("vy", "wx"):
        j = COLUMNS.index(name)
        err = abs(La[k, j] - Lfd[k, j]) / abs(Lfd[k, j])
        err2500 = abs(La2500[k, j] - Lfd2500[k, j]) / abs(Lfd2500[k, j])
        # measured: vy 3.08e-2 vs 2.6e-6 with a = 2500, ωx 3.33e-2 vs 9.4e-7
        assert err > 10 * TOL_A2500 and err > 3000 * err2500, (
            f"L[m01] {name}: analytic {La[k, j]:.6g} vs finite difference {Lfd[k, j]:.6g} "
            f"({100 * err:.3g} %, {100 * err2500:.2g} % with a = 2500): the border leak of "
            f"a = 650 was expected to matter"
        )

    img, Lgrad = gradient_moment_row_matrix(POSE_FULL, FULL, weight)
    np.testing.assert_array_equal(img, full_stack[0])
    rel_grad = row_errors(Lgrad, Lfd)  # measured 6.1e-5 (the finite differences' truncation)
    assert rel_grad.max() <= 3e-4, report(Lgrad, Lfd, "eq. (15) with gradient moments, a = 650", 3e-4)
