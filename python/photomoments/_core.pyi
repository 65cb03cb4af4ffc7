"""Type stub of the native module photomoments._core (Rust, pyo3). Use the Python API
(photomoments.MomentEngine, photomoments.interaction_matrix): it validates arguments first."""

from collections.abc import Sequence
from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "MomentKernel",
    "Luminance",
    "Dct",
    "Pca",
    "Pgm",
    "MutualInformation",
    "interaction_matrix",
    "luminance_interaction",
    "moment_indices",
    "features",
    "required_order",
    "simd_level",
    "solve_square",
    "MAX_ORDER",
    "MipTexture",
    "render_plane",
    "render_plane_batch",
    "render_quads",
    "measure_planes",
]

MAX_ORDER: int

@final
class MomentKernel:
    """Moments m[p, q] = Σ x^p y^q w I dA, p + q <= order, for one camera and weight map."""

    def __new__(
        cls,
        width: int,
        height: int,
        px: float,
        py: float,
        u0: float,
        v0: float,
        order: int,
        weight: npt.NDArray[np.float64] | None = None,
    ) -> MomentKernel: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def order(self) -> int: ...
    @property
    def fast_path(self) -> bool: ...
    def plane_moments_and_squares(
        self,
        squares: MomentKernel,
        texture: MipTexture,
        g: npt.NDArray[np.float64],
        antialias: bool = True,
        bias: float = 0.0,
        ops: tuple[float, float, list[tuple[int, int, int, int, float]], tuple[float, float, float] | None]
        | None = None,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(plane_moments(...), squares' moments of the image's square), the same bits as the
        two passes over the image; one thread, releases the GIL."""
    def plane_moments_and_luminance(
        self,
        luminance: Luminance,
        texture: MipTexture,
        g: npt.NDArray[np.float64],
        antialias: bool = True,
        bias: float = 0.0,
        ops: tuple[float, float, list[tuple[int, int, int, int, float]], tuple[float, float, float] | None]
        | None = None,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float]:
        """(plane_moments(...), *luminance.plane_project(...)) of one render, the same bits as
        the two calls; one thread, releases the GIL."""
    def moments(
        self, image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64]
    ) -> npt.NDArray[np.float64]:
        """(order+1, order+1) float64; releases the GIL."""
    def plane_moments(
        self,
        texture: MipTexture,
        g: npt.NDArray[np.float64],
        antialias: bool = True,
        bias: float = 0.0,
        ops: tuple[float, float, list[tuple[int, int, int, int, float]], tuple[float, float, float] | None]
        | None = None,
    ) -> npt.NDArray[np.float64]:
        """The moments of render_plane(texture, g, width, height, antialias, bias), the same
        bits, without the image; one thread, releases the GIL."""
    def moments_batch(
        self, stack: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64]
    ) -> npt.NDArray[np.float64]:
        """(N, order+1, order+1) float64 for an (N, H, W) stack, on all cores."""

@final
class Luminance:
    """Pure-luminance feature of a desired image: L_I (eq. 11) and H = L_Iᵀ L_I there;
    `stencil` "5-point" or "visp-7-tap" (ViSP's derivative filter)."""

    def __new__(
        cls,
        width: int,
        height: int,
        px: float,
        py: float,
        u0: float,
        v0: float,
        desired: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64],
        plane: tuple[float, float, float],
        border: int,
        stencil: str = "5-point",
    ) -> Luminance: ...
    def project(
        self, image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64]
    ) -> tuple[npt.NDArray[np.float64], float]:
        """(L_Iᵀ (I - I*) (6,), Σ (I - I*)²); releases the GIL."""
    def plane_project(
        self,
        texture: MipTexture,
        g: npt.NDArray[np.float64],
        antialias: bool = True,
        bias: float = 0.0,
        ops: tuple[float, float, list[tuple[int, int, int, int, float]], tuple[float, float, float] | None]
        | None = None,
    ) -> tuple[npt.NDArray[np.float64], float]:
        """project() of render_plane(texture, g, ...) at this camera's size, the same bits,
        without the image; one thread, releases the GIL."""
    def robust(
        self,
        image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64],
        estimator: str,
        min_scale: float = 0.0,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], float, float, float]:
        """(H_w, g_w, Σ w e², σ, Σ w / N): the M-estimator's ("tukey", "huber") weighted normal
        equations for e = I - I* (rust/robust.rs); releases the GIL."""
    def hessian(self) -> npt.NDArray[np.float64]:
        """H = L_Iᵀ L_I at the desired image, (6, 6)."""
    def interaction(self) -> npt.NDArray[np.float64]:
        """L_I at the desired image, (N, 6)."""
    def __len__(self) -> int:
        """N, the number of pixels in the feature."""

