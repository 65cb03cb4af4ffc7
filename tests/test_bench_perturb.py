"""The benchmark's perturbations (app/bench/perturb.py): parsing, determinism, strength 0 as
the identity, and each effect measured on a small textured image."""

from __future__ import annotations

import numpy as np
import pytest

from photomoments import Camera, sim
from photomoments.app.bench import PERTURBATIONS, Perturbation, PerturbedLaw

H, W = 120, 160
NAMES = [n for n in PERTURBATIONS if n != "none"]


def image(seed: int = 0) -> np.ndarray:
    """A smooth texture in [0.1, 0.9] (blurred noise): what a rendered scene looks like."""
    import cv2

    raw = np.random.default_rng(seed).random((H, W))
    img = cv2.GaussianBlur(raw, (0, 0), 2.0)
    return 0.1 + 0.8 * (img - img.min()) / np.ptp(img)


def at(name: str, which: int = 1) -> Perturbation:
    return Perturbation(name, PERTURBATIONS[name].defaults[which])  # type: ignore[arg-type]


# --- parsing and errors ---


@pytest.mark.parametrize(
    "text, name, strength",
    [
        ("lighting:0.2", "lighting", 0.2),
        ("lights:1", "lights", 1.0),
        ("occlusion:0.1", "occlusion", 0.1),
        ("sensor8:2", "sensor8", 2.0),
        ("blur:1.5", "blur", 1.5),
        ("depth:0.3", "depth", 0.3),
        ("calibration:0.03", "calibration", 0.03),
        ("latency:1", "latency", 1.0),
        ("none", "none", 0.0),
    ],
)
def test_parse(text, name, strength):
    p = Perturbation.parse(text)
    assert (p.name, p.strength) == (name, strength)
    assert str(p) == text
    assert Perturbation.parse(str(p)) == p


def test_unknown_name_lists_the_choices():
    with pytest.raises(ValueError, match=r"perturbation must be one of none, lighting, lights, .*latency, got 'fog'"):
        Perturbation.parse("fog:1")
    with pytest.raises(ValueError, match="perturbation must be one of"):
        Perturbation("fog", 1.0)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "text, message",
    [
        ("lighting:-0.1", "strength must be >= 0"),
        ("blur:11", "strength of blur must be at most 10 \\(pixels\\)"),
        ("lighting:0.5", "strength of lighting must be at most 0.45"),
        ("occlusion:0.6", "strength of occlusion must be at most 0.5"),
        ("latency:1.5", "strength of latency must be a whole number of frames"),
        ("none:1", "strength of none must be at most 0"),
        ("depth:nan", "strength must be finite"),
        ("depth:much", "strength of depth must be a number, got 'much'"),
        ("depth", "perturbation 'depth' needs a strength"),
    ],
)
def test_bad_strengths(text, message):
    with pytest.raises(ValueError, match=message):
        Perturbation.parse(text)


def test_bad_arguments():
    with pytest.raises(TypeError, match="perturbation must be a string"):
        Perturbation.parse(0.2)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="seed must be"):
        at("lights").for_run(-1)
    with pytest.raises(ValueError, match="full_scale must be > 0"):
        at("lights").for_run(1, full_scale=0)
    with pytest.raises(ValueError, match="frame must be"):
        at("lights").for_run(1).current(image(), frame=-1)


def test_the_registry():
    for name, kind in PERTURBATIONS.items():
        assert all(0 <= d <= kind.maximum for d in kind.defaults), name
        assert name == "none" or 0 < kind.defaults[0] < kind.defaults[1], name
        Perturbation(name, kind.defaults[1])  # type: ignore[arg-type]


# --- determinism ---


@pytest.mark.parametrize("name", ["lighting", "lights", "occlusion", "sensor8"])
def test_same_seed_same_images_different_seeds_differ(name):
    p, img = at(name), image()
    a, b, c = (p.for_run(s).current(img, frame=3) for s in (5, 5, 6))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("name", ["depth", "calibration"])
def test_same_seed_same_draws(name):
    p = at(name)
    a, b, c = ((r.depth_factor, r.calibration) for r in (p.for_run(s) for s in (5, 5, 6)))
    assert a == b != c


