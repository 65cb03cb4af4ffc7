"""What a spatial weight w(x, y) of the photometric moments is (paper, Section II), and how it
tells its border leak.

The closed-form interaction matrices drop the contour integral of Green's theorem (eqs.
19-20): they hold only where w·I vanishes on the image border. `border_leak(camera)` reports
the largest weight on the border as a fraction of the peak; `warn_if_leaking` warns
(`BorderLeakWarning`) when that is sizeable, for weights the user chose.
"""

from __future__ import annotations

import warnings
from abc import ABC, abstractmethod

import numpy as np
from numpy.typing import ArrayLike

from .. import checks
from ..camera import Camera

#: Largest border weight, as a fraction of the peak weight, that does not warn. With the
#: default camera, a = 650 leaks 5e-3 (enough to put some entries of eq. 28 off by ~50 %
#: on a dense texture, docs/paper-notes.md) and warns; a = 2500 leaks 2e-9 and is exact to ~0.1 %.
BORDER_LEAK_TOLERANCE = 1e-3


class BorderLeakWarning(UserWarning):
    """The weight does not vanish on the image border: the closed-form interaction matrix
    drops a contour integral that is then not negligible."""


class ClosedFormError(ValueError):
    """No closed-form interaction matrix exists for this weight."""


class Weight(ABC):
    """A spatial weight w(x, y) over normalized image coordinates."""

    #: True when the interaction matrix has a closed form in the moments.
    closed_form: bool = True

    @abstractmethod
    def evaluate(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """w at normalized coordinates (arrays of the same shape)."""

    def weight_map(self, camera: Camera) -> np.ndarray | None:
        """w at every pixel centre, (height, width) float64; None for the uniform weight,
        which the kernel handles without a map."""
        x, y = camera.grid()
        with np.errstate(over="ignore", under="ignore"):
            w = np.asarray(self.evaluate(x, y), dtype=np.float64)
        if not np.all(np.isfinite(w)):
            raise ValueError(f"{self!r} is not finite everywhere on this camera")
        return w

    @abstractmethod
    def polynomial_terms(self) -> list[tuple[int, int, float]]:
        """Terms (i, j, c) of P in w = K exp(-P), P = Σ c x^i y^j: what the closed-form
        interaction matrix needs. Raises ClosedFormError when there is no closed form."""

    def peak(self, camera: Camera) -> float:
        """Largest weight over the pixels of `camera`."""
        w = self.weight_map(camera)
        return 1.0 if w is None else float(np.max(np.abs(w)))

    def border_max(self, camera: Camera, *, warn: bool = True) -> float:
        """Largest weight on the pixels of the image border of `camera`.

        Warns with BorderLeakWarning when it exceeds BORDER_LEAK_TOLERANCE times the peak
        weight and the weight has a closed-form interaction matrix that this breaks.
        """
        border = self._border_max(camera)
        if warn:
            self.warn_if_leaking(camera)
        return border

    def _border_max(self, camera: Camera) -> float:
        bx, by = camera.border()
        with np.errstate(over="ignore", under="ignore"):
            return float(np.max(np.abs(self.evaluate(bx, by))))

    def warn_if_leaking(self, camera: Camera) -> None:
        """Warn (BorderLeakWarning) if the weight leaves more than BORDER_LEAK_TOLERANCE of
        its peak on the border of `camera` and has a closed form that this breaks."""
        if self.closed_form:
            leak = self.border_leak(camera)
            if leak > BORDER_LEAK_TOLERANCE:
                warnings.warn(self._leak_message(camera, leak), BorderLeakWarning, stacklevel=checks.user_stacklevel())

    def border_leak(self, camera: Camera) -> float:
        """border_max / peak: the fraction of the peak weight left on the image border."""
        peak = self.peak(camera)
        return self._border_max(camera) / peak if peak > 0 else 0.0

    def coverage(self, camera: Camera, level: float) -> float:
        """Fraction of the pixels whose weight exceeds `level` times the peak (Section V's
        heuristic asks for 40 % above 0.5 and 90 % above 0.01)."""
        w = self.weight_map(camera)
        if w is None:
            return 1.0 if level < 1.0 else 0.0
        return float(np.mean(np.abs(w) > level * np.max(np.abs(w))))

    def _leak_message(self, camera: Camera, leak: float) -> str:
        return (
            f"{self!r} keeps {leak:.2g} of its peak on the border of the "
            f"{camera.width}x{camera.height} image: the closed-form interaction matrix "
            f"assumes w·I = 0 there, so expect it to be off where bright content meets "
            f"the border (BORDER_LEAK_TOLERANCE = {BORDER_LEAK_TOLERANCE:g})"
        )
