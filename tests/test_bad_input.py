"""Bad images give a ValueError or TypeError that names the problem, never a crash."""

from __future__ import annotations

import numpy as np
import pytest

import photomoments as pm


@pytest.fixture(scope="module")
def engine():
    return pm.MomentEngine(pm.Camera(32, 24, 40.0, 40.0, 16.0, 12.0), 4, pm.RadialWeight(a=2500.0))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_pixels(engine, dtype, bad):
    img = np.ones((24, 32), dtype)
    img[5, 7] = bad
    with pytest.raises(ValueError, match=r"NaN or infinite.*row 5, column 7"):
        engine.moments(img)


def test_non_finite_where_weight_is_zero_is_still_caught():
    cam = pm.Camera(8, 6, 10.0, 10.0, 4.0, 3.0)
    w = np.ones(cam.shape)
    w[0, 0] = 0.0
    img = np.ones(cam.shape)
    img[0, 0] = np.inf
    with pytest.raises(ValueError, match="NaN or infinite"):
        pm.MomentEngine(cam, 2, pm.WeightMap(w)).moments(img)


def test_overflow_is_an_error(engine):
    with pytest.raises(ValueError, match="not finite"):
        engine.moments(np.full((24, 32), 1e308))


@pytest.mark.parametrize(
    "image,exc,match",
    [
        (np.ones((24, 32, 3), np.uint8), ValueError, "colour"),
        (np.ones((2, 24, 32)), ValueError, "2-D"),
        (np.ones(24 * 32), ValueError, "2-D"),
        (np.ones((0, 32)), ValueError, "empty"),
        (np.ones((32, 24)), ValueError, r"shape \(32, 24\)"),
        (np.ones((24, 32), np.int64), TypeError, "int64"),
        (np.ones((24, 32), np.int8), TypeError, "int8"),
        (np.ones((24, 32), np.complex128), TypeError, "complex128"),
        (np.ones((24, 32), bool), TypeError, "bool"),
        (np.ones((24, 32), np.float16), TypeError, "float16"),
        ([[1, 2], [3, 4]], ValueError, "shape"),
        ("not an image", ValueError, "2-D"),
    ],
)
def test_bad_images(engine, image, exc, match):
    with pytest.raises(exc, match=match):
        engine.moments(image)


def test_masked_arrays_are_refused(engine):
    with pytest.raises(TypeError, match="masked"):
        engine.moments(np.ma.masked_array(np.ones((24, 32)), mask=np.zeros((24, 32), bool)))


def test_big_endian_is_converted(engine):
    img = np.random.default_rng(0).random((24, 32))
    np.testing.assert_array_equal(engine.moments(img.astype(">f8")), engine.moments(img))


def test_bad_stacks(engine):
    with pytest.raises(ValueError, match="3-D"):
        engine.moments_batch(np.ones((24, 32)))
    with pytest.raises(ValueError, match="no images"):
        engine.moments_batch(np.ones((0, 24, 32)))
    with pytest.raises(ValueError, match="shape"):
        engine.moments_batch(np.ones((2, 32, 24)))
    with pytest.raises(TypeError, match="int64"):
        engine.moments_batch(np.ones((2, 24, 32), np.int64))
    stack = np.ones((3, 24, 32))
    stack[2, 1, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        engine.moments_batch(stack)


def test_native_kernel_rejects_bad_input_without_crashing():
    """The native layer validates on its own too (for callers that bypass the Python API)."""
    k = pm._core.MomentKernel(8, 6, 10.0, 10.0, 4.0, 3.0, 2)
    with pytest.raises(ValueError, match="shape"):
        k.moments(np.ones((6, 9)))
    with pytest.raises(TypeError, match="dtype"):
        k.moments(np.ones((6, 8), np.int64))
    with pytest.raises(TypeError):
        k.moments("x")
    with pytest.raises(ValueError, match="not finite"):
        k.moments(np.full((6, 8), np.nan))
    with pytest.raises(ValueError, match="empty"):
        k.moments(np.ones((0, 8)))
    with pytest.raises(ValueError, match="positive"):
        pm._core.MomentKernel(8, 0, 10.0, 10.0, 4.0, 3.0, 2)
    with pytest.raises(ValueError, match="px must be finite"):
        pm._core.MomentKernel(8, 6, 0.0, 10.0, 4.0, 3.0, 2)
    with pytest.raises(ValueError, match="order must be at most"):
        pm._core.MomentKernel(8, 6, 10.0, 10.0, 4.0, 3.0, 999)
    with pytest.raises(ValueError, match="weight map"):
        pm._core.MomentKernel(8, 6, 10.0, 10.0, 4.0, 3.0, 2, np.ones((5, 8)))
    with pytest.raises(ValueError, match="order"):
        pm._core.interaction_matrix(np.ones((3, 3)), 2, (0.0, 0.0, 1.0), [])


def test_every_image_feature_reads_signed_images():
    # int16 and int32 wherever the other pixel types go: the same values as the float64
    # image (its f64 conversion is exact), bit for bit; int8 and int64 are refused by name.
    cam = pm.Camera(32, 24, 40.0, 40.0, 16.0, 12.0)
    img = np.random.default_rng(2).integers(-200, 900, cam.shape)
    img[3, 4], img[5, 6] = -32768, 32767
    features = [
        pm.MomentFeatures(cam, dof=6, weight=pm.RadialWeight(a=2500.0)),
        pm.LuminanceFeature(cam, border=2),
        pm.DCTFeature(cam, border=2, components=8),
        pm.PGMFeature(cam, spread=1.0, border=3),
    ]
    for f in features:
        want = f.measure(img.astype(np.float64))
        for dtype in (np.int16, np.int32, ">i2"):
            got = f.measure(img.astype(dtype))
            np.testing.assert_array_equal(got.s, want.s, err_msg=f"{f!r} {dtype}")
            np.testing.assert_array_equal(f.interaction(got), f.interaction(want), err_msg=f"{f!r} {dtype}")
        for dtype in (np.int8, np.int64):
            with pytest.raises(TypeError, match=f"dtype {np.dtype(dtype)} is not supported"):
                f.measure(img.astype(dtype))
    engine = pm.MomentEngine(cam, 3, pm.RadialWeight(a=2500.0))
    stack = np.stack([img, -img]).astype(np.int32)
    np.testing.assert_array_equal(engine.moments_batch(stack), engine.moments_batch(stack.astype(np.float64)))
