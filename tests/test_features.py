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
    img = (
        200
        * np.exp(-(((xr / 0.12) ** 2 + (yr / 0.07) ** 2) ** 2))
        * (1 + 0.3 * np.sin(40 * x + 3 * rng.random()) * np.cos(25 * y))
    )
    img += 80 * np.exp(-(((x + 0.06) / 0.03) ** 2 + ((y - 0.05) / 0.04) ** 2))  # breaks the symmetry
    return pm.MomentEngine(cam, order, pm.UniformWeight(), warn_border=False).moments(img)


# rtol: the worst relative error of the central difference (step 1e-6 relative), measured on
# the AVX-512, AVX2 and scalar kernels' moments: 2.2e-10 (SCARA), 5.1e-7 (six-dof, whose ratio
# invariants are ~2700 and cancel). The 29 structural zeros are zero on both sides.
@pytest.mark.parametrize("fn,rtol", [(scara_features, 2e-9), (six_dof_features, 3e-6)])
def test_jacobian_matches_finite_differences(fn, rtol):
    m = blob_moments()
    f = fn(m, m00_star=0.9 * m[0, 0], z_star=1.2)
    assert f.ds_dm.shape == (len(f.s), len(FEATURE_MOMENTS))
    for k, (p, q) in enumerate(FEATURE_MOMENTS):
        h = 1e-6 * max(abs(m[p, q]), 1e-3 * abs(m[0, 0]))
        mp, mm = m.copy(), m.copy()
        mp[p, q] += h
        mm[p, q] -= h
        fd = (fn(mp, 0.9 * m[0, 0], 1.2).s - fn(mm, 0.9 * m[0, 0], 1.2).s) / (2 * h)
        np.testing.assert_allclose(f.ds_dm[:, k], fd, rtol=rtol, atol=0, err_msg=f"d s / d m{p}{q}")


# Measured over the 3 seeds and the AVX-512, AVX2 and scalar kernels' moments: SCARA s equal
# to the last bit, ds/dm 2.0e-16 relative; six-dof s 2.5e-14, ds/dm 1.6e-12 (the ratio invariants
# cancel). Structural zeros of ds/dm are zero on both sides, hence atol = 0.
@pytest.mark.parametrize("six_dof,rtol_s,rtol_jac", [(False, 1e-15, 1.5e-15), (True, 2e-13, 1e-11)])
def test_rust_features_equal_the_python_reference(six_dof, rtol_s, rtol_jac):
    from reference import features_reference

    for seed in range(3):
        m = blob_moments(seed)
        fn = six_dof_features if six_dof else scara_features
        f = fn(m, 0.8 * m[0, 0], 1.7)
        s, jac = features_reference(m, six_dof, 0.8 * m[0, 0], 1.7)
        np.testing.assert_allclose(f.s, s, rtol=rtol_s, atol=0)
        np.testing.assert_allclose(f.ds_dm, jac, rtol=rtol_jac, atol=0)


def test_values_follow_definitions():
    m = blob_moments()
    f = scara_features(m, m00_star=m[0, 0], z_star=2.0)
    xg, yg = m[1, 0] / m[0, 0], m[0, 1] / m[0, 0]
    mu20 = m[2, 0] - m[0, 0] * xg**2
    mu02 = m[0, 2] - m[0, 0] * yg**2
    mu11 = m[1, 1] - m[0, 0] * xg * yg
    # measured: x_n, y_n, a_n equal to the last bit (a_n = 2 sqrt(1)), α 1.1e-16
    np.testing.assert_allclose(f.s, [2 * xg, 2 * yg, 2.0, 0.5 * math.atan2(2 * mu11, mu20 - mu02)], rtol=1e-15)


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
    # measured 1.5e-15 (AVX2 kernel, OpenBLAS Haswell), 9.3e-16 (AVX-512), 8.9e-16 (scalar)
    np.testing.assert_allclose(L[:, [0, 1, 2, 5]], want, atol=1e-14)


