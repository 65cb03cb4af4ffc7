"""One control step at 640x480 (moments, features, L_s, solve), and its parts."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.features import feature_interaction, six_dof_features

CAM = pm.Camera.default()
GROUP = "control step, 640x480: float64 image from the simulator, uint8 as a camera gives"


@pytest.fixture(scope="module")
def images():
    scene = sim.PlanarScene(pm.bundled_image(), 1.6)
    desired = scene.render(CAM, sim.pose((0, 0, 1.0)))
    current = scene.render(CAM, sim.pose((0.01, -0.005, 1.02), (0.5, -0.3, 3.0)))
    return desired, current


def servo(desired, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pm.BorderLeakWarning)
        return pm.Servo(CAM, desired, **kw)


@pytest.mark.benchmark(group=GROUP)
@pytest.mark.parametrize(
    "features,interaction", [("wpm6", "desired"), ("wpm6", "current"), ("wpm4", "mean"), ("uwpm6", "current")]
)
def test_step_moments(benchmark, images, features, interaction):
    desired, current = images
    s = servo(desired, features=features, interaction=interaction)
    step = benchmark(s.step, current)
    assert step.status == "ok"


@pytest.mark.benchmark(group=GROUP)
def test_step_wpm6_current_uint8(benchmark, images):
    # The same step on the image as an 8-bit camera gives it (a quarter of the bytes to read).
    desired, current = images
    s = servo(desired, features="wpm6", interaction="current")
    step = benchmark(s.step, np.clip(np.round(current), 0, 255).astype(np.uint8))
    assert step.status == "ok"


@pytest.mark.benchmark(group=GROUP)
@pytest.mark.parametrize("mu", [0.0, 0.01])
def test_step_luminance(benchmark, images, mu):
    desired, current = images
    s = servo(desired, features="luminance", mu=mu)
    assert benchmark(s.step, current).status == "ok"


@pytest.mark.benchmark(group=GROUP)
@pytest.mark.parametrize(
    "options",
    [{"photometric": "affine"}, {"photometric": "affine", "field": 2}, {"photometric": "affine", "field": 4}],
    ids=["zn", "zn-field2", "zn-field4"],
)
def test_step_luminance_normalised(benchmark, images, options):
    # ZN-SSD and luminance less its light field (features/field.py), L at the desired image.
    desired, current = images
    s = pm.Servo(pm.LuminanceFeature(CAM, **options), desired, interaction="desired")
    assert benchmark(s.step, current).status == "ok"


@pytest.mark.benchmark(group=GROUP)
@pytest.mark.parametrize("interaction", ["desired", "current"])
def test_step_dct(benchmark, images, interaction):
    # DCT-VS, k = 32: the coefficients (and, with the current L̂, L_s from the gradient) in Rust.
    desired, current = images
    s = servo(desired, features="dct", interaction=interaction)
    assert benchmark(s.step, current).status == "ok"


@pytest.mark.benchmark(group=GROUP)
@pytest.mark.parametrize("interaction", ["desired", "current"])
def test_step_pca(benchmark, images, interaction):
    # PCA-VS, k = 32, learnt from 100 views: s = U (x - x̄) reads the 32 x 285 200 basis (73 MB)
    # once a step; with the current L̂ (its default) L_s = U L_I reads it again.
    desired, current = images
    scene = sim.PlanarScene(pm.bundled_image(), 1.6)
    f = pm.PCAFeature.learn(CAM, sim.learning_views(scene, CAM, sim.pose((0, 0, 1.0)), 100, seed=1))
    s = pm.Servo(f, desired, interaction=interaction)
    assert benchmark(s.step, current).status == "ok"


@pytest.mark.benchmark(group=GROUP)
def test_step_pgm(benchmark, images):
    # PGM-VS, λ_g = 4 px, L̂ at the desired image: the current image's mixture (two separable
    # passes of 25 taps) and the luminance pass over it.
    desired, current = images
    s = servo(desired, features="pgm")
    assert benchmark(s.step, current).status == "ok"


@pytest.mark.benchmark(group=GROUP)
@pytest.mark.parametrize("bins", [8, 64])
def test_step_mi(benchmark, images, bins):
    # MI-VS, H at the desired image: the current image's 5-point gradient, the joint
    # histogram, then the per-pixel weights' pass for the gradient.
    desired, current = images
    s = servo(desired, features="mi", bins=bins)
    assert benchmark(s.step, current).status == "ok"


PARTS = "parts of the wpm6 step (current L̂)"


@pytest.fixture(scope="module")
def wpm6(images):
    desired, current = images
    s = servo(desired, features="wpm6", interaction="current")
    m = s.feature.engine.moments(current)
    f = six_dof_features(m, s.desired.m00_star, 1.0)
    return s, current, m, f


@pytest.mark.benchmark(group=PARTS)
def test_part_moments_order8_radial_float32(benchmark, wpm6):
    s, current, _, _ = wpm6
    benchmark(s.feature.engine.moments, current)


@pytest.mark.benchmark(group=PARTS)
def test_part_measure(benchmark, wpm6):
    s, current, _, _ = wpm6
    benchmark(s.feature.measure, current, reference=s.desired)


@pytest.mark.benchmark(group=PARTS)
def test_part_features_and_jacobian(benchmark, wpm6):
    s, _, m, _ = wpm6
    benchmark(six_dof_features, m, s.desired.m00_star, 1.0)


@pytest.mark.benchmark(group=PARTS)
def test_part_feature_interaction(benchmark, wpm6):
    s, _, m, f = wpm6
    benchmark(feature_interaction, f, m, (0.0, 0.0, 1.0), s.feature.weight)


@pytest.mark.benchmark(group=PARTS)
def test_part_inverse_condition_and_velocity_numpy(benchmark, wpm6):
    # What the law did before _core.solve_square.
    L = np.random.default_rng(0).random((6, 6)) + np.eye(6)
    e = np.ones(6)

    def solve():
        inv = np.linalg.inv(L)
        return np.abs(L).sum(axis=0).max() * np.abs(inv).sum(axis=0).max(), -(inv @ e)

    benchmark(solve)


@pytest.mark.benchmark(group=PARTS)
def test_part_inverse_condition_and_velocity_rust(benchmark, wpm6):
    from photomoments import _core

    L = np.random.default_rng(0).random((6, 6)) + np.eye(6)
    benchmark(_core.solve_square, L, np.ones(6), 1.0, 1e12)
