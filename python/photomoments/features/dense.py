"""What the dense features whose s is an image share (luminance, PGM; the stencils and the
border check also DCT, PCA, MI and the mappings): the gradient stencils of the core, the
border check, `ImageFeature` (error, L̂ and the normal equations from a native
`_core.Luminance` of a measurement) and the guarded core call that names a bad pixel."""

from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Callable, Sequence
from typing import Literal, TypeVar

import numpy as np

from .. import _core, checks
from ..camera import Camera
from ..checks import Plane
from ..image import describe_non_finite
from .base import DenseFeature, Measurement, Term

#: Gradient stencils the core implements: a five-point central difference (exact on
#: polynomials of degree <= 4), and ViSP's 7-tap smoothing derivative
#: (vpImageFilter::derivativeFilterX/Y), to reproduce ViSP's numbers.
Stencil = Literal["5-point", "visp-7-tap"]
STENCIL: checks.Choice[Stencil] = checks.Choice("stencil", Stencil)
STENCILS = STENCIL.choices
_REACH: dict[Stencil, int] = {"5-point": 2, "visp-7-tap": 3}
T = TypeVar("T")


def check_border(camera: Camera, border: int, stencil: Stencil) -> int:
    """`border` checked: at least the gradient stencil's reach (2 for "5-point", 3 for
    "visp-7-tap"), and leaving some of the camera's image."""
    b = checks.integer("border", border, minimum=_REACH[STENCIL(stencil)])
    if 2 * b >= min(camera.width, camera.height):
        raise ValueError(f"a border of {b} pixels leaves nothing of a {camera.width}x{camera.height} image")
    return b


class ImageFeature(DenseFeature):
    """A dense feature whose s is an image (the image itself, or an image of it) read over its
    interior, with L̂ and H from a native `_core.Luminance` of the measurement: what
    LuminanceFeature and PGMFeature share (error, interaction, normal_equations)."""

    border: int

    @abstractmethod
    def _native(self, m: Measurement, plane: Plane | None) -> _core.Luminance:
        """The core's L and H of the measurement `m` for `plane` (cached on `m`)."""

    def error(self, current: Measurement, desired: Measurement) -> np.ndarray:
        b = self.border
        inner = (slice(b, -b), slice(b, -b))
        return (np.asarray(current.s, np.float64)[inner] - np.asarray(desired.s, np.float64)[inner]).ravel()

    def interaction(self, measurement: Measurement, plane: Plane | None = None) -> np.ndarray:
        """L_I (N, 6), one row per interior pixel, row by row: 14 MB at 640x480."""
        return self._native(measurement, plane).interaction()

    def normal_equations(
        self, current: Measurement, desired: Measurement, terms: Sequence[Term]
    ) -> tuple[np.ndarray, np.ndarray, float]:
        if len(terms) == 1 and terms[0][0] == 1.0:
            _, at, plane = terms[0]
            native = self._native(at, plane)
            if at is desired:  # L̂ = L_I(I*): one pass, g = L̂ᵀ (I - I*)
                g, ssd = _guarded(lambda: native.project(current.s), current.s)
                return native.hessian(), g, math.sqrt(ssd)
            if at is current:  # L̂ = L_I(I): the pass from the other side, g = -L̂ᵀ (I* - I)
                g, ssd = _guarded(lambda: native.project(desired.s), desired.s)
                return native.hessian(), -g, math.sqrt(ssd)
        e = self.error(current, desired)
        L = np.zeros((len(e), 6))
        for c, m, pl in terms:
            L += c * self.interaction(m, pl)
        return L.T @ L, L.T @ e, float(np.linalg.norm(e))


def _guarded(call: Callable[[], T], image: np.ndarray) -> T:
    """Run a core call; on its ValueError, name the first NaN or infinite pixel if there is one."""
    try:
        return call()
    except ValueError:
        msg = describe_non_finite(np.asarray(image))
        if msg:
            raise ValueError(msg) from None
        raise
