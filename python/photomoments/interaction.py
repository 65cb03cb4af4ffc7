"""Interaction matrices of the moments: dm_pq/dt = L_pq · v, v = (vx, vy, vz, ωx, ωy, ωz).

For w = K exp(-P(x, y)) the gradient moments of eq. (14) reduce to plain moments (Green's
theorem, eqs. 19-20, with w·I = 0 on the border), and eq. (15) becomes a closed form:
eq. (23) for the uniform weight (needs moments to order + 1), eq. (28) for the radial weight
(order + 5), and in general order + 1 + deg P. The Rust core assembles them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from . import _core, checks
from .weights import Weight


def interaction_matrix(m: ArrayLike, order: int, plane: object, weight: Weight) -> np.ndarray:
    """Interaction matrix (n, 6) of every moment with p + q <= `order`, rows in
    `moment_indices(order)` order, for moments `m` computed with `weight` and a scene plane
    `plane = (A, B, C)`, 1/Z = A x + B y + C (a fronto-parallel plane at depth Z: (0, 0, 1/Z)).

    Raises ValueError naming the order needed if `m` does not reach it, or if the result
    overflows (moments or plane too large for float64), and ClosedFormError for a weight
    without a closed form (WeightMap).
    """
    if not isinstance(weight, Weight):
        raise TypeError(f"weight must be a photomoments weight, got {weight!r}")
    m = np.asarray(m)
    if m.dtype.kind not in "uif":
        raise TypeError(f"moments must be real numbers, got dtype {m.dtype}")
    m = np.asarray(m, dtype=np.float64)
    if m.ndim != 2 or m.shape[0] != m.shape[1] or m.shape[0] == 0:
        raise ValueError(f"moments must be a square (k+1, k+1) array as MomentEngine returns, got shape {m.shape}")
    order = checks.order("order", order)
    terms = weight.polynomial_terms()
    L = _core.interaction_matrix(m, order, checks.plane(plane), terms)
    if not np.isfinite(L).all():
        raise ValueError("the interaction matrix overflows float64: the moments or the plane are too large")
    return L
