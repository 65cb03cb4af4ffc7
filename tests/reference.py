"""Plain NumPy float64 transcriptions of the paper's formulas, written independently of the
library (no call into photomoments), against which the tests compare the Rust core."""

from __future__ import annotations

import numpy as np


def pixel_grid(width, height, px, py, u0, v0):
    u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    return (u - u0) / px, (v - v0) / py


def radial_weight(x, y, a, k=1.0):
    """Eq. (25)."""
    return k * np.exp(-a * (x**2 + y**2) ** 2)


def polynomial_weight(x, y, terms, k=1.0):
    """Eq. (24) in two variables: k exp(-Σ c x^i y^j)."""
    p = np.zeros_like(x)
    for (i, j), c in terms.items():
        p += c * x**i * y**j
    return k * np.exp(-p)


def moment(image, x, y, w, p, q, dA):
    """Eq. (1): m_pq = Σ x^p y^q w I dA, and the sum of the magnitudes of its terms."""
    t = x**p * y**q * w * image.astype(np.float64)
    return float(np.sum(t)) * dA, float(np.sum(np.abs(t))) * dA


def indices(order):
    return [(p, k - p) for k in range(order + 1) for p in range(k, -1, -1)]


def _m(m, p, q):
    return m[p, q] if p >= 0 and q >= 0 else 0.0


def L_uniform(m, order, A, B, C):
    """Eq. (23), one row per (p, q) in `indices(order)`."""
    rows = []
    for p, q in indices(order):
        rows.append(
            [
                -A * (p + 1) * _m(m, p, q) - B * p * _m(m, p - 1, q + 1) - C * p * _m(m, p - 1, q),
                -A * q * _m(m, p + 1, q - 1) - B * (q + 1) * _m(m, p, q) - C * q * _m(m, p, q - 1),
                A * (p + q + 3) * _m(m, p + 1, q) + B * (p + q + 3) * _m(m, p, q + 1) + C * (p + q + 2) * _m(m, p, q),
                q * _m(m, p, q - 1) + (p + q + 3) * _m(m, p, q + 1),
                -p * _m(m, p - 1, q) - (p + q + 3) * _m(m, p + 1, q),
                p * _m(m, p - 1, q + 1) - q * _m(m, p + 1, q - 1),
            ]
        )
    return np.array(rows)


def L_radial(m, order, A, B, C, a):
    """Eq. (28) = eq. (23) + 4a L_w, transcribed line by line from the paper."""
    L = L_uniform(m, order, A, B, C)
    for k, (p, q) in enumerate(indices(order)):
        M = lambda i, j, p=p, q=q: _m(m, p + i, q + j)  # noqa: E731
        L[k, 0] += 4 * a * (A * (M(4, 0) + M(2, 2)) + B * (M(3, 1) + M(1, 3)) + C * (M(3, 0) + M(1, 2)))
        L[k, 1] += 4 * a * (A * (M(3, 1) + M(1, 3)) + B * (M(0, 4) + M(2, 2)) + C * (M(0, 3) + M(2, 1)))
        L[k, 2] -= (
            4
            * a
            * (
                A * (M(5, 0) + 2 * M(3, 2) + M(1, 4))
                + B * (M(4, 1) + 2 * M(2, 3) + M(0, 5))
                + C * (M(4, 0) + 2 * M(2, 2) + M(0, 4))
            )
        )
        L[k, 3] -= 4 * a * (M(4, 1) + 2 * M(2, 3) + M(0, 3) + M(2, 1) + M(0, 5))
        L[k, 4] += 4 * a * (M(3, 0) + M(1, 2) + M(5, 0) + 2 * M(3, 2) + M(1, 4))
    return L


# --- Features of eqs. (33) and (44), on dual numbers in plain Python: the reference for the
# Rust implementation (photomoments._core.features).

import math  # noqa: E402

FEATURE_MOMENTS = indices(3)
_N = len(FEATURE_MOMENTS)


def moment_indices(order):
    return indices(order)


