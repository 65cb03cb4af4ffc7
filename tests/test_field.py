"""LuminanceFeature(photometric="affine", field=d): the image less its polynomial light field
of degree d, normalised (features/field.py): invariance, L against the camera's motion, the
degree-0 case against ZN-SSD's own formula, H and g, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import photomoments as pm
from photomoments.features.field import FieldBasis
from physics import (
    CAM,
    FULL,
    POSE_FULL,
    POSE_PATCH,
    check_dense_normal_equations,
    dense_fd_column_errors,
    render_stack,
)


@pytest.fixture(scope="module")
def stack():
    return render_stack(POSE_FULL, FULL)


def polynomial(degree, seed):
    """A random field of `degree` on the camera's image, of order 0.1 to 0.3."""
    rng = np.random.default_rng(seed)
    x = np.linspace(-1, 1, CAM.width)[None, :]
    y = np.linspace(-1, 1, CAM.height)[:, None]
    return sum(0.1 * rng.standard_normal() * x**i * y ** (k - i) for k in range(degree + 1) for i in range(k + 1))


def gaussian_light(centre, sd, peak):
    rows, cols = np.mgrid[0 : CAM.height, 0 : CAM.width]
    return peak * np.exp(-((cols - centre[0]) ** 2 + (rows - centre[1]) ** 2) / (2 * sd**2))


@pytest.mark.parametrize("degree", [0, 1, 3, 5])
def test_the_separable_fit_is_least_squares_on_the_monomials(degree):
    # Against numpy.linalg.lstsq on the monomials x^i y^j, a 64 x 48 image: measured 4.0e-15
    # (residual) and 3.8e-15 (P L) at most, at degree 5 (the monomials' own conditioning).
    basis = FieldBasis(64, 48, 3, degree)
    rng = np.random.default_rng(degree)
    image, L = rng.random((48, 64)), rng.random((42 * 58, 6))
    x, y = np.linspace(-1, 1, 64)[None, :], np.linspace(-1, 1, 48)[:, None]
    powers = [(i, k - i) for k in range(degree + 1) for i in range(k + 1)]
    assert len(basis) == len(powers)
    monomials = [np.broadcast_to(x**i * y**j, image.shape) for i, j in powers]
    phi = np.stack([m[3:-3, 3:-3].ravel() for m in monomials], axis=1)
    beta = np.linalg.lstsq(phi, image[3:-3, 3:-3].ravel(), rcond=None)[0]
    residual, sigma = basis.residual(image, 3)
    np.testing.assert_allclose(residual, image - np.tensordot(beta, monomials, axes=1), rtol=0, atol=1e-14)
    assert sigma == pytest.approx(np.linalg.norm(residual[3:-3, 3:-3]) / np.sqrt(phi.shape[0]), rel=1e-14)
    projected = L - phi @ np.linalg.lstsq(phi, L, rcond=None)[0]
    np.testing.assert_allclose(basis.project_out(L), projected, rtol=0, atol=1e-14)


@pytest.mark.parametrize("degree", [1, 2, 3])
def test_the_feature_does_not_see_a_gain_and_a_field_of_its_degree(stack, degree):
    # Measured: 1.2e-13 at most (s of order 1); a field one degree more is seen (0.14 to 0.63).
    f = pm.LuminanceFeature(CAM, photometric="affine", field=degree, depth=1.05)
    desired = f.measure(stack[0])
    plain = f.error(f.measure(stack[3], reference=desired), desired)
    for seed, g in ((0, 0.5), (1, 2.0), (2, 1.3)):
        lit = f.measure(g * stack[3] + polynomial(degree, seed), reference=desired)
        np.testing.assert_allclose(f.error(lit, desired), plain, rtol=0, atol=5e-13)
        above = f.measure(stack[3] + polynomial(degree + 1, seed) - polynomial(degree, seed), reference=desired)
        assert np.abs(f.error(above, desired) - plain).max() > 0.05


def test_a_gaussian_light_is_mostly_removed(stack):
    # The bench's lights are Gaussians (σ about half the image's side), not polynomials. Of one
    # of σ 240 px and peak 0.2 on the image, the error left relative to ZN-SSD's (degree 0) is
    # measured 58, 27, 10, 3.8, 1.2 % at degrees 1 to 5 (at σ 120 px: 79, 72, 40, 30, 17 %).
    light = gaussian_light((200.0, 300.0), 240.0, 0.2)
    left = []
    for d in range(5):
        f = pm.LuminanceFeature(CAM, photometric="affine", field=d, depth=1.05)
        desired = f.measure(stack[0])
        left.append(np.linalg.norm(f.error(f.measure(stack[0] + light, reference=desired), desired)))
    ratio = np.array(left) / left[0]
    assert np.all(np.diff(ratio) < 0) and ratio[2] < 0.3 and ratio[4] < 0.045, ratio


