"""engine.moments against cv2.moments and the fastest NumPy we could write.

Order-8 radially weighted moments (what the WPM interaction matrix of order-3 features
needs), 640x480, uint8 and float32, one thread, versus cv2.moments' order-3 unweighted
moments of the same image and a NumPy separable Vandermonde product in float32.
"""

from __future__ import annotations

import warnings

import cv2
import numpy as np
import pytest

import photomoments as pm

CAM = pm.Camera.default()
ORDER = 8


@pytest.fixture(scope="module")
def image_u8():
    return pm.bundled_image()


@pytest.fixture(scope="module")
def engines():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pm.BorderLeakWarning)
        return {
            "radial": pm.MomentEngine(CAM, ORDER, pm.RadialWeight(a=650.0)),
            "uniform": pm.MomentEngine(CAM, ORDER, pm.UniformWeight()),
            "uniform3": pm.MomentEngine(CAM, 3, pm.UniformWeight()),
        }


class NumpyVandermonde:
    """m = Yᵀ (w ∘ I) X with Vandermonde X (W x n), Y (H x n), float32: the weighting into a
    preallocated buffer, then two BLAS products, the large one first against the thin X.
    The fastest of the variants we tried (see docs/benchmarks.md)."""

    def __init__(self, camera, order, weight):
        x = (np.arange(camera.width) - camera.u0) / camera.px
        y = (np.arange(camera.height) - camera.v0) / camera.py
        n = order + 1
        self.X = np.vander(x, n, increasing=True).astype(np.float32)
        self.YT = np.ascontiguousarray(np.vander(y, n, increasing=True).T.astype(np.float32))
        self.W = weight.weight_map(camera).astype(np.float32)
        self.buf = np.empty_like(self.W)
        self.da = np.float32(camera.pixel_area)
        self.mask = np.add.outer(np.arange(n), np.arange(n)) <= order

    def __call__(self, img):
        np.multiply(img, self.W, out=self.buf)
        return np.where(self.mask, (self.YT @ (self.buf @ self.X)).T * self.da, 0)


GROUP = "order-8 radially weighted moments, 640x480"


@pytest.mark.benchmark(group=GROUP)
def test_photomoments_radial_order8_uint8(benchmark, engines, image_u8):
    benchmark(engines["radial"].moments, image_u8)


@pytest.mark.benchmark(group=GROUP)
def test_photomoments_radial_order8_float32(benchmark, engines, image_u8):
    benchmark(engines["radial"].moments, image_u8.astype(np.float32))


@pytest.mark.benchmark(group=GROUP)
def test_photomoments_uniform_order8_uint8(benchmark, engines, image_u8):
    benchmark(engines["uniform"].moments, image_u8)


@pytest.mark.benchmark(group=GROUP)
def test_photomoments_uniform_order3_uint8(benchmark, engines, image_u8):
    benchmark(engines["uniform3"].moments, image_u8)


@pytest.mark.benchmark(group=GROUP)
def test_cv2_moments_order3_unweighted_uint8(benchmark, image_u8):
    benchmark(cv2.moments, image_u8)


@pytest.mark.benchmark(group=GROUP)
def test_cv2_moments_order3_unweighted_float32(benchmark, image_u8):
    benchmark(cv2.moments, image_u8.astype(np.float32))


@pytest.mark.benchmark(group=GROUP)
def test_numpy_vandermonde_radial_order8_float32(benchmark, image_u8):
    f = NumpyVandermonde(CAM, ORDER, pm.RadialWeight(a=650.0))
    img = image_u8.astype(np.float32)
    ref = pm.MomentEngine(CAM, ORDER, pm.RadialWeight(a=650.0), warn_border=False).moments(image_u8)
    np.testing.assert_allclose(f(img), ref, rtol=1e-3, atol=1e-6 * np.abs(ref).max())  # same quantity
    benchmark(f, img)


@pytest.mark.benchmark(group="batch of 32 images, 640x480, order 8, radial (all cores)")
def test_photomoments_batch_all_cores(benchmark, engines, image_u8):
    stack = np.stack([np.roll(image_u8, k, axis=1) for k in range(32)])
    benchmark(engines["radial"].moments_batch, stack)


@pytest.mark.benchmark(group="batch of 32 images, 640x480, order 8, radial (all cores)")
def test_photomoments_batch_one_by_one(benchmark, engines, image_u8):
    stack = np.stack([np.roll(image_u8, k, axis=1) for k in range(32)])
    benchmark(lambda: [engines["radial"].moments(im) for im in stack])


#: Where the interleaved table waits for the closing summary (conftest.py).
INTERLEAVED = pytest.StashKey[str]()


def test_interleaved_medians(request, engines, image_u8):
    """The targets' ratios as medians over interleaved rounds: in each of 15 rounds every
    contender runs 60 times in turn (median of the 60), so that a slow spell of this shared
    machine hits all of them alike; the table gives the median over the rounds."""
    if not request.config.getoption("benchmark_enable"):  # the addopts disable, the flag enables
        pytest.skip("timing: run with --benchmark-enable")
    import statistics
    import time

    f32 = image_u8.astype(np.float32)
    numpy_f = NumpyVandermonde(CAM, ORDER, pm.RadialWeight(a=650.0))
    radial = engines["radial"].moments
    contenders = {
        "photomoments order 8 radial uint8": lambda: radial(image_u8),
        "photomoments order 8 radial float32": lambda: radial(f32),
        "cv2.moments order 3 uint8": lambda: cv2.moments(image_u8),
        "NumPy order 8 radial float32": lambda: numpy_f(f32),
    }
    rounds: dict[str, list[float]] = {k: [] for k in contenders}
    for _ in range(15):
        for name, fn in contenders.items():
            times = []
            for _ in range(60):
                t0 = time.perf_counter()
                fn()
                times.append(time.perf_counter() - t0)
            rounds[name].append(statistics.median(times))
    med = {k: statistics.median(v) for k, v in rounds.items()}
    cv, npy = med["cv2.moments order 3 uint8"], med["NumPy order 8 radial float32"]
    lines = [f"{'median over 15 interleaved rounds':<40} {'time':>9} {'/ cv2':>7} {'NumPy /':>8}"]
    lines += [f"{k:<40} {v * 1e6:>7.1f}us {v / cv:>6.2f}x {npy / v:>7.2f}x" for k, v in med.items()]
    lines.append("targets: order 8 radial uint8 at most 1.2x cv2; NumPy / photomoments at least 2.5x (uint8, float32)")
    request.config.stash[INTERLEAVED] = "\n".join(lines)
    assert all(v > 0 for v in med.values())
