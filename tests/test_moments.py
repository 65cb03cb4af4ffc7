"""Moments against a plain NumPy float64 reference: every dtype, sizes, orders, weights."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

import photomoments as pm
from reference import moment, pixel_grid, polynomial_weight, radial_weight

DTYPES = [np.uint8, np.uint16, np.int16, np.int32, np.float32, np.float64]
WEIGHTS = ["uniform", "radial", "polynomial", "map"]


def random_image(rng, shape, dtype):
    if dtype == np.uint8:
        return rng.integers(0, 256, shape, dtype=np.uint8)
    if dtype == np.uint16:
        return rng.integers(0, 65536, shape, dtype=np.uint16)
    if dtype in (np.int16, np.int32):  # the whole range, negative pixels included
        info = np.iinfo(dtype)
        return rng.integers(info.min, info.max, shape, dtype=dtype, endpoint=True)
    return (rng.random(shape) * 255).astype(dtype)


def make_weight(kind, cam, rng):
    """(library weight, independent NumPy weight map)."""
    x, y = pixel_grid(cam.width, cam.height, cam.px, cam.py, cam.u0, cam.v0)
    if kind == "uniform":
        return pm.UniformWeight(), np.ones_like(x)
    if kind == "radial":
        a, k = float(rng.uniform(0, 3000)), float(rng.uniform(0.5, 2))
        return pm.RadialWeight(a=a, k=k), radial_weight(x, y, a, k)
    if kind == "polynomial":
        terms = {
            (2, 0): float(rng.uniform(0, 5)),
            (1, 1): float(rng.uniform(-3, 3)),
            (0, 4): float(rng.uniform(0, 900)),
            (3, 0): 1.5,
        }
        return pm.PolynomialWeight(terms, k=0.7), polynomial_weight(x, y, terms, 0.7)
    w = rng.random(cam.shape)
    return pm.WeightMap(w), w


def check_against_reference(engine, image, wref, tol):
    cam = engine.camera
    x, y = pixel_grid(cam.width, cam.height, cam.px, cam.py, cam.u0, cam.v0)
    m = engine.moments(image)
    n = engine.order + 1
    assert m.shape == (n, n) and m.dtype == np.float64
    for p in range(n):
        for q in range(n):
            if p + q > engine.order:
                assert m[p, q] == 0.0
                continue
            ref, scale = moment(image, x, y, wref, p, q, cam.pixel_area)
            # tol is relative to the sum of the terms' magnitudes; the floor, 1e-310, is float64's
            # underflow (terms below 2.2e-308 keep few digits), not a rounding tolerance.
            assert abs(m[p, q] - ref) <= max(tol * scale, 1e-310), (
                f"m[{p},{q}] = {m[p, q]!r}, NumPy {ref!r} (scale {scale:g}), {cam.width}x{cam.height} "
                f"order {engine.order} dtype {image.dtype} weight {engine.weight!r}"
            )
    return m


@st.composite
def cameras(draw):
    width = draw(st.integers(1, 700))
    height = draw(st.integers(1, 500))
    f = draw(st.floats(100, 2000))
    aspect = draw(st.floats(0.8, 1.25))
    u0 = draw(st.floats(-0.2, 1.2)) * width
    v0 = draw(st.floats(-0.2, 1.2)) * height
    # Not a hair off 0 (hypothesis likes v0 = 1e-38): x^p or y^q of the first column or row
    # would underflow into the subnormals, where float64 keeps few digits, and neither side could
    # be compared to any tolerance (y^8 = 1e-320 gave 7e-6 relative, under the old 1e-10 too).
    assume(not (0 < abs(u0) < 1e-9 or 0 < abs(v0) < 1e-9))
    return pm.Camera(width, height, f, f * aspect, u0, v0)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    cam=cameras(),
    order=st.integers(0, 12),
    dtype=st.sampled_from(DTYPES),
    kind=st.sampled_from(WEIGHTS),
    seed=st.integers(0, 2**32 - 1),
)
@example(cam=pm.Camera(1, 1, 800, 800, 0.3, -0.2), order=12, dtype=np.uint8, kind="radial", seed=1)
@example(cam=pm.Camera(3, 1, 800, 800, 1, 0), order=5, dtype=np.float32, kind="map", seed=2)
@example(cam=pm.Camera.default(), order=8, dtype=np.uint8, kind="radial", seed=3)
def test_moments_match_numpy(cam, order, dtype, kind, seed):
    rng = np.random.default_rng(seed)
    with np.errstate(over="ignore"):
        weight, wref = make_weight(kind, cam, rng)
    # With f = 100 and u0 = 1.2 width, x reaches -8 and the polynomial weight's 1.5 x^3 term
    # can make w = 0.7 exp(-P) overflow (the engine then refuses the weight) or w I overflow
    # the sums: errors tested in test_weights_camera.py and test_bad_input.py, not here.
    assume(np.all(np.isfinite(wref)) and np.abs(wref).max() < 1e200)
    engine = pm.MomentEngine(cam, order, weight, warn_border=False)
    # Measured: worst 1.14e-13 of the scale over 9000 examples (2000 each with the AVX-512,
    # AVX2 and scalar kernels, then 3000 more); most are <= 1e-15. The tail is the reference's,
    # not the kernel's: its radial weight rounds the exponent a (x^2 + y^2)^2 in another order
    # than the library's, and exp turns that ulp into a relative error of ~z eps (the two weight
    # maps differ by up to 1.14e-13 themselves), z up to 745 before w underflows.
    check_against_reference(engine, random_image(rng, cam.shape, dtype), wref, tol=1e-12)


@pytest.mark.parametrize(
    "dtype,kind,tol",
    [  # tol: 5-8x the worst relative error (of the scale) measured with the AVX-512, AVX2 and scalar kernels
        pytest.param(np.uint8, "radial", 3e-15, id="uint8-radial"),  # measured 4.3e-16
        pytest.param(np.float32, "uniform", 2e-15, id="float32-uniform"),  # measured 2.5e-16
        pytest.param(np.uint16, "polynomial", 1.5e-15, id="uint16-polynomial"),  # measured 2.8e-16
        pytest.param(np.float64, "map", 1.5e-15, id="float64-map"),  # measured 1.8e-16
    ],
)
@pytest.mark.slow
def test_full_hd_every_dtype(dtype, kind, tol):
    cam = pm.Camera(1920, 1080, 2400.0, 2400.0, 959.5, 539.5)
    rng = np.random.default_rng(11)
    weight, wref = make_weight(kind, cam, rng)
    engine = pm.MomentEngine(cam, 12 if kind == "radial" else 6, weight, warn_border=False)
    check_against_reference(engine, random_image(rng, cam.shape, dtype), wref, tol)


@pytest.mark.parametrize("dtype", DTYPES)
def test_strided_views_equal_their_copies(dtype):
    cam = pm.Camera(101, 67, 500.0, 520.0, 50.0, 33.0)
    rng = np.random.default_rng(5)
    engine = pm.MomentEngine(cam, 7, pm.RadialWeight(a=300.0), warn_border=False)
    big = random_image(rng, (3 * 67 + 1, 2 * 101 + 3), dtype)
    views = {
        "every other column": big[:67, : 2 * 101 : 2],
        "every third row, reversed columns": big[: 3 * 67 : 3, 101 - 1 :: -1][:, :101],
        "offset window": big[1 : 1 + 67, 3 : 3 + 101],
        "transposed": np.ascontiguousarray(big[:101, :67]).T,
        "flipped rows": big[66::-1, :101],
    }
    for name, view in views.items():
        assert view.shape == cam.shape, name
        copy = np.ascontiguousarray(view)
        # Bit for bit (measured so on every kernel): a strided row is loaded one pixel at a time
        # instead of by blocks of 8, but into the same f64 values, w I, and sums b(+ξ) ± b(-ξ).
        np.testing.assert_array_equal(engine.moments(view), engine.moments(copy), err_msg=name)


def test_batch_equals_one_by_one_and_accepts_views():
    cam = pm.Camera(64, 48, 80.0, 80.0, 32.0, 24.0)
    rng = np.random.default_rng(9)
    engine = pm.MomentEngine(cam, 8, pm.RadialWeight(a=650), warn_border=False)
    stack = random_image(rng, (7, 48, 64), np.float32)
    batch = engine.moments_batch(stack)
    assert batch.shape == (7, 9, 9)
    for i in range(7):
        np.testing.assert_array_equal(batch[i], engine.moments(stack[i]))
    np.testing.assert_array_equal(engine.moments_batch(stack[::-2]), batch[::-2])


def test_uint8_and_float64_of_same_values_agree_exactly():
    cam = pm.Camera.default()
    img = np.random.default_rng(1).integers(0, 256, cam.shape, dtype=np.uint8)
    engine = pm.MomentEngine(cam, 8, pm.RadialWeight(a=650), warn_border=False)
    np.testing.assert_array_equal(engine.moments(img), engine.moments(img.astype(np.float64)))


@pytest.mark.parametrize("dtype", [np.int16, np.int32])
def test_signed_images_and_a_negative_m00(dtype):
    # OpenCV's moment test feeds 16-bit signed images. cv2.moments' pixel (row r, column c)
    # sits at (x, y) = (c, r) with unit area: our camera with px = py = 1, u0 = v0 = 0.
    cam = pm.Camera(37, 23, 1.0, 1.0, 0.0, 0.0)
    rng = np.random.default_rng(3)
    img = rng.integers(-9000, 3000, cam.shape, dtype=dtype)  # mostly negative: m00 < 0
    img[0, :2] = np.iinfo(dtype).min, np.iinfo(dtype).max
    engine = pm.MomentEngine(cam, 3, warn_border=False)
    # Every term and partial sum is an integer below 2^53, so any order of summation is exact:
    # equal to the reference and to cv2 (measured so with the AVX-512, AVX2 and scalar kernels).
    m = check_against_reference(engine, img, np.ones(cam.shape), tol=0.0)
    assert m[0, 0] < 0
    np.testing.assert_array_equal(m, engine.moments(img.astype(np.float64)))
    if dtype == np.int16:  # cv2 reads an int32 (N, 2) array as a contour, not as an image
        import cv2

        cv = cv2.moments(img)
        assert [m[p, q] for p, q in pm.moment_indices(3)] == [cv[f"m{p}{q}"] for p, q in pm.moment_indices(3)]


def test_known_closed_form_of_constant_image():
    """m00 of a constant image is the weight integral; m10 of a symmetric grid vanishes."""
    cam = pm.Camera(201, 101, 100.0, 100.0, 100.0, 50.0)
    m = pm.MomentEngine(cam, 2).moments(np.full(cam.shape, 2.0))  # the default weight: no warning
    with pytest.warns(pm.BorderLeakWarning):  # a uniform weight asked for on a full image
        pm.MomentEngine(cam, 2, pm.UniformWeight())
    # Exact: a sum of integers (40602), then one product with dA (measured also equal to
    # 40602 / 10^4 to the last bit).
    assert m[0, 0] == 2.0 * 201 * 101 * cam.pixel_area
    # Exactly 0: the kernel folds the columns about u0 = 100, and b(+ξ) - b(-ξ) = 2 - 2.
    assert m[1, 0] == 0.0
    # The rows are not folded: Σ y_r S_r rounds. Measured 3.0e-16 (the same on every kernel).
    assert abs(m[0, 1]) < 2e-15
    # Σ x² over a symmetric grid: 2 Σ_{k=1}^{100} (k/100)², times rows and dA.
    sx2 = 2 * sum((k / 100.0) ** 2 for k in range(1, 101))
    assert m[2, 0] == pytest.approx(2.0 * sx2 * 101 / 100.0**2, rel=2e-15)  # measured 2.2e-16 (1 ulp)


@pytest.mark.slow
def test_4k_relative_error_against_exact_sum():
    """Against an exactly rounded sum (math.fsum) on 3840x2160: error <= 1.5e-16 of the sum of
    the magnitudes of the terms, and <= 2 ulp of the moment where it does not cancel."""
    cam = pm.Camera(3840, 2160, 4800.0, 4800.0, 1919.5, 1079.5)
    rng = np.random.default_rng(2024)
    # A smooth ramp plus noise: a positive image whose odd moments do not cancel to ~0.
    u = np.arange(cam.width)[None, :]
    img = (rng.random(cam.shape) * 0.5 + 0.2 + 0.3 * u / cam.width).astype(np.float32)
    x, y = pixel_grid(cam.width, cam.height, cam.px, cam.py, cam.u0, cam.v0)
    for weight, w in [(pm.UniformWeight(), np.ones_like(x)), (pm.RadialWeight(a=650), radial_weight(x, y, 650.0))]:
        m = pm.MomentEngine(cam, 3, weight, warn_border=False).moments(img)
        for p, q in [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (3, 0), (1, 2)]:
            terms = (x**p * y**q * w * img.astype(np.float64)).ravel()
            exact = math.fsum(terms) * cam.pixel_area
            scale = math.fsum(np.abs(terms)) * cam.pixel_area
            # measured: worst 2.0e-17 of the scale (AVX2; 1.8e-17 scalar, 1.4e-17 AVX-512)
            assert abs(m[p, q] - exact) <= 1.5e-16 * scale, (weight, p, q, m[p, q], exact)
            if abs(exact) > 1e-3 * scale:  # not a near-cancelling moment: 10 of the 14
                # measured: correctly rounded (error 0) for all 10, on every kernel
                assert abs(m[p, q] - exact) <= 4.5e-16 * abs(exact), (weight, p, q, m[p, q], exact)


def test_weight_map_moments_and_border():
    cam = pm.Camera(40, 30, 50.0, 50.0, 20.0, 15.0)
    w = np.zeros(cam.shape)
    w[5:25, 5:35] = 1.0
    engine = pm.MomentEngine(cam, 3, pm.WeightMap(w))
    img = np.random.default_rng(0).random(cam.shape)
    m = engine.moments(img)
    # measured 0 (AVX-512) and 2.2e-16 (AVX2, scalar kernels), also against math.fsum
    assert m[0, 0] == pytest.approx(img[5:25, 5:35].sum() * cam.pixel_area, rel=2e-15)
    assert pm.WeightMap(w).border_max(cam) == 0.0


def test_no_warning_for_vanishing_weight():
    cam = pm.Camera.default()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pm.MomentEngine(cam, 8, pm.RadialWeight(a=2500))
