"""Robust luminance, LuminanceFeature(robust="tukey" | "huber") (rust/robust.rs): the weights
against hand-computed cases, the one-pass weighted normal equations against NumPy, the law
reweighting at every step, and a closed loop with an occluder."""

from __future__ import annotations

import math

import numpy as np
import pytest

import photomoments as pm
from photomoments.features.robust import HUBER_K, MAD_TO_SIGMA, TUKEY_C, robust_weights

CAM = pm.Camera(160, 120, 200.0, 200.0, 80.0, 60.0)


def test_the_weights_by_hand():
    # e = (-1, 0, 1, 2, 100): med 1, |e - med| = (2, 1, 0, 1, 99), MAD 1, σ = 1.4826.
    e = np.array([-1.0, 0.0, 1.0, 2.0, 100.0])
    u = np.array([2.0, 1.0, 0.0, 1.0, 99.0]) / MAD_TO_SIGMA
    tukey = [(1 - (x / TUKEY_C) ** 2) ** 2 if x < TUKEY_C else 0.0 for x in u]
    huber = [1.0 if x <= HUBER_K else HUBER_K / x for x in u]
    np.testing.assert_allclose(robust_weights(e, "tukey"), tukey, rtol=1e-15)
    np.testing.assert_allclose(robust_weights(e, "huber"), huber, rtol=1e-15)
    assert robust_weights(e, "tukey")[-1] == 0.0 and robust_weights(e, "huber")[-1] == pytest.approx(0.0201, abs=1e-4)
    # more than half the residuals at the median: σ = 0, those count and the rest drop out
    np.testing.assert_array_equal(robust_weights(np.array([0.0, 0.0, 0.0, 5.0]), "tukey"), [1, 1, 1, 0])


@pytest.fixture(scope="module")
def images():
    rng = np.random.default_rng(4)
    x, y = np.meshgrid(np.linspace(-1, 1, CAM.width), np.linspace(-1, 1, CAM.height))
    desired = 0.5 + 0.2 * np.sin(5 * x + 1) * np.cos(4 * y) + 0.05 * rng.standard_normal(CAM.shape)
    current = np.roll(desired, 2, axis=1) + 0.01
    current[30:60, 40:90] = 0.95  # an occluder
    return desired, current


@pytest.mark.parametrize("estimator", ["tukey", "huber"])
@pytest.mark.parametrize("where", ["desired", "current", "mean"])
def test_weighted_normal_equations_equal_numpys(images, estimator, where):
    # Measured: H 1.0e-15, g 3.1e-14 relative, (Σ w e²)^½ 4.5e-13 absolute (of ~70).
    f = pm.LuminanceFeature(CAM, robust=estimator)
    des, cur = (f.measure(images[0]), None)
    cur = f.measure(images[1], reference=des)
    terms = {"desired": [(1.0, des, None)], "current": [(1.0, cur, None)]}.get(
        where, [(0.5, cur, None), (0.5, des, None)]
    )
    H, g, norm = f.normal_equations(cur, des, terms)
    L = sum(c * pm.LuminanceFeature(CAM).interaction(m, p) for c, m, p in terms)
    e = f.error(cur, des)
    w = robust_weights(e, estimator)
    assert 0.5 < w.mean() < 0.99  # the occluder's pixels weigh less
    np.testing.assert_allclose(H, (L * w[:, None]).T @ L, rtol=0, atol=1e-13 * np.abs(H).max())
    np.testing.assert_allclose(g, L.T @ (w * e), rtol=0, atol=1e-12 * np.abs(g).max())
    assert norm == pytest.approx(math.sqrt(np.sum(w * e * e)), rel=1e-12)


def test_the_law_reweights_at_every_step(images):
    law = pm.Servo(pm.LuminanceFeature(CAM, robust="tukey"), images[0], interaction="desired")
    assert law._H_star_damped is None  # H* is not kept: the weights change the Hessian
    plain = pm.Servo(pm.LuminanceFeature(CAM), images[0], interaction="desired")
    assert plain._H_star_damped is not None
    assert not np.allclose(law.step(images[1]).velocity, plain.step(images[1]).velocity, rtol=0.05)


def test_bad_options_are_named():
    with pytest.raises(ValueError, match="robust must be one of tukey, huber"):
        pm.LuminanceFeature(CAM, robust="cauchy")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="not built"):
        pm.LuminanceFeature(CAM, robust="tukey", photometric="affine")
    assert "robust='huber'" in repr(pm.LuminanceFeature(CAM, robust="huber"))


@pytest.mark.slow  # 15 s: two runs of 300 robust steps at 640x480
def test_an_occluder_moves_plain_luminance_and_not_the_robust_one():
    # random-6dof's start 1 of 8 (seed 0, 0-2 cm), the photograph, one patch of 5 % in every
    # current image: measured plain luminance 1.62 mm (not converged), Tukey 0.51 mm, 0.015 deg.
    from photomoments.app.bench.run import bench_run

    plain = bench_run("random-6dof", "hopper", "luminance", "occlusion:0.05", 1, count=8, seed=0)
    robust = bench_run("random-6dof", "hopper", "luminance:robust=tukey", "occlusion:0.05", 1, count=8, seed=0)
    assert not plain["converged"] and plain["translation_error_m"] > 1.5e-3
    assert robust["converged"] and robust["translation_error_m"] < 0.6e-3
