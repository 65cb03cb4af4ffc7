"""One MomentEngine, one feature object and one servo's feature shared by many threads give,
bit for bit, what one thread gives (the core holds no per-call state and releases the GIL)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import photomoments as pm

CAM = pm.Camera.default()


@pytest.fixture(scope="module")
def images():
    rng = np.random.default_rng(11)
    out = [(rng.random(CAM.shape) * 255).astype(np.uint8) for _ in range(8)]
    out += [rng.random(CAM.shape).astype(np.float32) for _ in range(8)]
    return out


def test_a_shared_engine_gives_each_thread_the_serial_bits(images):
    engine = pm.MomentEngine(CAM, 8, pm.RadialWeight(a=2500.0))
    serial = [engine.moments(img) for img in images]
    with ThreadPoolExecutor(8) as pool:
        for _ in range(3):  # images handed out in another order each time
            order = np.random.default_rng(_).permutation(len(images))
            got = dict(zip(order, pool.map(lambda i: engine.moments(images[i]), order), strict=True))
            for i, m in got.items():
                assert np.array_equal(m, serial[i])


def test_a_shared_feature_object_gives_each_thread_the_serial_bits(images):
    feature = pm.MomentFeatures(CAM, dof=6, weight=pm.RadialWeight(a=2500.0))
    desired = feature.measure(images[0])

    def run(img):
        m = feature.measure(img, reference=desired)
        return m.s, feature.interaction(m), feature.error(m, desired)

    serial = [run(img) for img in images]
    with ThreadPoolExecutor(8) as pool:
        for got, want in zip(pool.map(run, images), serial, strict=True):
            for a, b in zip(got, want, strict=True):
                assert np.array_equal(a, b)


def test_a_shared_luminance_feature_gives_each_thread_the_serial_bits(images):
    feature = pm.LuminanceFeature(CAM, dof=6)
    desired = feature.measure(images[8])
    frames = images[8:]
    serial = [
        feature.normal_equations(feature.measure(f, reference=desired), desired, [(1.0, desired, None)]) for f in frames
    ]
    with ThreadPoolExecutor(8) as pool:
        got = list(
            pool.map(
                lambda f: feature.normal_equations(
                    feature.measure(f, reference=desired), desired, [(1.0, desired, None)]
                ),
                frames,
            )
        )
    for (H, g, n), (H0, g0, n0) in zip(got, serial, strict=True):
        assert np.array_equal(H, H0) and np.array_equal(g, g0) and n == n0
