"""The pure-luminance feature (eqs. 10-11) against a NumPy transcription, and its servo."""

from __future__ import annotations

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim

CAM = pm.Camera(96, 72, 120.0, 118.0, 47.3, 36.1)
PLANE = (0.1, -0.05, 0.8)
BORDER = 5


def numpy_luminance_rows(img, cam, plane, border, stencil="5-point"):
    """Eq. (11) transcribed: L_I rows for the interior pixels, 5-point gradients or ViSP's
    7-tap filter (vpImageFilter::derivativeFilterX: 2047, 913, 112 over 8418)."""
    im = img.astype(np.float64)
    b = border
    rows, cols = slice(b, cam.height - b), slice(b, cam.width - b)

    def shifted(k, axis):  # I[. + k] at the interior pixels
        r = slice(b + k, cam.height - b + k) if axis == 0 else rows
        c = slice(b + k, cam.width - b + k) if axis == 1 else cols
        return im[r, c]

    def deriv(axis):
        f = lambda k: shifted(k, axis)  # noqa: E731
        if stencil == "5-point":
            return (f(-2) - 8 * f(-1) + 8 * f(1) - f(2)) / 12
        return (2047 * (f(1) - f(-1)) + 913 * (f(2) - f(-2)) + 112 * (f(3) - f(-3))) / 8418

    ix = cam.px * deriv(1)
    iy = cam.py * deriv(0)
    x, y = cam.grid()
    x, y = x[b:-b, b:-b], y[b:-b, b:-b]
    A, B, C = plane
    iz = A * x + B * y + C
    cols = [
        ix * iz,
        iy * iz,
        -(x * ix + y * iy) * iz,
        -x * y * ix - (1 + y**2) * iy,
        (1 + x**2) * ix + x * y * iy,
        -y * ix + x * iy,
    ]
    return np.stack([c.ravel() for c in cols], axis=1)


@pytest.fixture(scope="module")
def images():
    rng = np.random.default_rng(4)
    desired = (rng.random(CAM.shape) * 255).astype(np.float32)
    current = (rng.random(CAM.shape) * 255).astype(np.uint8)
    return desired, current


@pytest.mark.parametrize("stencil", ["5-point", "visp-7-tap"])
def test_interaction_matches_numpy(images, stencil):
    desired, _ = images
    feat = pm.LuminanceFeature(CAM, border=BORDER, stencil=stencil)
    L = numpy_luminance_rows(desired, CAM, PLANE, BORDER, stencil)
    got = feat.interaction(feat.measure(desired), PLANE)
    np.testing.assert_array_equal(got, L)  # the same operations in the same order: bit-identical
    if stencil != "5-point":  # and the stencil matters
        assert np.abs(got - numpy_luminance_rows(desired, CAM, PLANE, BORDER)).max() > 0.1 * np.abs(L).max()


@pytest.mark.parametrize("stencil", ["5-point", "visp-7-tap"])
def test_interaction_without_the_feature_is_the_features(images, stencil):
    # L_I straight from the image (no H: _core.luminance_interaction) and from the core's
    # feature once the law has built it: the same bits.
    feat = pm.LuminanceFeature(CAM, border=BORDER, stencil=stencil)
    for img in images:
        direct = feat.interaction(feat.measure(img), PLANE)
        m = feat.measure(img)
        feat._native(m, PLANE)
        np.testing.assert_array_equal(feat.interaction(m, PLANE), direct)
    bad = images[0].copy()
    bad[20, 30] = np.nan
    with pytest.raises(ValueError, match=r"row 20, column 30"):
        feat.interaction(feat.measure(bad), PLANE)
    geometry = (CAM.width, CAM.height, CAM.px, CAM.py, CAM.u0, CAM.v0)
    with pytest.raises(ValueError, match="border must be at least"):
        pm._core.luminance_interaction(*geometry, images[0], PLANE, 1)
    with pytest.raises(ValueError, match="shape"):
        pm._core.luminance_interaction(*geometry, images[0][:, :50], PLANE, BORDER)
    with pytest.raises(ValueError, match="plane"):
        pm._core.luminance_interaction(*geometry, images[0], (0.0, np.inf, 1.0), BORDER)
    with pytest.raises(TypeError, match="image must be"):
        pm._core.luminance_interaction(*geometry, images[0].astype(np.complex128), PLANE, BORDER)


