"""The pinhole camera: image size and intrinsics (px, py, u0, v0), ViSP's conventions.

Normalized coordinates of the pixel centre at column u, row v are x = (u - u0) / px and
y = (v - v0) / py (x right, y down). Moments integrate over normalized coordinates, so one
pixel covers dA = 1 / (px * py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, overload

import numpy as np
from numpy.typing import ArrayLike

from . import checks

#: The largest image side a Camera takes (a 16384 x 16384 float64 image is 2 GiB).
MAX_SIDE = 16384


@dataclass(frozen=True)
class Camera:
    """A pinhole camera of `width` x `height` pixels with intrinsics (px, py, u0, v0).

    >>> cam = Camera.default()          # 640x480, px = py = 800, (u0, v0) = (320, 240)
    >>> cam.pixel_to_normalized(320, 0)
    (0.0, -0.3)
    """

    width: int
    height: int
    px: float
    py: float
    u0: float
    v0: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "width", checks.integer("width", self.width, minimum=1))
        object.__setattr__(self, "height", checks.integer("height", self.height, minimum=1))
        for name in ("width", "height"):
            if getattr(self, name) > MAX_SIDE:
                raise ValueError(f"{name} must be at most {MAX_SIDE} pixels, got {getattr(self, name)}")
        object.__setattr__(self, "px", checks.real("px", self.px, positive=True))
        object.__setattr__(self, "py", checks.real("py", self.py, positive=True))
        object.__setattr__(self, "u0", checks.real("u0", self.u0))
        object.__setattr__(self, "v0", checks.real("v0", self.v0))

    @classmethod
    def default(cls) -> Camera:
        """640x480, px = py = 800, principal point (320, 240): the paper's normalized extent
        of about ±0.4 x ±0.3 (Fig. 1b)."""
        return cls(640, 480, 800.0, 800.0, 320.0, 240.0)

    @property
    def shape(self) -> tuple[int, int]:
        """(height, width): the shape of the images this camera takes."""
        return (self.height, self.width)

    @property
    def pixel_area(self) -> float:
        """Area of one pixel in normalized coordinates, 1 / (px * py)."""
        return 1.0 / (self.px * self.py)

    @overload
    def pixel_to_normalized(self, u: float, v: float) -> tuple[float, float]: ...

    @overload
    def pixel_to_normalized(self, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...

    def pixel_to_normalized(self, u: ArrayLike, v: ArrayLike) -> tuple[Any, Any]:
        """Pixel coordinates (column u, row v) to normalized (x, y); scalars or arrays."""
        x = (np.asarray(u, dtype=np.float64) - self.u0) / self.px
        y = (np.asarray(v, dtype=np.float64) - self.v0) / self.py
        if x.ndim == 0 and y.ndim == 0:
            return float(x), float(y)
        return x, y

    @overload
    def normalized_to_pixel(self, x: float, y: float) -> tuple[float, float]: ...

    @overload
    def normalized_to_pixel(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...

    def normalized_to_pixel(self, x: ArrayLike, y: ArrayLike) -> tuple[Any, Any]:
        """Normalized (x, y) to pixel coordinates (column u, row v); scalars or arrays."""
        u = np.asarray(x, dtype=np.float64) * self.px + self.u0
        v = np.asarray(y, dtype=np.float64) * self.py + self.v0
        if u.ndim == 0 and v.ndim == 0:
            return float(u), float(v)
        return u, v

    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """Normalized coordinates (x, y) of every pixel centre, two (height, width) arrays."""
        x = (np.arange(self.width, dtype=np.float64) - self.u0) / self.px
        y = (np.arange(self.height, dtype=np.float64) - self.v0) / self.py
        gx, gy = np.meshgrid(x, y)
        return gx, gy

    def border(self) -> tuple[np.ndarray, np.ndarray]:
        """Normalized coordinates (x, y) of the pixel centres on the image border."""
        w, h = self.width, self.height
        u = np.concatenate([np.arange(w), np.arange(w), np.zeros(h), np.full(h, w - 1)])
        v = np.concatenate([np.zeros(w), np.full(w, h - 1), np.arange(h), np.arange(h)])
        return self.pixel_to_normalized(u, v)

    def extent(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the pixel centres, normalized."""
        x0, y0 = self.pixel_to_normalized(0, 0)
        x1, y1 = self.pixel_to_normalized(self.width - 1, self.height - 1)
        return (x0, x1, y0, y1)
