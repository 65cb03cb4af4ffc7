"""PGM-VS (N. Crombez, E. M. Mouaddib, G. Caron, F. Chaumette, "Visual servoing with
photometric Gaussian mixtures as dense features", IEEE T-RO 2019), as libPeR's
`prPhotometricnnGMS` and `prPosePerspectiveEstim` compute it: each pixel u_i of the image a
2-D Gaussian of spread λ_g (pixels) weighted by its intensity, the mixture sampled on the
pixel grid u_g as the feature,

    G(u_g) = Σ_i I(u_i) exp(−‖u_i − u_g‖² / (2 λ_g²)),

(not normalized: libPeR's `normFact = 1`; a window of ⌊3 λ_g + 0.5⌋ pixels each side, pixels
outside the image counted as 0), and its interaction matrix, the paper's: the Gaussians move
with the scene, so Ġ(u_g) = −∂G/∂u_g · u̇(u_g) where u̇ is taken at the grid point (the
motion is near-constant over a Gaussian), that is L_G = −∇Gᵀ L_x(x_g, y_g, Z), with the
analytic gradient ∂G/∂u_g = Σ_i I(u_i) exp(...) (u_i − u_g) / λ_g². (libPeR's code has the
opposite sign and compensates with v = −v; it also fixes Z = 1 whatever it is given: ours
takes the plane as every feature does.)

The mixture and its gradient are separable correlations in Rust (rust/pgm.rs, the GIL
released); the sums over the grid points are the luminance feature's (`_core.Luminance` built
from the mixture and its analytic gradient). A large λ_g smooths the cost and widens the basin;
a small one sharpens the optimum: Crombez et al. start large and shrink it (their program
PGMPerspVS_levels.cpp halves it level by level). This feature is one spread; a schedule is
a sequence of servos (see docs/methods.md).
"""

from __future__ import annotations

import numpy as np

from .. import _core, checks
from ..camera import Camera
from ..checks import Plane
from ..image import as_image, describe_non_finite
from .base import Dof, Measurement
from .dense import ImageFeature, _guarded


class PGMMeasurement(Measurement):
    """An image measured by the PGM feature: `s` its mixture G (H, W), float64; the mixture's
    native L_G of the image is kept per plane once asked for."""

    def __init__(self, mixture: np.ndarray, image: np.ndarray) -> None:
        self.s = mixture
        self.image = image
        self._native: dict[Plane, _core.Luminance] = {}


class PGMFeature(ImageFeature):
    """The photometric Gaussian mixture of spread `spread` (λ_g, pixels) over the pixels
    `border` or more from the edge (None: the Gaussian's window, ⌊3 λ_g + 0.5⌋, so that every
    grid point has its whole window in the image). `dof` 6 or 4 (vx, vy, vz, ωz); `depth` (m)
    sets the default plane (0, 0, 1/Z*). `Step.error` of a PGM servo is the one-element
    ‖G − G*‖ over the grid points, in intensity units (an intensity times a Gaussian's sum).

    >>> cam = Camera.default()
    >>> f = PGMFeature(cam, spread=2.0)
    >>> f
    PGMFeature(spread=2, border=6, dof=6, depth=1)
    >>> g = f.measure(np.ones(cam.shape)).s  # a flat image: the Gaussian's sum inside the image
    >>> k = np.exp(-np.arange(-6, 7) ** 2 / 8.0)  # the 13-tap window of λ_g = 2
    >>> bool(np.isclose(g[240, 320], k.sum() ** 2)), bool(np.isclose(g[0, 0], k[6:].sum() ** 2))
    (True, True)
    """

    names = ("|G - G*|",)

    def __init__(
        self,
        camera: Camera,
        *,
        spread: float = 4.0,
        border: int | None = None,
        dof: Dof = 6,
        depth: float = 1.0,
    ) -> None:
        self._set_camera(camera, dof, depth)
        self.spread = checks.real("spread", spread, positive=True)
        c = camera
        self._core = _core.Pgm(c.width, c.height, c.px, c.py, c.u0, c.v0, self.spread)
        self.window = self._core.half_width()
        self.border = self.window if border is None else checks.integer("border", border, minimum=0)
        if 2 * self.border >= min(camera.width, camera.height):
            raise ValueError(
                f"a border of {self.border} pixels leaves nothing of a {camera.width}x{camera.height} image"
            )

    def __repr__(self) -> str:
        return f"PGMFeature(spread={self.spread:g}, border={self.border}, dof={len(self.dof)}, depth={self.depth:g})"

    def measure(self, image: np.ndarray, *, reference: Measurement | None = None) -> PGMMeasurement:
        """The mixture of the image. Every pixel enters some Gaussian, so every one is checked
        for NaN and infinite values."""
        img = as_image(image, self.camera)
        if msg := describe_non_finite(img):
            raise ValueError(msg)
        return PGMMeasurement(self._core.mixture(img), img)

    def _native(self, m: Measurement, plane: Plane | None) -> _core.Luminance:
        if not isinstance(m, PGMMeasurement):
            raise TypeError(f"measurement must be a PGMMeasurement, got {type(m).__name__}")
        pl = self.default_plane if plane is None else checks.plane(plane)
        if pl not in m._native:
            m._native[pl] = _guarded(lambda: self._core.luminance(m.image, pl, self.border), m.image)
        return m._native[pl]