@final
class Dct:
    """DCT-VS: the first `components` zig-zag coefficients of the orthonormal 2-D DCT-II of
    the image minus `border` pixels, and their interaction matrix (rust/dct.rs)."""

    def __new__(
        cls,
        width: int,
        height: int,
        px: float,
        py: float,
        u0: float,
        v0: float,
        border: int,
        components: int,
        stencil: str = "5-point",
    ) -> Dct: ...
    def coefficients(
        self, image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64]
    ) -> npt.NDArray[np.float64]:
        """The k coefficients (k,); releases the GIL."""
    def interaction(
        self,
        image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64],
        plane: tuple[float, float, float],
    ) -> npt.NDArray[np.float64]:
        """L_s (k, 6) at the image for the plane; releases the GIL."""
    def frequencies(self) -> list[tuple[int, int]]:
        """The (row, column) frequency of each coefficient, zig-zag order."""
    def __len__(self) -> int:
        """k, the number of coefficients."""

@final
class Pca:
    """PCA-VS: s = U_k (x − x̄) for a learnt basis U_k (k, d) and mean x̄ (d,) over the image's
    interior minus `border` pixels, and L_s = U_k L_I (rust/pca.rs)."""

    def __new__(
        cls,
        width: int,
        height: int,
        px: float,
        py: float,
        u0: float,
        v0: float,
        border: int,
        basis: npt.NDArray[np.float64],
        mean: npt.NDArray[np.float64],
        stencil: str = "5-point",
    ) -> Pca: ...
    def coefficients(
        self, image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64]
    ) -> npt.NDArray[np.float64]:
        """The k projections (k,); releases the GIL."""
    def interaction(
        self,
        image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64],
        plane: tuple[float, float, float],
    ) -> npt.NDArray[np.float64]:
        """L_s (k, 6) at the image for the plane; releases the GIL."""
    def coefficients_and_interaction(
        self,
        image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64],
        plane: tuple[float, float, float],
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(s, L_s) at the image for the plane, in one read of the basis; releases the GIL."""
    def __len__(self) -> int:
        """k, the number of components."""

@final
class Pgm:
    """PGM-VS: the image's photometric Gaussian mixture of one spread (pixels), and the
    luminance feature of the mixture with its analytic gradient (rust/pgm.rs)."""

    def __new__(cls, width: int, height: int, px: float, py: float, u0: float, v0: float, spread: float) -> Pgm: ...
    def mixture(
        self, image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64]
    ) -> npt.NDArray[np.float64]:
        """G (H, W); releases the GIL."""
    def luminance(
        self,
        image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64],
        plane: tuple[float, float, float],
        border: int,
    ) -> Luminance:
        """L_G and H = L_Gᵀ L_G of the image's mixture over the pixels `border` or more from
        the edge; releases the GIL."""
    def half_width(self) -> int:
        """h = ⌊3 spread + 0.5⌋, the window's half-width."""

@final
class MutualInformation:
    """MI-VS: the B-spline Parzen mutual information of current images with one desired
    image, its gradient in v and its Hessian's two parts (rust/mi.rs)."""

    def __new__(
        cls,
        width: int,
        height: int,
        px: float,
        py: float,
        u0: float,
        v0: float,
        desired: npt.NDArray[np.uint8 | np.uint16 | np.float32 | np.float64],
        border: int,
        bins: int,
        low: float,
        high: float,
        stencil: str = "5-point",
    ) -> MutualInformation: ...
    def evaluate(
        self,
        image: npt.NDArray[np.uint8 | np.uint16 | np.float32 | np.float64],
        plane: tuple[float, float, float],
        derivatives: bool = True,
        hessian: bool = False,
    ) -> tuple[
        float,
        npt.NDArray[np.float64] | None,
        tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None,
    ]:
        """(MI, ∂MI/∂v or None, (Σ ∂²p log(p/p_t), Σ ∂p∂pᵀ/p − Σ ∂p_t∂p_tᵀ/p_t) or None);
        releases the GIL."""
    def joint(self, image: npt.NDArray[np.uint8 | np.uint16 | np.float32 | np.float64]) -> npt.NDArray[np.float64]:
        """p(r, t), (bins + 2)², r the desired image's bins."""
    def marginal(self) -> npt.NDArray[np.float64]:
        """The desired image's p_r (bins + 2,)."""