class Dual:
    """A value with its gradient with respect to the moments in FEATURE_MOMENTS."""

    __slots__ = ("g", "v")

    def __init__(self, v: float, g: np.ndarray):
        self.v = v
        self.g = g

    @staticmethod
    def const(v: float) -> Dual:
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

    def sqrt(self) -> Dual:
        r = math.sqrt(self.v)
        return Dual(r, self.g / (2.0 * r))

    def cos(self) -> Dual:
        return Dual(math.cos(self.v), -math.sin(self.v) * self.g)

    def sin(self) -> Dual:
        return Dual(math.sin(self.v), math.cos(self.v) * self.g)

    @staticmethod
    def atan2(y: Dual, x: Dual) -> Dual:
        d = x.v * x.v + y.v * y.v
        return Dual(math.atan2(y.v, x.v), (x.v * y.g - y.v * x.g) / d)


def _as_duals(m):
    m = np.asarray(m, dtype=np.float64)
    if m.ndim != 2 or m.shape[0] < 4 or m.shape[1] < 4:
        raise ValueError(f"features need moments up to order 3, a (>=4, >=4) array; got shape {m.shape}")
    eye = np.eye(_N)
    return {pq: Dual(float(m[pq]), eye[k]) for k, pq in enumerate(FEATURE_MOMENTS)}


def centred_moments(d, order=3):
    """μ_pq = ∬ (x - x_g)^p (y - y_g)^q w I (eq. 47), by the binomial theorem."""
    m00 = d[0, 0]
    xg, yg = d[1, 0] / m00, d[0, 1] / m00
    mu = {}
    for p, q in moment_indices(order):
        acc = Dual.const(0.0)
        for k in range(p + 1):
            for j in range(q + 1):
                c = math.comb(p, k) * math.comb(q, j)
                term = d[k, j] * c
                for _ in range(p - k):
                    term = term * (-1.0) * xg
                for _ in range(q - j):
                    term = term * (-1.0) * yg
                acc = acc + term
        mu[p, q] = acc
    return mu


def shifted_moments(mu, xsh, ysh):
    """The third-order shifted moments μ̃_pq (eq. 46) about the shift (xsh, ysh)."""
    out = {}
    for p, q in ((3, 0), (2, 1), (1, 2), (0, 3)):
        acc = Dual.const(0.0)
        for k in range(p + 1):
            for j in range(q + 1):
                term = mu[p - k, q - j] * (math.comb(p, k) * math.comb(q, j))
                for _ in range(k):
                    term = term * xsh
                for _ in range(j):
                    term = term * ysh
                acc = acc + term
        out[p, q] = acc
    return out


def ratio_invariant(t):
    """r = Φ1 / Φ2 of eqs. (40)-(41)."""
    phi1 = 3 * t[3, 0] * t[1, 2] + t[3, 0] * t[3, 0] + 3 * t[0, 3] * t[2, 1] + t[0, 3] * t[0, 3]
    phi2 = -1.0 * t[3, 0] * t[1, 2] + t[2, 1] * t[2, 1] - t[0, 3] * t[2, 1] + t[1, 2] * t[1, 2]
    return phi1 / phi2


def features_reference(m, six_dof, m00_star, z_star):
    """(s, ds_dm) of eq. (44) (six_dof) or eq. (33)."""
    d = _as_duals(m)
    m00 = d[0, 0]
    an = z_star * (m00_star / m00).sqrt()
    xn = d[1, 0] / m00 * an
    yn = d[0, 1] / m00 * an
    mu = centred_moments(d)
    alpha = 0.5 * Dual.atan2(2.0 * mu[1, 1], mu[2, 0] - mu[0, 2])
    fs = [xn, yn, an, alpha]
    if six_dof:
        radius = d[0, 0].sqrt()
        rs = [
            ratio_invariant(shifted_moments(mu, radius * th.cos(), radius * th.sin()))
            for th in (alpha, alpha + math.pi / 2)
        ]
        fs = [xn, yn, an, rs[0], rs[1], alpha]
    return np.array([f.v for f in fs]), np.array([f.g for f in fs])