@pytest.mark.parametrize("degree", [1, 2])
def test_the_interaction_matrix_matches_the_cameras_motion(stack, degree):
    # Per velocity column, max_pixels |L - L_fd| / max_pixels |L_fd|: measured 2.3e-5 to
    # 3.4e-4 (degrees 1 and 2), as ZN-SSD's 2.2e-5 to 3.3e-4 and the raw luminance's with the
    # same renderer (the gradient stencil's error).
    rel = dense_fd_column_errors(pm.LuminanceFeature(CAM, photometric="affine", field=degree, depth=1.05), stack)
    assert rel.max() < 6e-4, rel


def test_degree_zero_is_zn_ssd(stack):
    # The field's formulas with Q = 1/√N against ZN-SSD's own (luminance.py): measured s 1.6e-15
    # apart, L 9.9e-15 of its largest entry.
    zn = pm.LuminanceFeature(CAM, photometric="affine", depth=1.05)
    m = zn.measure(stack[3])
    basis = FieldBasis(CAM.width, CAM.height, zn.border, 0)
    residual, sigma = basis.residual(stack[3], zn.border)
    b_ = zn.border
    np.testing.assert_allclose((residual / sigma)[b_:-b_, b_:-b_], m.s[b_:-b_, b_:-b_], rtol=0, atol=1e-14)
    raw = pm.LuminanceFeature(CAM, depth=1.05)
    L_tilde = raw.interaction(raw.measure(stack[3] / sigma))
    s = m.s[b_:-b_, b_:-b_].ravel()
    L = basis.project_out(L_tilde) - s[:, None] * (L_tilde.T @ s / len(s))[None, :]
    Lzn = zn.interaction(m)
    np.testing.assert_allclose(L, Lzn, rtol=0, atol=5e-14 * np.abs(Lzn).max())


@pytest.mark.parametrize("where", ["desired", "current", "mean"])
def test_normal_equations_equal_the_materialised_ones(stack, where):
    # H kept on the measurement, g and the norm against L from interaction(): measured equal
    # to the last bit for one L (the same matrix), and for the mean L (the generic path).
    f = pm.LuminanceFeature(CAM, photometric="affine", field=2, depth=1.05)
    desired = f.measure(stack[0])
    current = f.measure(1.3 * render_stack(POSE_PATCH, FULL)[0] + polynomial(2, 5), reference=desired)
    check_dense_normal_equations(f, desired, current, where)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="field"):
        pm.LuminanceFeature(CAM, photometric="affine", field=-1)
    with pytest.raises(TypeError, match="field"):
        pm.LuminanceFeature(CAM, photometric="affine", field=1.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="photometric='affine'"):
        pm.LuminanceFeature(CAM, field=2)
    f = pm.LuminanceFeature(CAM, photometric="affine", field=2)
    with pytest.raises(ValueError, match="no contrast inside the border less a polynomial of degree 2"):
        f.measure(0.3 + polynomial(2, 0))
    desired = f.measure(np.random.default_rng(0).random(CAM.shape))
    with pytest.raises(pm.TargetLost, match="no contrast"):
        f.measure(0.3 + polynomial(1, 0), reference=desired)
    bad = np.random.default_rng(1).random(CAM.shape)
    bad[100, 100] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        f.measure(bad, reference=desired)
    assert "field=2" in repr(f)


class CameraLamp:
    """A lamp on the camera: a Gaussian of light fixed in the image (σ 240 px, peak 0.2 of full
    scale, centred off the image's centre) added to every current image, not the desired one."""

    def __init__(self, peak):
        rows, cols = np.mgrid[0 : CAM.height, 0 : CAM.width]
        self.light = peak * np.exp(-((cols - 200.0) ** 2 + (rows - 300.0) ** 2) / (2 * 240.0**2))

    def capture(self, image, frame=0):
        return np.asarray(image, np.float64) + self.light


def test_a_lamp_on_the_camera_moves_zn_ssd_and_not_the_field():
    # The bundled photograph (not the texture the tests above use), 4 dof, from 24 mm and 2 deg
    # away, 80 steps: measured ZN-SSD 12.0 mm from the pose, field=4 0.17 mm (0.011 mm without
    # the lamp, both).
    from photomoments import sim

    scene = sim.PlanarScene(pm.bundled_image(), 1.6)
    cdMo, start = sim.pose((0, 0, 1.0)), sim.pose((0.01, -0.008, 1.02), (0, 0, 2))
    lamp = CameraLamp(0.2 * 255)
    ends = {}
    for field in (0, 4):
        feature = pm.LuminanceFeature(CAM, dof=4, depth=1.0, photometric="affine", field=field)
        servo = pm.Servo(feature, scene.render(CAM, cdMo), interaction="desired")
        tr = sim.simulate(servo, scene, start, cdMo, iterations=80, dt=0.1, threshold=0.0, sensor=lamp)
        ends[field] = tr.final_translation_error
    assert ends[0] > 10e-3 and ends[4] < 0.25e-3, ends
