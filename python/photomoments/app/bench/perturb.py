"""The benchmark's perturbations (issue 19, point 4): what changes between the desired image
and the current ones, or between the world and what the law is told, each with one strength,
so that a method's rate can be drawn against it.

A `Perturbation` is a name and a strength (`Perturbation.parse("lighting:0.2")`);
`for_run(seed)` draws one run's `RunPerturbation`: the transform of the current images
(`current(image, frame)`: the desired image is never passed through it), what the law is
told (`depth(z)`, `law_camera(camera)`) and the wrapper around the law (`wrap(law, camera)`: the
latency, and the true camera for the renderer).
Strength 0 is the identity for every one. The laws of the draws are in docs/benchmark.md.

>>> p = Perturbation.parse("lighting:0.2")
>>> str(p), PERTURBATIONS["lighting"].defaults
('lighting:0.2', (0.1, 0.2))
>>> run = p.for_run(7)
>>> img = np.full((4, 6), 0.5)
>>> bool(np.allclose(run.current(img, frame=1), run.gain * img + run.offset))
True
>>> told = Perturbation.parse("depth:0.3").for_run(7).depth(1.8)   # 1.8 m (1 + ε), |ε| <= 0.3
>>> 1.8 * 0.7 <= told <= 1.8 * 1.3, told == Perturbation("depth", 0.3).for_run(7).depth(1.8)
(True, True)
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ... import checks, sim
from ...camera import Camera
from .latency import PerturbedLaw

if TYPE_CHECKING:
    pass

Name = Literal["none", "lighting", "lights", "occlusion", "sensor8", "blur", "depth", "calibration", "latency"]
NAME: checks.Choice[Name] = checks.Choice("perturbation", Name)


@dataclass(frozen=True)
class PerturbationKind:
    """One perturbation: what its strength means, its units, its largest value, the two
    strengths the benchmark runs it at, and where it comes from."""

    strength: str
    units: str
    maximum: float
    defaults: tuple[float, float]
    source: str
    integer: bool = False


#: Every perturbation by name (the one source of the names: the table of docs/benchmark.md).
PERTURBATIONS: dict[str, PerturbationKind] = {
    "none": PerturbationKind("none (the images and the law as they are)", "-", 0.0, (0.0, 0.0), "the baseline"),
    "lighting": PerturbationKind(
        "s.d. of the gain about 1 (the offset's is s/2 of full scale)",
        "1",
        0.45,
        (0.1, 0.2),
        "dlvs global_lighting_augmentation_std 0.2, bias_std 0.1; the study's --lighting-gain/-offset",
    ),
    "lights": PerturbationKind(
        "scale of the moving lights' peaks (1: each peak |N(0, 0.2)| of full scale)",
        "1",
        5.0,
        (0.5, 1.0),
        "dlvs gaussian_lights_* (gain_std 0.2, max_count 4, base_std 0.5, spread 0.2)",
    ),
    "occlusion": PerturbationKind(
        "fraction of the image under 1-3 patches",
        "fraction of pixels",
        0.5,
        (0.05, 0.2),
        "dlvs scene_cutout_* (1-3 patches, 1-20 %); the study's --occlusion",
    ),
    "sensor8": PerturbationKind(
        "noise s.d. of an 8-bit sensor (0: no sensor)", "8-bit codes", 20.0, (1.0, 2.0), "sim.Sensor(bits=8)"
    ),
    "blur": PerturbationKind("s.d. of cv2.GaussianBlur", "pixels", 10.0, (1.0, 2.0), "defocus, motion"),
    "depth": PerturbationKind(
        "largest relative error of the depth estimate Z*", "fraction", 0.9, (0.15, 0.3), "issue 19"
    ),
    "calibration": PerturbationKind("largest relative error of px and py", "fraction", 0.5, (0.02, 0.05), "issue 19"),
    "latency": PerturbationKind("frames between the image and the law", "frames", 10.0, (1.0, 2.0), "issue 19", True),
}


@dataclass(frozen=True)
class Perturbation:
    """A perturbation and its strength: see PERTURBATIONS (strength in [0, maximum])."""

    name: Name = "none"
    strength: float = 0.0

    def __post_init__(self) -> None:
        NAME(self.name, "perturbation")
        kind = PERTURBATIONS[self.name]
        s = checks.real("strength", self.strength, non_negative=True)
        if s > kind.maximum:
            raise ValueError(f"strength of {self.name} must be at most {kind.maximum:g} ({kind.units}), got {s:g}")
        if kind.integer and s != int(s):
            raise ValueError(f"strength of {self.name} must be a whole number of {kind.units}, got {s:g}")
        object.__setattr__(self, "strength", s)

    @classmethod
    def parse(cls, text: str) -> Perturbation:
        """`name:strength` (`none` alone), e.g. `lighting:0.2`, `latency:1`."""
        if not isinstance(text, str):
            raise TypeError(f"perturbation must be a string like 'lighting:0.2', got {text!r}")
        name, sep, value = text.strip().partition(":")
        NAME(name, "perturbation")
        if not sep:
            if name == "none":
                return cls()
            raise ValueError(
                f"perturbation {name!r} needs a strength, e.g. '{name}:{PERTURBATIONS[name].defaults[1]:g}'"
            )
        try:
            strength = float(value)
        except ValueError:
            raise ValueError(f"strength of {name} must be a number, got {value!r}") from None
        return cls(name, strength)  # type: ignore[arg-type]  # NAME checked it

    def __str__(self) -> str:
        return "none" if self.name == "none" else f"{self.name}:{self.strength:g}"

    def for_run(self, seed: int, *, full_scale: float = 1.0) -> RunPerturbation:
        """This perturbation as one run sees it, drawn from `seed` (the same seed, the same
        run); `full_scale` is the images' white (intensities in its units)."""
        checks.integer("seed", seed, minimum=0)
        checks.real("full_scale", full_scale, positive=True)
        rng = np.random.default_rng([seed, zlib.crc32(self.name.encode())])
        s, kw = self.strength, dict[str, Any]()
        if s == 0:
            pass
        elif self.name == "lighting":
            kw["gain"] = 1.0 + s * float(np.clip(rng.standard_normal(), -2, 2))
            kw["offset"] = full_scale * s / 2 * float(np.clip(rng.standard_normal(), -2, 2))
        elif self.name == "lights":
            n = int(rng.integers(1, 5))  # 1 to 4 lights
            paths = np.column_stack([50 + 150 * rng.random((n, 2)), rng.random((n, 2))])  # periods, phases
            sds = np.maximum(0.1, 0.5 + 0.2 * rng.standard_normal(n))  # of min(H, W)
            kw["lights"] = _frozen(np.column_stack([paths, sds]))
            kw["light_peaks"] = _frozen(full_scale * s * np.abs(0.2 * rng.standard_normal(n)))
        elif self.name == "sensor8":
            kw["sensor"] = sim.Sensor(bits=8, noise=s * full_scale / 255, full_scale=full_scale, seed=seed)
        elif self.name == "depth":
            kw["depth_factor"] = 1.0 + float(rng.uniform(-s, s))
        elif self.name == "calibration":
            fx, fy = 1.0 + rng.uniform(-s, s, size=2)
            kw["calibration"] = (float(fx), float(fy))
        elif self.name == "latency":
            kw["latency"] = int(s)
        return RunPerturbation(self, seed, full_scale, **kw)