def test_blur_is_deterministic():
    p, img = at("blur"), image()
    assert np.array_equal(p.for_run(1).current(img, 2), p.for_run(2).current(img, 2))  # no draw at all


# --- strength 0 is the identity ---


@pytest.mark.parametrize("name", list(PERTURBATIONS))
def test_strength_zero_is_the_identity(name):
    run = Perturbation(name, 0.0).for_run(3)  # type: ignore[arg-type]
    img, cam = image(), Camera.default()
    for frame in (0, 1, 7):
        out = run.current(img, frame)
        assert out is img
    assert run.depth(1.8) == 1.8
    assert run.law_camera(cam) == cam
    law = _Recorder()
    assert run.wrap(law) is law


# --- each effect ---


def test_lighting_changes_the_mean_by_its_gain_and_offset():
    img = image()
    for seed in range(5):
        run = at("lighting").for_run(seed)
        assert run.gain != 1 and run.offset != 0
        assert 1 - 2 * 0.2 <= run.gain <= 1 + 2 * 0.2 and abs(run.offset) <= 2 * 0.1
        out = run.current(img, frame=1)
        assert out.mean() == pytest.approx(run.gain * img.mean() + run.offset, rel=1e-12)
        np.testing.assert_allclose(out, run.gain * img + run.offset, rtol=0, atol=1e-15)
        # the same as the study's sensor with that gain and offset
        assert np.array_equal(out, sim.Sensor(gain=run.gain, offset=run.offset).capture(img, 1))


def test_lights_add_a_smooth_positive_field_that_scales_with_strength_and_moves():
    img = image()
    one, half = Perturbation("lights", 1.0).for_run(4), Perturbation("lights", 0.5).for_run(4)
    for frame in (1, 30):
        field = one.current(img, frame) - img
        assert field.min() > 0
        np.testing.assert_allclose(half.current(img, frame) - img, field / 2, rtol=1e-12, atol=1e-15)
        # smooth: the largest step between neighbours is a small part of the peak (σ ≥ 0.1 min(H, W))
        steps = max(np.abs(np.diff(field, axis=0)).max(), np.abs(np.diff(field, axis=1)).max())
        assert steps < 0.1 * field.max()
        assert field.max() <= one.light_peaks.sum() + 1e-12
    assert not np.allclose(one.light_field(img.shape, 1), one.light_field(img.shape, 30))  # they move
    assert 1 <= len(one.lights) <= 4


@pytest.mark.parametrize("strength", [0.01, 0.05, 0.2, 0.5])
def test_occlusion_covers_the_stated_fraction(strength):
    img = image()
    for seed in range(4):
        run = Perturbation("occlusion", strength).for_run(seed)
        mask = run.occlusion_mask(img.shape)
        assert abs(mask.mean() - strength) <= 0.01  # measured at most 0.0019 (rounding the sides)
        out = run.current(img, frame=1)
        assert np.array_equal(out[~mask], img[~mask])
        assert 1 <= len(run.patches(img.shape)) <= 3
        for (r0, r1, c0, c1), value in run.patches(img.shape):
            assert np.all(out[r0:r1, c0:c1] == value) and 0 <= value <= 1
        assert np.array_equal(out, run.current(img, frame=9))  # fixed for the run


def test_sensor8_codes_are_on_the_8bit_grid_with_the_stated_noise():
    flat = np.full((H, W), 100 / 255)
    run = Perturbation("sensor8", 2.0).for_run(1)
    out = run.current(flat, frame=1)
    codes = out * 255
    np.testing.assert_allclose(codes, np.round(codes), rtol=0, atol=1e-9)
    assert codes.std() == pytest.approx(2.0, rel=0.05)  # measured 2.017: σ² + 1/12 of quantization
    assert not np.array_equal(out, run.current(flat, frame=2))  # each frame its own noise
    assert run.sensor == sim.Sensor(bits=8, noise=2 / 255, seed=1)  # the library's sensor


def _gradient_energy(img):
    return float((np.diff(img, axis=0) ** 2).sum() + (np.diff(img, axis=1) ** 2).sum())