def luminance_interaction(
    width: int,
    height: int,
    px: float,
    py: float,
    u0: float,
    v0: float,
    image: npt.NDArray[np.uint8 | np.uint16 | np.int16 | np.int32 | np.float32 | np.float64],
    plane: tuple[float, float, float],
    border: int,
    stencil: str = "5-point",
) -> npt.NDArray[np.float64]:
    """L_I (eq. 11) of `image`, (N, 6), without the feature (no H): Luminance(...).interaction()
    of that image, the same bits; rows on the core's pool, the GIL released."""

def interaction_matrix(
    m: npt.NDArray[np.float64],
    order: int,
    plane: tuple[float, float, float],
    terms: Sequence[tuple[int, int, float]],
) -> npt.NDArray[np.float64]:
    """(n, 6) rows of eq. (15) with closed-form gradient moments for w = K exp(-Σ c x^i y^j)."""

def features(
    m: npt.NDArray[np.float64],
    six_dof: bool,
    m00_star: float,
    z_star: float,
    full_turn: bool = False,
    shift: float | None = None,
    shift_fixed: bool = False,
    discrete: bool = False,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(s, ds/dm): eq. (44) if six_dof else eq. (33); ds/dm is (k, 10), moments of moment_indices(3).
    full_turn: α over (-π, π]; shift: the 6-dof shift length (None: sqrt(m00), the paper's), the
    points d sqrt(m00/m00*) from the centroid, or d with shift_fixed. discrete: moments of a
    point set, area μ20 + μ02 in place of m00 (m00_star: the desired one)."""

def moment_indices(order: int) -> list[tuple[int, int]]:
    """(p, q) of the rows of interaction_matrix(order): by total order, then p descending."""

def required_order(order: int, terms: Sequence[tuple[int, int, float]]) -> int:
    """Highest moment order the interaction matrices up to `order` read for these terms."""

def solve_square(
    l: npt.NDArray[np.float64], e: npt.NDArray[np.float64], gain: float, max_condition: float
) -> npt.NDArray[np.float64] | None:
    """-gain L⁻¹ e for a square L, or None (singular, 1-norm condition >= max_condition, not finite)."""

def simd_level() -> str:
    """SIMD level the kernels run at: "avx512", "avx2+fma", "neon" or "scalar" (the CPU's best, or PHOTOMOMENTS_SIMD's cap)."""

@final
class MipTexture:
    """A float32 texture and its anti-aliasing pyramid (built level by level when first needed)."""

    def __new__(cls, texture: npt.NDArray[np.float32], background: float = 0.0, clamp: bool = False) -> MipTexture: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def levels(self) -> int:
        """Number of levels, level 0 (the texture) included."""

def render_plane(
    texture: MipTexture,
    g: npt.NDArray[np.float64],
    width: int,
    height: int,
    antialias: bool = True,
    bias: float = 0.0,
) -> npt.NDArray[np.float64]:
    """(height, width) image of an unbounded plane through the 3x3 image -> texel homography g
    (third row 1/Z); releases the GIL, rows in parallel."""

def render_plane_batch(
    texture: MipTexture,
    gs: npt.NDArray[np.float64],
    width: int,
    height: int,
    antialias: bool = True,
    bias: float = 0.0,
) -> npt.NDArray[np.float64]:
    """(N, height, width) images for N homographies (N, 3, 3), on all cores."""

def render_quads(
    textures: Sequence[MipTexture],
    gs: npt.NDArray[np.float64],
    width: int,
    height: int,
    background: float = 0.0,
    antialias: bool = True,
    bias: float = 0.0,
    edge_samples: int = 1,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(image, depth) of bounded quads (clamped textures), the nearest one per pixel; depth
    inf where none is seen; pixels an edge crosses average edge_samples**2 samples."""

def measure_planes(
    jobs: list[tuple[Any, Any, Any, Any, tuple[float, float, float] | None, MipTexture, npt.NDArray[np.float64], bool, float, Any]],
) -> list[tuple[Any, Any, Any, Any, Any, Any] | str]:
    """The fused passes of `jobs` (kernel, squares' kernel, luminance feature, PCA-VS feature,
    PCA's plane, texture, g, antialias, bias, ops), each a task of the core's pool; per job
    (moments, squares' moments, L_I*ᵀ (I − I*), SSD, PCA's s, PCA's L_s), None where not
    asked, or the message of its pass's error."""
