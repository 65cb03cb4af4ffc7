"""`WeightMap(array)`: any per-pixel weight. Moments work; a closed-form interaction matrix
does not exist for it and asking for one raises `ClosedFormError` (see `base.py`)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..camera import Camera
from .base import ClosedFormError, Weight


class WeightMap(Weight):
    """A user-supplied weight per pixel, a (height, width) array of finite values.

    Moments work as with any weight; the interaction matrix has no closed form (eqs. 19-20
    need ∂w/∂x and ∂w/∂y as functions of w), so asking for one raises ClosedFormError.
    """

    closed_form = False

    def __init__(self, weights: ArrayLike) -> None:
        w = np.asarray(weights)
        if w.dtype.kind not in "uif" or w.dtype == np.bool_:
            raise TypeError(f"weight map must hold real numbers, got dtype {w.dtype}")
        w = np.ascontiguousarray(w, dtype=np.float64)
        if w.ndim != 2:
            raise ValueError(f"weight map must be 2-D (height, width), got shape {w.shape}")
        if w.size == 0:
            raise ValueError("weight map is empty")
        if not np.all(np.isfinite(w)):
            raise ValueError("weight map must be finite everywhere (it holds NaN or inf)")
        w.setflags(write=False)
        self.weights = w

    def _check(self, camera: Camera) -> None:
        if self.weights.shape != camera.shape:
            raise ValueError(
                f"weight map has shape {self.weights.shape}, the camera takes {camera.shape} (height, width) images"
            )

    def evaluate(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        raise ClosedFormError("a WeightMap is defined on pixels only: use weight_map(camera)")

    def weight_map(self, camera: Camera) -> np.ndarray:
        self._check(camera)
        return self.weights

    def _border_max(self, camera: Camera) -> float:
        self._check(camera)
        w = np.abs(self.weights)
        return float(max(w[0].max(), w[-1].max(), w[:, 0].max(), w[:, -1].max()))

    def polynomial_terms(self) -> list[tuple[int, int, float]]:
        raise ClosedFormError(
            "a WeightMap has no closed-form interaction matrix: eqs. (19)-(20) need dw/dx and "
            "dw/dy as functions of w; use UniformWeight, RadialWeight or PolynomialWeight"
        )

    def __repr__(self) -> str:
        return f"WeightMap(shape={self.weights.shape})"
