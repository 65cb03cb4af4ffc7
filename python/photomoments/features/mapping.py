"""Luminance mappings (ViSP's `vpFeatureLuminanceMapping`): a k-vector s = M x of the image's
interior x (all but `border` pixels on each side, row by row), M linear and fixed, so that
under brightness constancy ṡ = M ẋ = M L_I v and

    L_s = M L_I,

L_I (d x 6) the luminance interaction matrix of the same pixels (eq. 11). DCT-VS (M: the
low-frequency rows of the 2-D DCT, `dct`) and PCA-VS (M: learnt principal directions, `pca`)
are the two of the field. A mapping is a `VisualFeature` of k values: the law solves it as it
solves the moments' (the pseudo-inverse of L_s, or Levenberg-Marquardt with `mu`).

This module holds what they share: the border's checks, measure, error and interaction by a
Rust core object with `coefficients(image)` and `interaction(image, plane)`, both releasing
the GIL.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from .. import checks
from ..camera import Camera
from ..checks import Plane
from ..image import as_image, describe_non_finite
from .base import Dof, Measurement, VisualFeature
from .dense import STENCIL, Stencil, _guarded, check_border


class MappingMeasurement(Measurement):
    """An image measured by a luminance mapping: `s` the k values, and the image (L_s is
    computed from its gradient; None when the simulator's fused pass measured it without
    making it, sim/fused.py). `at`: the plane and L_s there, when the pass that measured s
    summed L_s too (`measure_at`)."""

    def __init__(self, s: np.ndarray, image: np.ndarray | None, at: tuple[Plane, np.ndarray] | None = None) -> None:
        self.s = s
        self.image = image
        self.at = at


class _MappingCore(Protocol):
    def coefficients(self, image: np.ndarray) -> np.ndarray: ...
    def interaction(self, image: np.ndarray, plane: tuple[float, float, float]) -> np.ndarray: ...


class LuminanceMapping(VisualFeature):
    """The common part of the mappings; a subclass sets `_core`, `names` and `components`
    after calling `_configure`."""

    _core: _MappingCore
    components: int

    def _configure(self, camera: Camera, border: int, dof: Dof, depth: float, stencil: Stencil) -> None:
        """Check and set the options every mapping has: `border` at least the gradient
        stencil's reach (2 for "5-point", 3 for "visp-7-tap") and leaving some image, `dof`
        6 or 4 (vx, vy, vz, ωz), `depth` (m) for the default plane (0, 0, 1/Z*)."""
        self._set_camera(camera, dof, depth)
        self.stencil: Stencil = STENCIL(stencil)
        self.border = check_border(camera, border, self.stencil)

    @property
    def pixels(self) -> int:
        """d, the number of interior pixels the mapping reads."""
        return (self.camera.width - 2 * self.border) * (self.camera.height - 2 * self.border)

    def _options_repr(self) -> str:
        extra = f", stencil={self.stencil!r}" if self.stencil != "5-point" else ""
        return f"components={self.components}, border={self.border}, dof={len(self.dof)}, depth={self.depth:g}{extra}"

    def measure(self, image: np.ndarray, *, reference: Measurement | None = None) -> MappingMeasurement:
        """The k values of the image. A desired image (no `reference`) is checked for NaN
        and infinite pixels everywhere; a current one where the feature reads it."""
        img = as_image(image, self.camera)
        if reference is None and (msg := describe_non_finite(img)):
            raise ValueError(msg)
        s = _guarded(lambda: self._core.coefficients(img), img)
        return MappingMeasurement(s, img)

    def error(self, current: Measurement, desired: Measurement) -> np.ndarray:
        e: np.ndarray = current.s - desired.s
        return e

    def interaction(self, measurement: Measurement, plane: Plane | None = None) -> np.ndarray:
        """L_s (k, 6) at the measured image, for the plane (A, B, C) (None: default_plane)."""
        if not isinstance(measurement, MappingMeasurement):
            raise TypeError(f"measurement must be a MappingMeasurement, got {type(measurement).__name__}")
        pl = self.default_plane if plane is None else checks.plane(plane)
        if measurement.at is not None and measurement.at[0] == pl:
            L: np.ndarray = measurement.at[1].copy()
            return L
        img = measurement.image
        if img is None:
            have = "no plane" if measurement.at is None else f"the plane {measurement.at[0]}"
            raise ValueError(f"this measurement was made without its image (sim's fused pass): L_s at {have} only")
        return _guarded(lambda: self._core.interaction(img, pl), img)