@dataclass(frozen=True)
class RunPerturbation:
    """One run's draw of a Perturbation (made by `Perturbation.for_run`)."""

    perturbation: Perturbation
    seed: int
    full_scale: float = 1.0
    gain: float = 1.0
    offset: float = 0.0
    lights: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)), repr=False, compare=False)
    light_peaks: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False, compare=False)
    sensor: sim.Sensor | None = None
    depth_factor: float = 1.0
    calibration: tuple[float, float] = (1.0, 1.0)
    latency: int = 0

    @property
    def leaves_pixels(self) -> bool:
        """Whether `current` gives every image back as it is (no perturbation, or one of the
        depth, the calibration or the latency): the run needs no sensor, so that sim.simulate
        may measure without the image (its fused pass)."""
        p = self.perturbation
        return p.strength == 0 or p.name in ("none", "depth", "calibration", "latency")

    def current(self, image: np.ndarray, frame: int) -> np.ndarray:
        """The current image at frame number `frame` (from 1 in sim.simulate) as this run's
        camera reads it; the image itself (not a copy) when this perturbation leaves it."""
        checks.integer("frame", frame, minimum=0)
        p = self.perturbation
        if self.leaves_pixels:
            return image
        if p.name == "lighting":
            return sim.Sensor(gain=self.gain, offset=self.offset).capture(image, frame)
        if p.name == "lights":
            lit: np.ndarray = np.asarray(image, dtype=np.float64) + self.light_field(np.shape(image), frame)
            return lit
        if p.name == "occlusion":
            out = np.array(image, dtype=np.float64)
            for (r0, r1, c0, c1), value in self.patches(out.shape):
                out[..., r0:r1, c0:c1] = value
            return out
        if p.name == "blur":
            import cv2

            return cv2.GaussianBlur(np.asarray(image, dtype=np.float64), (0, 0), p.strength)
        assert self.sensor is not None
        return self.sensor.capture(image, frame)

    def pixel_ops(self, frame: int, shape: tuple[int, int]) -> sim.PixelOps | None:
        """`current(image, frame)` of an image of `shape` as per-pixel operations for
        sim.simulate's fused pass (the same bits), or None where it needs the image (moving
        lights, blur, a sensor's noise)."""
        p = self.perturbation
        if self.leaves_pixels:
            return sim.PixelOps()
        if p.name == "lighting":
            return sim.Sensor(gain=self.gain, offset=self.offset).pixel_ops(frame, shape)
        if p.name == "occlusion":
            return sim.PixelOps(rects=tuple((*box, value) for box, value in self.patches(shape)))
        if p.name in ("lights", "blur"):
            return None
        assert self.sensor is not None
        return self.sensor.pixel_ops(frame, shape)

    def light_field(self, shape: tuple[int, ...], frame: int) -> np.ndarray:
        """What the moving lights add at `frame`: Σ peak exp(-|x - c(frame)|² / 2σ²), each
        centre on its own seeded path c(k) = centre + (W, H)/2 sin(ωk + φ) (periods of 50
        to 200 frames), each σ = (0.5 + 0.2 N(0, 1)) min(H, W), at least 0.1 min(H, W)."""
        h, w = shape[-2], shape[-1]
        rows, cols = np.arange(h)[:, None], np.arange(w)[None, :]
        out = np.zeros((h, w))
        side = min(h, w)
        for (period_x, period_y, phase_x, phase_y, sd), peak in zip(self.lights, self.light_peaks, strict=True):
            cx = (w - 1) / 2 * (1 + math.sin(2 * math.pi * (frame / period_x + phase_x)))
            cy = (h - 1) / 2 * (1 + math.sin(2 * math.pi * (frame / period_y + phase_y)))
            out += peak * np.exp(-((cols - cx) ** 2 + (rows - cy) ** 2) / (2 * (sd * side) ** 2))
        return out

    def patches(self, shape: tuple[int, ...]) -> list[tuple[tuple[int, int, int, int], float]]:
        """The occluding patches of an image of `shape`, the same in every frame: 1 to 3
        disjoint rectangles ((r0, r1, c0, c1), grey level), together the strength's fraction
        of the image (shares drawn from a Dirichlet(2, ...), aspect ratios in [1/2, 2],
        placed uniformly where they fit and meet no other patch, each a uniform grey)."""
        if self.perturbation.name != "occlusion" or self.perturbation.strength == 0:
            return []
        h, w = shape[-2], shape[-1]
        rng = np.random.default_rng([self.seed, zlib.crc32(b"occlusion"), h, w])
        n = int(rng.integers(1, 4))
        shares = rng.dirichlet(np.full(n, 2.0)) * self.perturbation.strength * h * w
        aspects = np.exp(rng.uniform(-math.log(2), math.log(2), n))  # height / width
        sides = [max(1, min(h, round(math.sqrt(a * r)))) for a, r in zip(shares, aspects, strict=True)]
        sizes = [(ph, max(1, min(w, round(a / ph)))) for ph, a in zip(sides, shares, strict=True)]
        for _ in range(1000):
            boxes = []
            for ph, pw in sizes:
                r0, c0 = int(rng.integers(0, h - ph + 1)), int(rng.integers(0, w - pw + 1))
                boxes.append((r0, r0 + ph, c0, c0 + pw))
            if all(_disjoint(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1 :]):
                return [(b, float(v)) for b, v in zip(boxes, self.full_scale * rng.random(n), strict=True)]
        raise ValueError(f"could not place {n} disjoint patches covering {self.perturbation.strength:g} of {h}x{w}")

    def occlusion_mask(self, shape: tuple[int, ...]) -> np.ndarray:
        """The pixels the patches hide (a boolean image of `shape`'s last two sides)."""
        mask = np.zeros(shape[-2:], dtype=bool)
        for (r0, r1, c0, c1), _ in self.patches(shape):
            mask[r0:r1, c0:c1] = True
        return mask

    def depth(self, z: float) -> float:
        """The depth estimate Ẑ* the law is told for the true Z* = `z`: z (1 + ε)."""
        return checks.real("z", z, positive=True) * self.depth_factor

    def law_camera(self, camera: Camera) -> Camera:
        """The camera the law is told (px, py scaled by this run's calibration error); the
        renderer keeps the true one."""
        if self.calibration == (1.0, 1.0):
            return camera
        fx, fy = self.calibration
        return Camera(camera.width, camera.height, camera.px * fx, camera.py * fy, camera.u0, camera.v0)

    def wrap(self, law: sim.Law, camera: Camera | None = None) -> sim.Law:
        """The law as sim.simulate should see it: with this run's latency, and `camera` (the
        true one, which simulate renders with) in place of the law's own (`law_camera`'s, which
        its features use); the law itself when neither changes anything."""
        if self.latency == 0 and (camera is None or camera == law.camera):
            return law
        return PerturbedLaw(law, self.latency, camera)


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _disjoint(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> bool:
    return a[1] <= b[0] or b[1] <= a[0] or a[3] <= b[2] or b[3] <= a[2]
