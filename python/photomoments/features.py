"""Visual features built from the moments, with their exact Jacobians ∂s/∂m (Section III).

* `scara_features`: s_r = (x_n, y_n, a_n, α), eq. (33), with the centred moments of eq. (34),
  for the 4 dof (vx, vy, vz, ωz).
* `six_dof_features`: s = (x_n, y_n, a_n, r_P1, r_P2, α), eq. (44), where r = Φ1/Φ2 (eqs.
  40-41) is computed from moments shifted (eq. 42) to the points P1 and P2 of eq. (43).

Every feature is computed on `Dual` numbers that carry the gradient with respect to the
moments m_pq (p + q <= 3) along with the value (forward-mode automatic differentiation), so
∂s/∂m is exact to rounding and Appendix A (which has typos, NOTES.md) is never needed. The
feature interaction matrix is then L_s = (∂s/∂m) L_m (eq. 30).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .moments import moment_indices

#: The moments the features read, in this order (the rows of L_m they need).
FEATURE_MOMENTS = moment_indices(3)
_N = len(FEATURE_MOMENTS)


class Dual:
    """A value with its gradient with respect to the moments in FEATURE_MOMENTS."""

    __slots__ = ("v", "g")

    def __init__(self, v: float, g: np.ndarray):
        self.v = v
        self.g = g

    @staticmethod
    def const(v: float) -> "Dual":
        return Dual(float(v), np.zeros(_N))

    def __add__(self, o):
        if isinstance(o, Dual):
            return Dual(self.v + o.v, self.g + o.g)
        return Dual(self.v + o, self.g)

    __radd__ = __add__

    def __sub__(self, o):
        if isinstance(o, Dual):
            return Dual(self.v - o.v, self.g - o.g)
        return Dual(self.v - o, self.g)

    def __rsub__(self, o):
        return Dual(o - self.v, -self.g)

    def __neg__(self):
        return Dual(-self.v, -self.g)

    def __mul__(self, o):
        if isinstance(o, Dual):
            return Dual(self.v * o.v, self.g * o.v + o.g * self.v)
        return Dual(self.v * o, self.g * o)

    __rmul__ = __mul__

    def __truediv__(self, o):
        if isinstance(o, Dual):
            return Dual(self.v / o.v, (self.g * o.v - o.g * self.v) / (o.v * o.v))
        return Dual(self.v / o, self.g / o)

    def __rtruediv__(self, o):
        return Dual(o / self.v, -o * self.g / (self.v * self.v))

    def sqrt(self) -> "Dual":
        r = math.sqrt(self.v)
        return Dual(r, self.g / (2.0 * r))

    def cos(self) -> "Dual":
        return Dual(math.cos(self.v), -math.sin(self.v) * self.g)

    def sin(self) -> "Dual":
        return Dual(math.sin(self.v), math.cos(self.v) * self.g)

    @staticmethod
    def atan2(y: "Dual", x: "Dual") -> "Dual":
        d = x.v * x.v + y.v * y.v
        return Dual(math.atan2(y.v, x.v), (x.v * y.g - y.v * x.g) / d)


def _as_duals(m: np.ndarray) -> dict[tuple[int, int], Dual]:
    m = np.asarray(m, dtype=np.float64)
    if m.ndim != 2 or m.shape[0] < 4 or m.shape[1] < 4:
        raise ValueError(f"features need moments up to order 3, a (>=4, >=4) array; got shape {m.shape}")
    eye = np.eye(_N)
    return {pq: Dual(float(m[pq]), eye[k]) for k, pq in enumerate(FEATURE_MOMENTS)}


def centred_moments(d: dict, order: int = 3) -> dict[tuple[int, int], Dual]:
    """μ_pq = ∬ (x - x_g)^p (y - y_g)^q w I (eq. 47), by the binomial theorem."""
    m00 = d[0, 0]
    xg, yg = d[1, 0] / m00, d[0, 1] / m00
    mu = {}
    for p, q in moment_indices(order):
        acc = Dual.const(0.0)
        for k in range(p + 1):
            for l in range(q + 1):
                c = math.comb(p, k) * math.comb(q, l)
                term = d[k, l] * c
                for _ in range(p - k):
                    term = term * (-1.0) * xg
                for _ in range(q - l):
                    term = term * (-1.0) * yg
                acc = acc + term
        mu[p, q] = acc
    return mu


def shifted_moments(mu: dict, xsh: Dual, ysh: Dual) -> dict[tuple[int, int], Dual]:
    """The third-order shifted moments μ̃_pq (eq. 46) about the shift (xsh, ysh)."""
    out = {}
    for p, q in ((3, 0), (2, 1), (1, 2), (0, 3)):
        acc = Dual.const(0.0)
        for k in range(p + 1):
            for l in range(q + 1):
                term = mu[p - k, q - l] * (math.comb(p, k) * math.comb(q, l))
                for _ in range(k):
                    term = term * xsh
                for _ in range(l):
                    term = term * ysh
                acc = acc + term
        out[p, q] = acc
    return out


def ratio_invariant(t: dict) -> Dual:
    """r = Φ1 / Φ2 of eqs. (40)-(41)."""
    phi1 = 3 * t[3, 0] * t[1, 2] + t[3, 0] * t[3, 0] + 3 * t[0, 3] * t[2, 1] + t[0, 3] * t[0, 3]
    phi2 = -1.0 * t[3, 0] * t[1, 2] + t[2, 1] * t[2, 1] - t[0, 3] * t[2, 1] + t[1, 2] * t[1, 2]
    return phi1 / phi2


@dataclass(frozen=True)
class Features:
    """Feature values `s` (k,) and their Jacobian `ds_dm` (k, 10) with respect to the moments
    in FEATURE_MOMENTS; `names` labels the entries."""

    s: np.ndarray
    ds_dm: np.ndarray
    names: tuple[str, ...]


def _check_area(m00: float, m00_star: float, z_star: float) -> None:
    if not (math.isfinite(m00) and m00 > 0):
        raise ValueError(f"m00 = {m00!r}: nothing in view (the features need m00 > 0)")
    if not (math.isfinite(m00_star) and m00_star > 0):
        raise ValueError(f"the desired m00* must be finite and > 0, got {m00_star!r}")
    if not (math.isfinite(z_star) and z_star > 0):
        raise ValueError(f"the desired depth Z* must be finite and > 0, got {z_star!r}")


def _common(m, m00_star: float, z_star: float):
    d = _as_duals(m)
    _check_area(d[0, 0].v, m00_star, z_star)
    m00 = d[0, 0]
    an = z_star * (m00_star / m00).sqrt()
    xn = d[1, 0] / m00 * an
    yn = d[0, 1] / m00 * an
    mu = centred_moments(d)
    alpha = 0.5 * Dual.atan2(2.0 * mu[1, 1], mu[2, 0] - mu[0, 2])
    return d, mu, xn, yn, an, alpha


def scara_features(m, m00_star: float, z_star: float) -> Features:
    """s_r = (x_n, y_n, a_n, α) of eq. (33) for moments `m` (to order >= 3), the desired area
    moment m00* and the desired depth Z*."""
    _, _, xn, yn, an, alpha = _common(m, m00_star, z_star)
    fs = (xn, yn, an, alpha)
    return Features(np.array([f.v for f in fs]), np.array([f.g for f in fs]), ("xn", "yn", "an", "alpha"))


def six_dof_features(m, m00_star: float, z_star: float) -> Features:
    """s = (x_n, y_n, a_n, r_P1, r_P2, α) of eq. (44)."""
    d, mu, xn, yn, an, alpha = _common(m, m00_star, z_star)
    radius = d[0, 0].sqrt()
    rs = []
    for theta in (alpha, alpha + math.pi / 2):
        t = shifted_moments(mu, radius * theta.cos(), radius * theta.sin())
        rs.append(ratio_invariant(t))
    fs = (xn, yn, an, rs[0], rs[1], alpha)
    return Features(
        np.array([f.v for f in fs]), np.array([f.g for f in fs]), ("xn", "yn", "an", "rP1", "rP2", "alpha")
    )


def wrap_alpha(e: float) -> float:
    """An α error wrapped into (-π/2, π/2]: α is defined modulo π (eq. 33 halves an angle)."""
    w = (e + math.pi / 2) % math.pi - math.pi / 2
    return math.pi / 2 if w == -math.pi / 2 else w
