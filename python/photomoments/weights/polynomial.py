"""The weights with a closed-form interaction matrix, w = k exp(-P(x, y)) for a polynomial P:

* `UniformWeight`: w = 1, the uniformly weighted moments (UWPM), interaction matrix eq. (23).
* `RadialWeight(a, k)`: w = k exp(-a (x² + y²)²), eq. (25), the weighted moments (WPM),
  interaction matrix eq. (28).
* `PolynomialWeight(terms, k)`: any polynomial P = Σ c_ij x^i y^j, the family of eq. (24). Its
  derivatives are -P_x w and -P_y w, so its interaction matrix is again a closed form in the
  moments (see `interaction.py`).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping
from math import comb

import numpy as np
from numpy.typing import ArrayLike

from .. import checks
from ..camera import Camera
from .base import Weight


class UniformWeight(Weight):
    """w = 1: uniformly weighted photometric moments (UWPM), eq. (23).

    The weight never vanishes, so the closed form holds only for a scene on a black surround
    (the paper's information-persistence assumption); `border_max` warns about it.
    """

    def evaluate(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        return np.ones(np.broadcast(np.asarray(x), np.asarray(y)).shape)

    def weight_map(self, camera: Camera) -> None:
        return None

    def polynomial_terms(self) -> list[tuple[int, int, float]]:
        return []

    def _leak_message(self, camera: Camera, leak: float) -> str:
        return (
            "UniformWeight does not vanish on the image border: eq. (23) holds only when the "
            "scene lies on a black surround inside the view (information persistence); use "
            "RadialWeight for content that enters or leaves the view"
        )

    def __repr__(self) -> str:
        return "UniformWeight()"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, UniformWeight)

    def __hash__(self) -> int:
        return hash(UniformWeight)


class PolynomialWeight(Weight):
    """w = k exp(-P(x, y)), P = Σ c_ij x^i y^j: the weight family of eq. (24).

    `terms` maps exponent pairs (i, j) to coefficients c_ij, e.g. `{(4, 0): 900.0, (0, 4):
    2800.0}` for an elliptical weight matched to a 4:3 image. The constant term only rescales
    w. `PolynomialWeight.radial([c1, c2, ...])` builds P = c1 r² + c2 r⁴ + ... .
    """

    def __init__(self, terms: Mapping[tuple[int, int], float], k: float = 1.0):
        if not isinstance(terms, Mapping):
            raise TypeError("terms must map (i, j) exponent pairs to coefficients")
        clean: dict[tuple[int, int], float] = {}
        for key, c in terms.items():
            if (
                not isinstance(key, tuple)
                or len(key) != 2
                or not all(isinstance(e, numbers.Integral) and not isinstance(e, bool) for e in key)
                or min(key) < 0
            ):
                raise ValueError(f"exponents must be pairs of non-negative integers, got {key!r}")
            c = checks.real(f"coefficient of x^{key[0]} y^{key[1]}", c)
            if c != 0.0:
                ij = (int(key[0]), int(key[1]))
                clean[ij] = clean.get(ij, 0.0) + c
        self.terms = clean
        self.k = checks.real("k", k)
        if self.k <= 0:
            raise ValueError(f"k (the peak weight factor) must be > 0, got {self.k}")

    @classmethod
    def radial(cls, coefficients: Iterable[float], k: float = 1.0) -> PolynomialWeight:
        """P = Σ_n coefficients[n-1] (x² + y²)^n, n = 1, 2, ...: a rotation-symmetric weight,
        which leaves the ωz column of the interaction matrix unchanged."""
        terms: dict[tuple[int, int], float] = {}
        for n, c in enumerate(coefficients, start=1):
            c = checks.real(f"coefficient of r^{2 * n}", c)
            for j in range(n + 1):
                key = (2 * (n - j), 2 * j)
                terms[key] = terms.get(key, 0.0) + c * comb(n, j)
        return cls(terms, k)

    def evaluate(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        p = np.zeros(np.broadcast(x, y).shape)
        for (i, j), c in self.terms.items():
            p = p + c * x**i * y**j
        with np.errstate(over="ignore", under="ignore"):
            w: np.ndarray = self.k * np.exp(-p)
        return w

    def polynomial_terms(self) -> list[tuple[int, int, float]]:
        return [(i, j, c) for (i, j), c in sorted(self.terms.items(), key=lambda t: (-t[0][0], t[0][1]))]

    def __repr__(self) -> str:
        return f"PolynomialWeight({self.terms!r}, k={self.k!r})"

    def __eq__(self, other: object) -> bool:
        """Equal weights: the same function w (whatever the class that built it)."""
        return isinstance(other, PolynomialWeight) and (self.terms, self.k) == (other.terms, other.k)

    def __hash__(self) -> int:
        return hash((frozenset(self.terms.items()), self.k))


def _border_r2(camera: Camera) -> float:
    """The smallest x² + y² on the image border (ValueError if the principal point is on it)."""
    bx, by = camera.border()
    r2 = float(np.min(bx * bx + by * by))
    if r2 <= 0.0:
        raise ValueError("the principal point lies on the image border: no radial weight vanishes there")
    return r2


class RadialWeight(PolynomialWeight):
    """w = k exp(-a (x² + y²)²), eq. (25): the paper's weighted moments (WPM), eq. (28).

    The paper uses a = 650 at 640x480, px = 800; that leaves w = 0.005 on the middle of the
    top and bottom edges (docs/paper-notes.md), enough to bias the interaction matrix where bright
    content meets the border. `for_camera` carries a = 650 to another camera (the default of the
    WPM features), `vanishing_on` picks a from a target leak, `covering` from the paper's rule.
    """

    def __init__(self, a: float = 650.0, k: float = 1.0):
        a = checks.real("a", a)
        if not 0 <= a <= 1e300:  # 2a, the x² y² coefficient, must stay finite
            raise ValueError(f"a must be in [0, 1e300] (a = 0 is the uniform weight), got {a}")
        super().__init__({(4, 0): a, (2, 2): 2.0 * a, (0, 4): a}, k)
        self.a = a

    @classmethod
    def vanishing_on(cls, camera: Camera, leak: float = 1e-6, k: float = 1.0) -> RadialWeight:
        """The RadialWeight whose largest value on the border of `camera` is `leak` times k."""
        leak = checks.real("leak", leak)
        if not 0.0 < leak < 1.0:
            raise ValueError(f"leak must be in (0, 1), got {leak}")
        r2 = _border_r2(camera)
        return cls(a=-math.log(leak) / (r2 * r2), k=k)

    @classmethod
    def for_camera(cls, camera: Camera, k: float = 1.0) -> RadialWeight:
        """The paper's a = 650 (chosen for 640x480 at px = 800) carried to `camera`: the same
        leak on the border, a = 650 (r*/r)⁴ with r the border's nearest normalized radius
        (r* the default camera's). Exactly 650 on Camera.default()."""
        return cls(a=650.0 * (_border_r2(Camera.default()) / _border_r2(camera)) ** 2, k=k)

    @classmethod
    def covering(cls, camera: Camera, level: float = 0.5, fraction: float = 0.4, k: float = 1.0) -> RadialWeight:
        """The paper's rule (Section V): the RadialWeight with `fraction` of the pixels of
        `camera` above `level` times its peak (the paper asks for 40 % above 0.5 and 90 % above
        0.01). It says nothing of the border: check `border_leak`."""
        level, fraction = checks.real("level", level), checks.real("fraction", fraction)
        if not (0.0 < level < 1.0 and 0.0 < fraction < 1.0):
            raise ValueError(f"level and fraction must be in (0, 1), got {level} and {fraction}")
        x, y = camera.grid()
        r4 = float(np.quantile(((x * x + y * y) ** 2).ravel(), fraction))
        if r4 <= 0.0:
            raise ValueError(f"{fraction:.0%} of the pixels sit at the principal point: no radial weight covers them")
        return cls(a=-math.log(level) / r4, k=k)

    def evaluate(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        r2 = x * x + y * y
        with np.errstate(under="ignore"):
            w: np.ndarray = self.k * np.exp(-self.a * r2 * r2)
        return w

    def __repr__(self) -> str:
        return f"RadialWeight(a={self.a:g}, k={self.k:g})"