def test_blur_reduces_gradient_energy_more_as_it_grows():
    img = image()
    energies = [_gradient_energy(Perturbation("blur", s).for_run(0).current(img, 1)) for s in (0.0, 1.0, 2.0)]
    assert energies[0] > energies[1] > energies[2]
    assert energies[2] < 0.5 * energies[0]
    assert Perturbation("blur", 1.0).for_run(0).current(img, 1).mean() == pytest.approx(img.mean(), abs=1e-3)


def test_depth_and_calibration_factors_within_the_range():
    cam = Camera.default()
    depths = [Perturbation("depth", 0.3).for_run(s).depth_factor for s in range(200)]
    assert 0.7 <= min(depths) < 0.75 and 1.25 < max(depths) <= 1.3
    assert Perturbation("depth", 0.3).for_run(9).depth(2.0) == 2.0 * Perturbation("depth", 0.3).for_run(9).depth_factor
    for seed in range(50):
        run = Perturbation("calibration", 0.03).for_run(seed)
        told = run.law_camera(cam)
        assert told.px == cam.px * run.calibration[0] and told.py == cam.py * run.calibration[1]
        assert all(0.97 <= f <= 1.03 for f in run.calibration) and run.calibration[0] != run.calibration[1]
        assert (told.width, told.height, told.u0, told.v0) == (cam.width, cam.height, cam.u0, cam.v0)
        assert run.current(image(), 1) is not None


class _Recorder:
    """A law that records what it was handed."""

    def __init__(self):
        self.camera = Camera.default()
        self.seen: list[tuple[float, tuple[float, float, float] | None]] = []

    @property
    def feature(self):
        return "the feature"

    def step(self, image, plane=None):
        self.seen.append((float(image[0, 0]), plane))
        return len(self.seen)


@pytest.mark.parametrize("frames", [1, 2])
def test_latency_hands_the_law_an_older_frame(frames):
    law = _Recorder()
    run = Perturbation("latency", frames).for_run(0)
    wrapped = run.wrap(law)
    assert isinstance(wrapped, PerturbedLaw) and wrapped.camera is law.camera and wrapped.feature == "the feature"
    for k in range(1, 7):
        img = np.full((2, 2), float(k))
        wrapped.step(img, plane=(0.0, 0.0, 1.0 / k))
        img[:] = -1  # the loop's array may change afterwards: the wrapper kept a copy
    expected = [max(1, k - frames) for k in range(1, 7)]
    assert [v for v, _ in law.seen] == expected
    assert [p for _, p in law.seen] == [(0.0, 0.0, 1.0 / k) for k in expected]


# --- the current images only ---


@pytest.mark.parametrize("name", NAMES)
def test_only_current_images_are_transformed(name):
    """A run touches nothing but what `current` is handed: the desired image is never passed
    in, and an input is never written to."""
    img = image()
    keep = img.copy()
    run = at(name).for_run(2)
    run.current(img, frame=1)
    assert np.array_equal(img, keep)


# --- in the loop ---


def test_latency_and_calibration_in_the_loop():
    """sim.simulate with the wrapped law: its first two steps see frame 1's image (the same
    error twice), and a law one frame late, told a 3 % wrong px and py, still converges."""
    import photomoments as pm

    cam = Camera.default()
    scene = sim.PlanarScene(pm.bundled_image(), 1.6)
    cdMo, start = sim.pose((0, 0, 1.0)), sim.pose((0.02, -0.01, 1.05), (0, 0, 3))
    told = Perturbation("calibration", 0.03).for_run(1).law_camera(cam)
    assert told != cam
    servo = pm.Servo(told, scene.render(cam, cdMo), features="wpm4", depth=1.0, interaction="current", gain=1.0)
    assert Perturbation("latency", 0).for_run(0).wrap(servo, camera=told) is servo
    late = Perturbation("latency", 1).for_run(0).wrap(servo, camera=cam)
    assert late.camera == cam and servo.camera == told  # simulate renders with the true camera
    tr = sim.simulate(late, scene, start, cdMo, iterations=150, dt=0.1, threshold=1e-6)
    assert np.array_equal(tr.errors[0], tr.errors[1]) and not np.array_equal(tr.errors[1], tr.errors[2])
    # the same images at the goal: the wrong intrinsics move only the interaction matrix
    assert tr.converged and tr.final_translation_error < 1e-5  # measured 5.1e-7 (no error: 5.8e-7)
