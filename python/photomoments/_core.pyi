"""Type stub of the native module photomoments._core (Rust, pyo3). Use the Python API
(photomoments.MomentEngine, photomoments.interaction_matrix): it validates arguments first."""

import numpy as np
import numpy.typing as npt

MAX_ORDER: int

class MomentKernel:
    """Moments m[p, q] = Σ x^p y^q w I dA, p + q <= order, for one camera and weight map."""

    def __init__(
        self,
        width: int,
        height: int,
        px: float,
        py: float,
        u0: float,
        v0: float,
        order: int,
        weight: npt.NDArray[np.float64] | None = None,
    ) -> None: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def order(self) -> int: ...
    def moments(self, image: npt.NDArray[np.uint8 | np.uint16 | np.float32 | np.float64]) -> npt.NDArray[np.float64]:
        """(order+1, order+1) float64; releases the GIL."""
    def moments_batch(
        self, stack: npt.NDArray[np.uint8 | np.uint16 | np.float32 | np.float64]
    ) -> npt.NDArray[np.float64]:
        """(N, order+1, order+1) float64 for an (N, H, W) stack, on all cores."""

class Luminance:
    """Pure-luminance feature of a desired image: L_I (eq. 11) and H = L_Iᵀ L_I there."""

    def __init__(
        self,
        width: int,
        height: int,
        px: float,
        py: float,
        u0: float,
        v0: float,
        desired: npt.NDArray[np.uint8 | np.uint16 | np.float32 | np.float64],
        plane: tuple[float, float, float],
        border: int,
    ) -> None: ...
    def project(self, image: npt.NDArray[np.uint8 | np.uint16 | np.float32 | np.float64]) -> tuple[npt.NDArray[np.float64], float]:
        """(L_Iᵀ (I - I*) (6,), Σ (I - I*)²); releases the GIL."""
    def hessian(self) -> npt.NDArray[np.float64]: ...
    def interaction(self) -> npt.NDArray[np.float64]: ...
    def __len__(self) -> int: ...

def interaction_matrix(
    m: npt.NDArray[np.float64],
    order: int,
    plane: tuple[float, float, float],
    terms: list[tuple[int, int, float]],
) -> npt.NDArray[np.float64]:
    """(n, 6) rows of eq. (15) with closed-form gradient moments for w = K exp(-Σ c x^i y^j)."""

def features(
    m: npt.NDArray[np.float64], six_dof: bool, m00_star: float, z_star: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(s, ds/dm): eq. (44) if six_dof else eq. (33); ds/dm is (k, 10), moments of moment_indices(3)."""

def moment_indices(order: int) -> list[tuple[int, int]]: ...
def required_order(order: int, terms: list[tuple[int, int, float]]) -> int: ...
def simd_level() -> str: ...