def test_six_dof_structure_eq45():
    """UWPM, fronto-parallel: translations act on (x_n, y_n, a_n) only, as -I3 (eq. 35's sign;
    eq. 45 prints I3), r_P1, r_P2 do not see ωz, α sees only ωz among the rotations' last column."""
    m = blob_moments()
    z = 0.8
    L = _L_s(six_dof_features, m, (0, 0, 1 / z), pm.UniformWeight(), m[0, 0], z)
    f = six_dof_features(m, m[0, 0], z)
    xn, yn = f.s[0], f.s[1]
    # Measured on the AVX-512, AVX2 and scalar kernels (and OpenBLAS's SkylakeX, Haswell and
    # Nehalem kernels for the products): -I3 with its diagonal exact and 8e-18 off it, but the
    # same entries in test_scara_structure_eq35 come out 1-2 ulp off, so 2 ulp of 1 is allowed;
    # the zero block 2.6e-11 of max |L[3:]| = 264 (the ratio invariants cancel); ωz 2.7e-12.
    np.testing.assert_allclose(L[:3, :3], -np.eye(3), atol=4.5e-16)
    np.testing.assert_allclose(L[3:, :3], 0, atol=2e-10 * np.abs(L[3:]).max())
    np.testing.assert_allclose(L[:, 5], [yn, -xn, 0, 0, 0, -1], atol=2e-11 * np.abs(L[3:5]).max())
    E = L[3:5, 3:5]
    # measured |det E| = 0.27 max|E|^2
    assert abs(np.linalg.det(E)) > 0.05 * np.abs(E).max() ** 2, "r_P1, r_P2 must control ωx, ωy"
    assert np.linalg.matrix_rank(L) == 6


def test_wpm_breaks_the_sparsity_but_keeps_wz_column():
    w = pm.RadialWeight(a=2500)
    cam = pm.Camera.default()
    img = pm.bundled_image()
    m = pm.MomentEngine(cam, 8, w).moments(img)
    Lw = _L_s(six_dof_features, m, (0, 0, 1.0), w, m[0, 0], 1.0)
    Lu = _L_s(six_dof_features, m, (0, 0, 1.0), pm.UniformWeight(), m[0, 0], 1.0)
    # Bit for bit: the same ds/dm times ωz columns that are equal bit for bit (see
    # test_interaction.py::test_radial_weight_leaves_wz_column_unchanged); measured equal.
    np.testing.assert_array_equal(Lw[:, 5], Lu[:, 5])
    # no longer zero: measured 2822 (the largest entry of those rows; 2.6e-9 with the UWPM)
    assert np.abs(Lw[3:, :3]).max() > 500


@pytest.mark.parametrize(
    "e,want,tol",
    [  # tol: ~7x the error measured (plain IEEE arithmetic, the same on every CPU)
        (0.1, 0.1, 6e-16),  # measured 8.3e-17
        (math.pi / 2, math.pi / 2, 0.0),  # exact: the boundary case returns math.pi / 2 itself
        (-math.pi / 2, math.pi / 2, 0.0),  # exact, likewise
        (math.pi - 0.1, -0.1, 2.5e-15),  # measured 3.6e-16
        (-math.pi + 0.2, 0.2, 1.2e-15),  # measured 1.7e-16
        (3 * math.pi + 0.3, 0.3, 5e-15),  # measured 7.2e-16
    ],
)
def test_wrap_alpha(e, want, tol):
    assert abs(wrap_alpha(e) - want) <= tol
    assert -math.pi / 2 < wrap_alpha(e) <= math.pi / 2


def test_nothing_in_view():
    m = np.zeros((5, 5))
    with pytest.raises(ValueError, match="nothing in view"):
        scara_features(m, 1.0, 1.0)
    with pytest.raises(ValueError, match="order 3"):
        scara_features(np.ones((3, 3)), 1.0, 1.0)
    with pytest.raises(ValueError, match="Z"):
        scara_features(blob_moments(), 1.0, -1.0)


