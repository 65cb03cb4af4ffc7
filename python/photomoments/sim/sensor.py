"""The camera's sensor, applied to each rendered image: lighting (gain and offset, and a
flicker that changes the gain from frame to frame), additive Gaussian noise, and quantization
to a bit depth. Off by default (`Sensor()` returns the image unchanged): the studies of the
paper's criterion need exact images; the experiments on accuracy need a real camera's.

Each frame draws its noise from its own generator, seeded by (seed, frame), so that a frame
is the same whatever was captured before it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .. import checks


@dataclass(frozen=True)
class Sensor:
    """I_out = quantize(g_f I + offset + noise), with g_f = gain (1 + flicker N(0, 1)) per
    frame, noise ~ N(0, noise²) per pixel, quantize to `bits` (None: exact) codes over
    [0, full_scale], clipped. Intensities stay in the image's units (a code k reads
    k full_scale / (2^bits - 1)); `noise` and `offset` are in those units too. `occlusion` > 0
    hides that fraction of the image under a square of `occlusion_value` (before the noise),
    at a place drawn from `seed` and the same in every frame: something in front of the lens."""

    bits: int | None = None
    noise: float = 0.0
    gain: float = 1.0
    offset: float = 0.0
    flicker: float = 0.0
    full_scale: float = 1.0
    seed: int = 0
    occlusion: float = 0.0
    occlusion_value: float = 0.5

    def __post_init__(self) -> None:
        if self.bits is not None:
            checks.integer("bits", self.bits, minimum=1)
            if self.bits > 16:
                raise ValueError(f"bits must be at most 16 (a camera's ADC), got {self.bits}")
        checks.real("noise", self.noise, non_negative=True)
        checks.real("gain", self.gain, positive=True)
        checks.real("offset", self.offset)
        checks.real("flicker", self.flicker, non_negative=True)
        checks.real("full_scale", self.full_scale, positive=True)
        checks.integer("seed", self.seed, minimum=0)
        checks.fraction("occlusion", self.occlusion)
        checks.real("occlusion_value", self.occlusion_value)

    @property
    def exact(self) -> bool:
        """True when capture returns the image unchanged."""
        return (
            self.bits is None
            and self.noise == 0
            and self.gain == 1
            and self.offset == 0
            and self.flicker == 0
            and self.occlusion == 0
        )

    def pixel_ops(self, frame: int, shape: tuple[int, int]) -> PixelOps | None:
        """`capture(image, frame)` of an image of `shape` as per-pixel operations for the
        fused pass, or None when it draws noise (the image path keeps NumPy's draws)."""
        if self.noise:
            return None
        checks.integer("frame", frame, minimum=0)
        gain = self.gain
        if self.flicker:  # the frame's first draw, as capture makes it
            gain = self.gain * (1.0 + self.flicker * np.random.default_rng([self.seed, frame]).standard_normal())
        rects: tuple[tuple[int, int, int, int, float], ...] = ()
        if self.occlusion:
            h, w = shape
            side = round(np.sqrt(self.occlusion * h * w))
            place = np.random.default_rng([self.seed, 2**31 - 1])
            r0, c0 = int(place.integers(0, max(1, h - side))), int(place.integers(0, max(1, w - side)))
            rects = ((r0, r0 + side, c0, c0 + side, float(self.occlusion_value)),)
        quantize = None
        if self.bits is not None:
            codes = 2**self.bits - 1
            quantize = (codes / self.full_scale, float(codes), self.full_scale / codes)
        return PixelOps(float(gain), float(self.offset), rects, quantize)

    def step(self) -> float:
        """The intensity of one quantization code (0 for an exact sensor)."""
        return 0.0 if self.bits is None else self.full_scale / (2**self.bits - 1)

    def capture(self, image: np.ndarray, frame: int = 0) -> np.ndarray:
        """The image this sensor reads for the irradiance `image` at frame number `frame`."""
        if self.exact:
            return image
        checks.integer("frame", frame, minimum=0)
        rng = np.random.default_rng([self.seed, frame])
        gain = self.gain * (1.0 + self.flicker * rng.standard_normal()) if self.flicker else self.gain
        # In place after the first product: the same operations in the same order as the
        # formula (the same bits), without a temporary image per operation.
        out = np.asarray(image, dtype=np.float64) * gain
        if self.offset:
            out += self.offset
        if self.occlusion:
            h, w = out.shape[-2:]
            side = round(np.sqrt(self.occlusion * h * w))
            place = np.random.default_rng([self.seed, 2**31 - 1])  # the same in every frame
            r0, c0 = int(place.integers(0, max(1, h - side))), int(place.integers(0, max(1, w - side)))
            out[..., r0 : r0 + side, c0 : c0 + side] = self.occlusion_value
        if self.noise:
            z = rng.standard_normal(out.shape)
            z *= self.noise
            out += z
        if self.bits is not None:
            codes = 2**self.bits - 1
            out *= codes / self.full_scale
            np.round(out, out=out)
            np.clip(out, 0, codes, out=out)
            out *= self.full_scale / codes
        return out


@dataclass(frozen=True)
class PixelOps:
    """What a capture does to each pixel without drawing noise, in the order `Sensor.capture`
    does it, for the core's fused passes (rust/pixel_ops.rs: the same operations, the same
    bits): x `gain`, + `offset` (when non-zero), the rectangles (r0, r1, c0, c1, value) set to
    their values, then `quantize` (to_codes, codes, from_codes) or None."""

    gain: float = 1.0
    offset: float = 0.0
    rects: tuple[tuple[int, int, int, int, float], ...] = ()
    quantize: tuple[float, float, float] | None = None

    def native(self) -> tuple[float, float, list[tuple[int, int, int, int, float]], tuple[float, float, float] | None]:
        """The tuple `_core`'s `plane_moments` and `plane_project` take as `ops`."""
        return (float(self.gain), float(self.offset), [tuple(r) for r in self.rects], self.quantize)  # type: ignore[misc]


class Capture(Protocol):
    """What sim.simulate reads its images through: a Sensor, or anything that turns the
    rendered irradiance of frame k (from 1) into the image the law sees."""

    def capture(self, image: np.ndarray, frame: int = 0) -> np.ndarray: ...


#: The sensors the command line knows by name. Noise of one 8-bit code (1/255 of full scale)
#: is a typical camera's read noise; a 1 % flicker, indoor lighting on mains.
SENSORS: dict[str, Sensor] = {
    "exact": Sensor(),
    "8bit": Sensor(bits=8),
    "10bit": Sensor(bits=10),
    "12bit": Sensor(bits=12),
    "8bit+noise": Sensor(bits=8, noise=1 / 255),
    "8bit+noise+flicker": Sensor(bits=8, noise=1 / 255, flicker=0.01),
}


def sensor(name: str) -> Sensor:
    """The named sensor (a key of SENSORS)."""
    return checks.key("sensor", name, SENSORS)


__all__ = ["SENSORS", "Capture", "PixelOps", "Sensor", "sensor"]
