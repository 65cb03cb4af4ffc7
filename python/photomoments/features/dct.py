"""DCT-VS (E. Marchand, "Direct visual servoing in the frequency domain", IEEE RA-L 2020), as
ViSP 3.6's `vpLuminanceDCT` computes it: s is the first k coefficients, in JPEG's zig-zag
order, of the orthonormal type-II 2-D DCT of the image minus a border,

    C = D_H X D_Wᵀ,   D_n[0, j] = 1/√n,   D_n[i, j] = √(2/n) cos((2j + 1) i π / (2n)),

(the DC term kept, nothing normalized: s is in the image's intensity units), and L_s is the
same transform of each of the six columns of the luminance interaction matrix L_I of the same
pixels (eq. 11 of the moments paper; Marchand's L_s = D_k L_I). The Rust core makes both
passes separably, with the GIL released (rust/dct.rs).

A few low frequencies summarize the whole image: k = 32 coefficients (ViSP's example) keep the
frequencies (a, b) with a + b <= 6 and four of a + b = 7. The feature is a `VisualFeature` of
k values, so the law solves it as it solves the moments' (the pseudo-inverse of the k x 6 L_s,
or Levenberg-Marquardt with `mu`).
"""

from __future__ import annotations

from typing import cast

import numpy as np

from .. import _core, checks
from ..camera import Camera
from ..checks import Plane
from ..image import as_image, describe_non_finite
from .base import ALL_DOF, DOF, SCARA_DOF, Dof, Measurement, VisualFeature
from .luminance import _REACH, STENCIL, Stencil, _guarded


class DCTMeasurement(Measurement):
    """An image measured by the DCT feature: `s` the k coefficients, and the image (L_s is
    computed from its gradient)."""

    def __init__(self, s: np.ndarray, image: np.ndarray) -> None:
        self.s = s
        self.image = image


class DCTFeature(VisualFeature):
    """The first `components` zig-zag DCT coefficients of the image minus `border` pixels on
    each side (at least the gradient stencil's reach: 2 for "5-point", 3 for "visp-7-tap",
    ViSP's; ViSP uses 10, the default). `dof` 6 or 4 (vx, vy, vz, ωz); `depth` (m) sets the
    default plane (0, 0, 1/Z*) of L_s.

    >>> cam = Camera.default()
    >>> f = DCTFeature(cam, components=6)
    >>> f.names
    ('c0,0', 'c0,1', 'c1,0', 'c2,0', 'c1,1', 'c0,2')
    >>> s = f.measure(np.full(cam.shape, 2.0)).s  # a flat image: its DC term only
    >>> round(float(s[0]) / (2.0 * (620 * 460) ** 0.5), 12), float(abs(s[1:]).max()) < 1e-9
    (1.0, True)
    """

    def __init__(
        self,
        camera: Camera,
        *,
        components: int = 32,
        border: int = 10,
        dof: Dof = 6,
        depth: float = 1.0,
        stencil: Stencil = "5-point",
    ) -> None:
        if not isinstance(camera, Camera):
            raise TypeError(f"camera must be a photomoments.Camera, got {type(camera).__name__}")
        six_dof = DOF(dof) == 6
        self.stencil: Stencil = STENCIL(stencil)
        self.border = checks.integer("border", border, minimum=_REACH[self.stencil])
        if 2 * self.border >= min(camera.width, camera.height):
            raise ValueError(
                f"a border of {self.border} pixels leaves nothing of a {camera.width}x{camera.height} image"
            )
        inner = (camera.width - 2 * self.border) * (camera.height - 2 * self.border)
        self.components = checks.integer("components", components, minimum=1)
        if self.components > inner:
            raise ValueError(f"components must be at most the {inner} interior pixels, got {self.components}")
        self.camera = camera
        self.depth = checks.depth("depth (Z*)", depth)
        self.dof = ALL_DOF if six_dof else SCARA_DOF
        self.default_plane = (0.0, 0.0, 1.0 / self.depth)
        c = camera
        self._core = _core.Dct(c.width, c.height, c.px, c.py, c.u0, c.v0, self.border, self.components, self.stencil)
        self.frequencies: tuple[tuple[int, int], ...] = tuple(self._core.frequencies())
        self.names = tuple(f"c{a},{b}" for a, b in self.frequencies)

    def __repr__(self) -> str:
        extra = f", stencil={self.stencil!r}" if self.stencil != "5-point" else ""
        return (
            f"DCTFeature(components={self.components}, border={self.border}, dof={len(self.dof)}, "
            f"depth={self.depth:g}{extra})"
        )

    def measure(self, image: np.ndarray, *, reference: Measurement | None = None) -> DCTMeasurement:
        """The coefficients of the image. A desired image (no `reference`) is checked for NaN
        and infinite pixels everywhere; a current one where the feature reads it."""
        img = as_image(image, self.camera)
        if reference is None and (msg := describe_non_finite(img)):
            raise ValueError(msg)
        s = _guarded(lambda: self._core.coefficients(img), img)
        return DCTMeasurement(s, img)

    def error(self, current: Measurement, desired: Measurement) -> np.ndarray:
        e: np.ndarray = current.s - desired.s
        return e

    def interaction(self, measurement: Measurement, plane: Plane | None = None) -> np.ndarray:
        """L_s (k, 6) at the measured image, for the plane (A, B, C) (None: default_plane)."""
        if not isinstance(measurement, DCTMeasurement):
            raise TypeError(f"measurement must be a DCTMeasurement, got {type(measurement).__name__}")
        pl = self.default_plane if plane is None else checks.plane(plane)
        img = measurement.image
        return cast(np.ndarray, _guarded(lambda: self._core.interaction(img, pl), img))