def test_a_signed_image_whose_m00_is_negative_is_a_lost_target():
    # A signed image (int16, int32, float) can weigh less than nothing: m00 < 0. The features
    # need m00 > 0 (x_g = m10/m00, a_n = Z* sqrt(m00*/m00)): measuring it raises TargetLost,
    # and a Servo step on it returns the status "lost" and no motion, as for m00 = 0.
    cam, img = blob_image()
    desired = np.round(img * 1000).astype(np.int16)
    feat = pm.MomentFeatures(cam, dof=4, weight=pm.RadialWeight(a=2500.0))
    servo = pm.Servo(feat, desired)
    negative = desired - np.int16(500)  # the black surround at -500
    assert feat.engine.moments(negative)[0, 0] < 0
    step = servo.step(negative)
    assert step.status == "lost" and not step.velocity.any()
    for reference in (None, servo.desired):
        with pytest.raises(pm.TargetLost, match="negative pixels of a signed image outweigh the positive"):
            feat.measure(negative, reference=reference)
    # Negative pixels and m00 > 0: the features of the definition, those of the float64 image.
    mixed = desired - np.int16(20)
    assert mixed.min() < 0 < feat.engine.moments(mixed)[0, 0]
    np.testing.assert_array_equal(feat.measure(mixed).s, feat.measure(mixed.astype(np.float64)).s)
    assert servo.step(mixed).status == "ok"


def blob_image():
    cam = pm.Camera.default()
    x, y = cam.grid()
    img = np.exp(-((((x - 0.03) / 0.12) ** 2 + ((y + 0.02) / 0.07) ** 2) ** 2)) * (
        1 + 0.3 * np.sin(40 * x) * np.cos(25 * y)
    )
    img += 0.4 * np.exp(-(((x + 0.06) / 0.03) ** 2 + ((y - 0.05) / 0.04) ** 2))
    return cam, img / img.max()  # peak 1: "auto" and "paper" give the same shift points


@pytest.mark.filterwarnings("ignore::photomoments.BorderLeakWarning")  # UWPM asked for, on a black surround
@pytest.mark.parametrize("mode", ["scaled", "fixed"])
def test_auto_shift_is_the_papers_at_peak_one_and_free_of_the_intensity_unit(mode):
    cam, img = blob_image()
    current = np.roll(img, (7, -11), axis=(0, 1))
    auto = pm.MomentFeatures(cam, dof=6, weight=pm.UniformWeight(), shift="auto", shift_mode=mode)
    paper = pm.MomentFeatures(cam, dof=6, weight=pm.UniformWeight(), shift="paper")

    def r(feature, scale):  # r_P1, r_P2 of the current image against the desired one
        desired = feature.measure(scale * img)
        return feature.measure(scale * current, reference=desired).s[3:5]

    # At the desired image both put P1, P2 sqrt(m00) from the centroid; the fixed mode keeps
    # that length for the current image, whose m00 equals the desired one here (a shift).
    assert np.allclose(r(auto, 1.0), r(paper, 1.0), rtol=1e-12, atol=0)  # measured 0 to rounding
    for scale in (5.0, 255.0):
        assert np.allclose(r(auto, scale), r(auto, 1.0), rtol=1e-12, atol=0)
        assert not np.allclose(r(paper, scale), r(paper, 1.0), rtol=1e-3)  # the paper's moves


@pytest.mark.filterwarnings("ignore::photomoments.BorderLeakWarning")  # UWPM asked for, on a black surround
def test_shift_options_are_checked():
    cam = pm.Camera.default()
    with pytest.raises(ValueError, match="shift"):
        pm.MomentFeatures(cam, shift="far")
    with pytest.raises(ValueError, match="dof=6"):
        pm.MomentFeatures(cam, dof=4, shift=0.3)
    with pytest.raises(ValueError, match='not "paper"'):
        pm.MomentFeatures(cam, shift="paper", shift_mode="fixed")
    assert "shift='paper'" in repr(pm.MomentFeatures(cam, shift="paper", weight=pm.UniformWeight()))
