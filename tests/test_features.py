"""Features of eqs. (33) and (44): exact ∂s/∂m, and the sparse structure of eqs. (35), (45)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import photomoments as pm
from photomoments.features import FEATURE_MOMENTS, scara_features, six_dof_features, wrap_alpha


def blob_moments(seed=0, order=4):
    """Moments of an anisotropic textured blob on a black surround, well inside the view."""
    cam = pm.Camera.default()
    x, y = cam.grid()
    rng = np.random.default_rng(seed)
    c, s = math.cos(0.4), math.sin(0.4)
    xr, yr = c * (x - 0.03) + s * (y + 0.02), -s * (x - 0.03) + c * (y + 0.02)
    img = 200 * np.exp(-((xr / 0.12) ** 2 + (yr / 0.07) ** 2) ** 2) * (1 + 0.3 * np.sin(40 * x + 3 * rng.random()) * np.cos(25 * y))
    img += 80 * np.exp(-(((x + 0.06) / 0.03) ** 2 + ((y - 0.05) / 0.04) ** 2))  # breaks the symmetry
    return pm.MomentEngine(cam, order, pm.UniformWeight(), warn_border=False).moments(img)


@pytest.mark.parametrize("fn", [scara_features, six_dof_features])
def test_jacobian_matches_finite_differences(fn):
    m = blob_moments()
    f = fn(m, m00_star=0.9 * m[0, 0], z_star=1.2)
    assert f.ds_dm.shape == (len(f.s), len(FEATURE_MOMENTS))
    for k, (p, q) in enumerate(FEATURE_MOMENTS):
        h = 1e-6 * max(abs(m[p, q]), 1e-3 * abs(m[0, 0]))
        mp, mm = m.copy(), m.copy()
        mp[p, q] += h
        mm[p, q] -= h
        fd = (fn(mp, 0.9 * m[0, 0], 1.2).s - fn(mm, 0.9 * m[0, 0], 1.2).s) / (2 * h)
        np.testing.assert_allclose(
            f.ds_dm[:, k], fd, rtol=1e-5, atol=1e-7 * np.abs(f.ds_dm).max(), err_msg=f"d s / d m{p}{q}"
        )


@pytest.mark.parametrize("six_dof", [False, True])
def test_rust_features_equal_the_python_reference(six_dof):
    from reference import features_reference

    for seed in range(3):
        m = blob_moments(seed)
        fn = six_dof_features if six_dof else scara_features
        f = fn(m, 0.8 * m[0, 0], 1.7)
        s, jac = features_reference(m, six_dof, 0.8 * m[0, 0], 1.7)
        np.testing.assert_allclose(f.s, s, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(f.ds_dm, jac, rtol=1e-10, atol=1e-12 * np.abs(jac).max())


def test_values_follow_definitions():
    m = blob_moments()
    f = scara_features(m, m00_star=m[0, 0], z_star=2.0)
    xg, yg = m[1, 0] / m[0, 0], m[0, 1] / m[0, 0]
    mu20 = m[2, 0] - m[0, 0] * xg**2
    mu02 = m[0, 2] - m[0, 0] * yg**2
    mu11 = m[1, 1] - m[0, 0] * xg * yg
    np.testing.assert_allclose(f.s, [2 * xg, 2 * yg, 2.0, 0.5 * math.atan2(2 * mu11, mu20 - mu02)], rtol=1e-12)


def _L_s(fn, m, plane, weight, m00_star, z_star):
    f = fn(m, m00_star, z_star)
    return f.ds_dm @ pm.interaction_matrix(m, 3, plane, weight)


def test_scara_structure_eq35():
    """UWPM, fronto-parallel plane at the desired depth: L_sr restricted to (vx, vy, vz, ωz)."""
    m = blob_moments()
    z = 1.3
    L = _L_s(scara_features, m, (0, 0, 1 / z), pm.UniformWeight(), m[0, 0], z)
    f = scara_features(m, m[0, 0], z)
    xn, yn = f.s[0], f.s[1]
    want = np.array([[-1, 0, 0, yn], [0, -1, 0, -xn], [0, 0, -1, 0], [0, 0, 0, -1]])
    np.testing.assert_allclose(L[:, [0, 1, 2, 5]], want, atol=1e-9)


def test_six_dof_structure_eq45():
    """UWPM, fronto-parallel: translations act on (x_n, y_n, a_n) only, as -I3 (eq. 35's sign;
    eq. 45 prints I3), r_P1, r_P2 do not see ωz, α sees only ωz among the rotations' last column."""
    m = blob_moments()
    z = 0.8
    L = _L_s(six_dof_features, m, (0, 0, 1 / z), pm.UniformWeight(), m[0, 0], z)
    f = six_dof_features(m, m[0, 0], z)
    xn, yn = f.s[0], f.s[1]
    np.testing.assert_allclose(L[:3, :3], -np.eye(3), atol=1e-9)
    np.testing.assert_allclose(L[3:, :3], 0, atol=1e-9 * np.abs(L[3:]).max())
    np.testing.assert_allclose(L[:, 5], [yn, -xn, 0, 0, 0, -1], atol=1e-9 * np.abs(L[3:5]).max())
    E = L[3:5, 3:5]
    assert abs(np.linalg.det(E)) > 1e-6 * np.abs(E).max() ** 2, "r_P1, r_P2 must control ωx, ωy"
    assert np.linalg.matrix_rank(L) == 6


def test_wpm_breaks_the_sparsity_but_keeps_wz_column():
    w = pm.RadialWeight(a=2500)
    cam = pm.Camera.default()
    img = pm.bundled_image()
    m = pm.MomentEngine(cam, 8, w).moments(img)
    Lw = _L_s(six_dof_features, m, (0, 0, 1.0), w, m[0, 0], 1.0)
    Lu = _L_s(six_dof_features, m, (0, 0, 1.0), pm.UniformWeight(), m[0, 0], 1.0)
    np.testing.assert_allclose(Lw[:, 5], Lu[:, 5], rtol=1e-12, atol=1e-15)
    assert np.abs(Lw[3:, :3]).max() > 1e-3  # no longer zero


@pytest.mark.parametrize(
    "e,want",
    [(0.1, 0.1), (math.pi / 2, math.pi / 2), (-math.pi / 2, math.pi / 2), (math.pi - 0.1, -0.1), (-math.pi + 0.2, 0.2), (3 * math.pi + 0.3, 0.3)],
)
def test_wrap_alpha(e, want):
    assert wrap_alpha(e) == pytest.approx(want, abs=1e-12)
    assert -math.pi / 2 < wrap_alpha(e) <= math.pi / 2


def test_nothing_in_view():
    m = np.zeros((5, 5))
    with pytest.raises(ValueError, match="nothing in view"):
        scara_features(m, 1.0, 1.0)
    with pytest.raises(ValueError, match="order 3"):
        scara_features(np.ones((3, 3)), 1.0, 1.0)
    with pytest.raises(ValueError, match="Z"):
        scara_features(blob_moments(), 1.0, -1.0)
