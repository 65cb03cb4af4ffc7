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
        rows.append([
            -A * (p + 1) * _m(m, p, q) - B * p * _m(m, p - 1, q + 1) - C * p * _m(m, p - 1, q),
            -A * q * _m(m, p + 1, q - 1) - B * (q + 1) * _m(m, p, q) - C * q * _m(m, p, q - 1),
            A * (p + q + 3) * _m(m, p + 1, q) + B * (p + q + 3) * _m(m, p, q + 1) + C * (p + q + 2) * _m(m, p, q),
            q * _m(m, p, q - 1) + (p + q + 3) * _m(m, p, q + 1),
            -p * _m(m, p - 1, q) - (p + q + 3) * _m(m, p + 1, q),
            p * _m(m, p - 1, q + 1) - q * _m(m, p + 1, q - 1),
        ])
    return np.array(rows)


def L_radial(m, order, A, B, C, a):
    """Eq. (28) = eq. (23) + 4a L_w, transcribed line by line from the paper."""
    L = L_uniform(m, order, A, B, C)
    for k, (p, q) in enumerate(indices(order)):
        M = lambda i, j: _m(m, p + i, q + j)  # noqa: E731
        L[k, 0] += 4 * a * (A * (M(4, 0) + M(2, 2)) + B * (M(3, 1) + M(1, 3)) + C * (M(3, 0) + M(1, 2)))
        L[k, 1] += 4 * a * (A * (M(3, 1) + M(1, 3)) + B * (M(0, 4) + M(2, 2)) + C * (M(0, 3) + M(2, 1)))
        L[k, 2] -= 4 * a * (
            A * (M(5, 0) + 2 * M(3, 2) + M(1, 4))
            + B * (M(4, 1) + 2 * M(2, 3) + M(0, 5))
            + C * (M(4, 0) + 2 * M(2, 2) + M(0, 4))
        )
        L[k, 3] -= 4 * a * (M(4, 1) + 2 * M(2, 3) + M(0, 3) + M(2, 1) + M(0, 5))
        L[k, 4] += 4 * a * (M(3, 0) + M(1, 2) + M(5, 0) + 2 * M(3, 2) + M(1, 4))
    return L