@pytest.mark.parametrize("interaction", ["desired", "current", "mean"])
def test_normal_equations_match_numpy(images, interaction):
    desired, current = images
    feat = pm.LuminanceFeature(CAM, border=BORDER)
    des, cur = feat.measure(desired), feat.measure(current)
    Ld = numpy_luminance_rows(desired, CAM, PLANE, BORDER)
    Lc = numpy_luminance_rows(current, CAM, PLANE, BORDER)
    L = {"desired": Ld, "current": Lc, "mean": 0.5 * (Lc + Ld)}[interaction]
    e = (current.astype(np.float64) - desired.astype(np.float64))[BORDER:-BORDER, BORDER:-BORDER].ravel()
    at = {
        "desired": [(1.0, des, PLANE)],
        "current": [(1.0, cur, PLANE)],
        "mean": [(0.5, cur, PLANE), (0.5, des, PLANE)],
    }[interaction]
    H, g, norm = feat.normal_equations(cur, des, at)
    np.testing.assert_allclose(H, L.T @ L, rtol=1e-13)  # measured 1.3e-14
    np.testing.assert_allclose(g, L.T @ e, rtol=0, atol=5e-14 * np.abs(L.T @ e).max())  # measured 6.1e-15
    # measured 1.2e-16 on an AVX-512 machine, 1.1e-15 on an AVX2 one (the order of the sum)
    assert norm == pytest.approx(np.linalg.norm(e), rel=5e-15)
    np.testing.assert_array_equal(feat.error(cur, des), e)


def test_strided_images_give_the_same_projection(images):
    desired, current = images
    feat = pm.LuminanceFeature(CAM, border=BORDER)
    des = feat.measure(desired)
    at = [(1.0, des, PLANE)]
    strided = current[:, ::-1].copy()[:, ::-1]
    _, g, _ = feat.normal_equations(feat.measure(current), des, at)
    _, gs, _ = feat.normal_equations(feat.measure(strided), des, at)
    np.testing.assert_array_equal(gs, g)


def full_texture_scene():
    return sim.PlanarScene(pm.bundled_image(), 1.6)


# measured (m, deg): Gauss-Newton stops at ‖e‖ < 1e-3 after 28 (desired L) and 27 (current
# L) iterations, 2.5e-8 m and 1.5e-8 m from the pose, 1.7e-6 deg; Levenberg-Marquardt with
# μ = 0.01 is still on its way after 300 iterations, 3.6e-7 m and 2.2e-5 deg away (the damping
# slows the direction where vx and ωy nearly cancel). The mean L̂ has its own algebra test
# above: its closed loop takes 0.2 s per step (two (N, 6) matrices in NumPy).
@pytest.mark.parametrize(
    "mu,interaction,t_max,r_max",
    [(0.0, "desired", 2.5e-7, 2e-5), (0.0, "current", 1.5e-7, 2e-5), (0.01, "desired", 3.6e-6, 2.2e-4)],
)
def test_luminance_converges_from_a_small_displacement(mu, interaction, t_max, r_max):
    cam = pm.Camera.default()
    scene = full_texture_scene()
    cdMo = sim.pose((0, 0, 1.0))
    start = sim.pose((0.03, -0.02, 0.04), (1.0, -1.5, 3.0)) @ cdMo
    servo = pm.Servo(cam, scene.render(cam, cdMo), features="luminance", depth=1.0, mu=mu, interaction=interaction)
    tr = sim.simulate(servo, scene, start, cdMo, iterations=300, dt=0.5, threshold=1e-3)
    assert tr.status == "ok" and tr.final_translation_error < t_max and tr.final_rotation_error_deg < r_max
    assert tr.error_norms[-1] < 1e-5 * tr.error_norms[0]  # measured 3.8e-7 at worst


def test_luminance_bad_input():
    cam = pm.Camera.default()
    scene = full_texture_scene()
    desired = scene.render(cam, sim.pose((0, 0, 1.0)))
    with pytest.raises(ValueError, match="texture"):
        pm.Servo(cam, np.full(cam.shape, 100, np.uint8), features="luminance")
    servo = pm.Servo(cam, desired, features="luminance")
    bad = desired.copy()
    bad[100, 200] = np.inf
    with pytest.raises(ValueError, match=r"NaN or infinite.*row 100, column 200"):
        servo.step(bad)
    bad_desired = desired.copy()
    bad_desired[3, 30] = np.nan
    with pytest.raises(ValueError, match=r"row 3, column 30"):
        pm.Servo(cam, bad_desired, features="luminance")
    with pytest.raises(ValueError, match="shape"):
        servo.step(desired[:, :10])
    for kw, exc in (
        (dict(border=300), ValueError),
        (dict(border=1), ValueError),
        (dict(border=2.5), TypeError),
        (dict(dof=5), ValueError),
        (dict(stencil="sobel"), ValueError),
        (dict(stencil="visp-7-tap", border=2), ValueError),  # the 7-tap filter reaches 3 pixels
    ):
        with pytest.raises(exc, match=r"border|dof|stencil"):
            pm.LuminanceFeature(cam, **kw)
    # A black image is a valid (if distant) luminance measurement, not a lost target.
    step = servo.step(np.zeros(cam.shape, np.uint8))
    assert step.status == "ok" and np.all(np.isfinite(step.velocity))
