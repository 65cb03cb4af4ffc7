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

from .. import _core, checks
from ..camera import Camera
from .base import Dof
from .dense import Stencil
from .mapping import LuminanceMapping


class DCTFeature(LuminanceMapping):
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
        self._configure(camera, border, dof, depth, stencil)
        self.components = checks.integer("components", components, minimum=1)
        if self.components > self.pixels:
            raise ValueError(f"components must be at most the {self.pixels} interior pixels, got {self.components}")
        c = camera
        core = _core.Dct(c.width, c.height, c.px, c.py, c.u0, c.v0, self.border, self.components, self.stencil)
        self._core = core
        self.frequencies: tuple[tuple[int, int], ...] = tuple(core.frequencies())
        self.names = tuple(f"c{a},{b}" for a, b in self.frequencies)

    def __repr__(self) -> str:
        return f"DCTFeature({self._options_repr()})"
