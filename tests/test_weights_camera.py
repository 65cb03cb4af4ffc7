"""Camera and weights: construction-time validation, border leak, warnings."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import photomoments as pm


def test_default_camera_is_the_papers():
    cam = pm.Camera.default()
    assert (cam.width, cam.height, cam.px, cam.py, cam.u0, cam.v0) == (640, 480, 800, 800, 320, 240)
    x0, x1, y0, y1 = cam.extent()
    # The pixel centres: x1 = (639 - 320) / 800, y1 = (479 - 240) / 800, exactly (one rounding each).
    assert (x0, x1, y0, y1) == (-0.4, 319 / 800, -0.3, 239 / 800)
    assert cam.shape == (480, 640) and cam.pixel_area == 1 / 640000


def test_pixel_normalized_round_trip():
    cam = pm.Camera(100, 80, 120.0, 110.0, 49.5, 40.25)
    u = np.array([0.0, 10.5, 99.0])
    v = np.array([0.0, 70.0, 79.0])
    x, y = cam.pixel_to_normalized(u, v)
    # measured 0 on these points, 5.3e-15 worst over 1e5 random (u, v) in the image; 1 ulp of 99 is 1.4e-14
    np.testing.assert_allclose(cam.normalized_to_pixel(x, y), (u, v), rtol=0, atol=1.5e-14)
    assert cam.pixel_to_normalized(49.5, 40.25) == (0.0, 0.0)
    gx, gy = cam.grid()
    assert gx.shape == cam.shape and gx[0, 0] == x[0] and gy[-1, 0] == y[-1]
    bx, _ = cam.border()
    assert len(bx) == 2 * (100 + 80)


@pytest.mark.parametrize(
    "args,exc",
    [
        ((0, 480, 800, 800, 320, 240), ValueError),
        ((640.0, 480, 800, 800, 320, 240), TypeError),
        ((640, 480, -1, 800, 320, 240), ValueError),
        ((640, 480, 800, float("nan"), 320, 240), ValueError),
        ((640, 480, 800, 800, float("inf"), 240), ValueError),
        ((640, 480, 800, 800, 320, "a"), TypeError),
        ((True, 480, 800, 800, 320, 240), TypeError),
    ],
)
def test_camera_validation(args, exc):
    with pytest.raises(exc):
        pm.Camera(*args)


@pytest.mark.parametrize(
    "make,exc",
    [
        (lambda: pm.RadialWeight(a=-1.0), ValueError),
        (lambda: pm.RadialWeight(a=float("nan")), ValueError),
        (lambda: pm.RadialWeight(a=float("inf")), ValueError),
        (lambda: pm.RadialWeight(k=0.0), ValueError),
        (lambda: pm.RadialWeight(k=float("nan")), ValueError),
        (lambda: pm.RadialWeight(a="650"), TypeError),
        (lambda: pm.PolynomialWeight({(2, 0): float("nan")}), ValueError),
        (lambda: pm.PolynomialWeight({(-1, 0): 1.0}), ValueError),
        (lambda: pm.PolynomialWeight({(1,): 1.0}), ValueError),
        (lambda: pm.PolynomialWeight([1.0]), TypeError),
        (lambda: pm.WeightMap(np.full((3, 3), np.inf)), ValueError),
        (lambda: pm.WeightMap(np.ones(3)), ValueError),
        (lambda: pm.WeightMap(np.ones((0, 3))), ValueError),
        (lambda: pm.WeightMap(np.array([["a"]])), TypeError),
    ],
)
def test_weight_validation(make, exc):
    with pytest.raises(exc):
        make()


def test_radial_border_leak_matches_notes():
    """docs/paper-notes.md: a = 650 leaves w = 0.005 at the middle of the top/bottom edges and 6e-8 at
    the middle of the left/right edges; 21 % of the pixels above 0.5, 55 % above 0.01.
    Asserted here as the exact values those figures round."""
    cam = pm.Camera.default()
    w = pm.RadialWeight(a=650)
    # exp(-650 r^4) at the top-middle pixel centre (y = -0.3) and at x = -0.4: 0.0051694, 5.934e-8.
    # Measured equal to the last bit (the same exponent, rounded once in another order).
    assert w.evaluate(0.0, -0.3) == pytest.approx(math.exp(-650 * 0.3**4), rel=1e-15)
    assert w.evaluate(-0.4, 0.0) == pytest.approx(math.exp(-650 * 0.4**4), rel=1e-15)
    with pytest.warns(pm.BorderLeakWarning, match="border"):
        border = w.border_max(cam)
    # bottom row, x = 0: w = 0.0056; measured 6.7e-16 relative (the exponent -5.2 carries ~1 ulp)
    assert border == pytest.approx(math.exp(-650 * (239 / 800) ** 4), rel=5e-15)
    # Coverage is a pixel count over 640 x 480 = 307200: exactly 65681 above 0.5 (21.38 %) and
    # 169209 above 0.01 (55.08 %). The pixel nearest each threshold is 1.7e-4 (0.5) and 5.3e-4
    # (0.01) away from it, relatively: no rounding of exp can move a pixel across.
    assert w.coverage(cam, 0.5) == 65681 / 307200
    assert w.coverage(cam, 0.01) == 169209 / 307200
    assert pm.RadialWeight(a=2500).border_leak(cam) < 1e-8  # measured 2.24e-9 = exp(-2500 (239/800)^4)


def test_engine_warns_for_leaky_weights_only():
    cam = pm.Camera.default()
    with pytest.warns(pm.BorderLeakWarning):
        pm.MomentEngine(cam, 8, pm.RadialWeight(a=650))
    with pytest.warns(pm.BorderLeakWarning, match="black surround"):
        pm.MomentEngine(cam, 4, pm.UniformWeight())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pm.MomentEngine(cam, 8, pm.RadialWeight(a=2500))
        pm.MomentEngine(cam, 8, pm.RadialWeight(a=650), warn_border=False)
        pm.MomentEngine(cam, 4, pm.WeightMap(np.ones(cam.shape)))  # no closed form to break


def test_vanishing_on_gives_the_requested_leak():
    cam = pm.Camera.default()
    for leak in (1e-3, 1e-6, 1e-12):
        w = pm.RadialWeight.vanishing_on(cam, leak)
        # measured 2.2e-16, 4.4e-16, 1.1e-15 relative (the exponent ln(leak), up to -27.6, is
        # rounded to a few ulps)
        assert w.border_leak(cam) == pytest.approx(leak, rel=1e-14)
    with pytest.raises(ValueError, match=r"leak must be in \(0, 1\)"):
        pm.RadialWeight.vanishing_on(cam, 2.0)


def test_polynomial_radial_expansion():
    w = pm.PolynomialWeight.radial([2.0, 3.0], k=1.5)
    assert w.terms == {(2, 0): 2.0, (0, 2): 2.0, (4, 0): 3.0, (2, 2): 6.0, (0, 4): 3.0}
    x, y = 0.3, -0.2
    r2 = x * x + y * y
    # measured equal to the last bit; the exponent, 0.28, is summed in another order (<= 1 ulp)
    assert w.evaluate(x, y) == pytest.approx(1.5 * math.exp(-(2 * r2 + 3 * r2 * r2)), rel=1e-15)


def test_weight_that_overflows_on_camera_is_an_error():
    cam = pm.Camera.default()
    with pytest.raises(ValueError, match="not finite"):
        pm.MomentEngine(cam, 2, pm.PolynomialWeight({(2, 0): -1e5}))


def test_weight_map_of_wrong_shape():
    with pytest.raises(ValueError, match="shape"):
        pm.MomentEngine(pm.Camera.default(), 2, pm.WeightMap(np.ones((10, 10))))


def test_the_papers_a_follows_the_camera():
    default = pm.Camera.default()
    assert pm.RadialWeight.for_camera(default).a == 650.0  # exactly the paper's on its camera
    leak = pm.RadialWeight(650.0).border_leak(default)  # 5.64e-3
    for cam in (pm.Camera(320, 240, 870.0, 870.0, 160.0, 120.0), pm.Camera(1920, 1080, 1400.0, 1400.0, 950.0, 545.0)):
        w = pm.RadialWeight.for_camera(cam)
        assert w.border_leak(cam) == pytest.approx(leak, rel=1e-12)
    # ViSP's example camera: the paper's a = 650 keeps 0.80 of the peak on its border
    visp = pm.Camera(320, 240, 870.0, 870.0, 160.0, 120.0)
    assert pm.RadialWeight(650.0).border_leak(visp) == pytest.approx(0.7965, abs=1e-4)
    assert pm.RadialWeight.for_camera(visp).a == pytest.approx(14792.2, rel=1e-5)
    # The WPM features take it by default, without a word (its leak is documented); passed
    # explicitly, it warns of its leak, as a = 650's on 640x480.
    assert pm.MomentFeatures(visp, dof=4).weight.a == pm.RadialWeight.for_camera(visp).a
    with pytest.warns(pm.BorderLeakWarning, match="0.0056"):
        pm.MomentFeatures(visp, dof=4, weight=pm.RadialWeight.for_camera(visp))


@pytest.mark.parametrize("level,fraction", [(0.5, 0.4), (0.01, 0.9), (0.5, 0.21)])
def test_the_papers_rule_covers_the_fraction_asked(level, fraction):
    cam = pm.Camera.default()
    w = pm.RadialWeight.covering(cam, level=level, fraction=fraction)
    assert w.coverage(cam, level) == pytest.approx(fraction, abs=1e-4)  # measured 4.9e-5 at most (ties)
    with pytest.raises(ValueError, match="level and fraction"):
        pm.RadialWeight.covering(cam, level=1.5)


def test_the_papers_two_fractions_and_a_leak_bound_do_not_hold_together():
    # Measured at the default camera (README, "Choosing the weight"): the rule's two fractions hold
    # together (a = 186 gives 40.0 % above 0.5 and 88.7 % above 0.01), but then 0.23 of the
    # peak sits on the border; a leak of 1e-3 needs a >= 867, which keeps 18.5 % and 47.7 %.
    cam = pm.Camera.default()
    rule = pm.RadialWeight.covering(cam, 0.5, 0.4)
    assert rule.a == pytest.approx(185.6, abs=0.1) and rule.coverage(cam, 0.01) == pytest.approx(0.887, abs=1e-3)
    assert rule.border_leak(cam) == pytest.approx(0.228, abs=1e-3)
    tight = pm.RadialWeight.vanishing_on(cam, 1e-3)
    assert tight.a == pytest.approx(867.2, abs=0.1)
    assert tight.coverage(cam, 0.5) == pytest.approx(0.185, abs=1e-3) and tight.coverage(cam, 0.01) == pytest.approx(
        0.477, abs=1e-3
    )
