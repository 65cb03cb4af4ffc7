"""Moments of point sets and their interaction matrices (ViSP's DISCRETE `vpMomentObject`;
O. Tahri and F. Chaumette, "Point-based and region-based image moments for visual servoing of
planar objects", IEEE T-RO 2005).

A point set is an image of Diracs: points (x_k, y_k) in normalized coordinates with masses
μ_k (1 each by default). Eq. (1) of a moment engine with weight w, applied to that image,
gives m_pq = Σ_k μ_k w(x_k, y_k) x_k^p y_k^q: the weight applies as it does to pixels, with
no pixel area (a Dirac integrates to its mass). With the uniform weight these are ViSP's
DISCRETE moments.

Each point moves as ViSP's `vpFeaturePoint`: ẋ = L_x v, ẏ = L_y v with
L_x = [-1/Z, 0, x/Z, x y, -(1 + x²), y], L_y = [0, -1/Z, y/Z, 1 + y², -x y, -x] and
1/Z = A x + B y + C, so that, f = w x^p y^q,

    L[m_pq] = Σ_k μ_k (∂f/∂x L_x + ∂f/∂y L_y),   ∂w/∂x = -P_x w for w = K exp(-P).

The dense formula (eq. 15) has one more term, ∬ f (∂ẋ/∂x + ∂ẏ/∂y) w I dA: an image's
intensity is spread over a patch whose area changes as the camera moves, a point's mass is
not. So L[m00] = 0 for points and the uniform weight, and for the points (1, 1), (2, 2) at
Z = 1 the ωx entry of L[y_g] is 1 + mean(y²) = 3.5, where the dense formula of the same
moments gives 1 + y_g² + 4 μ02/m00 = 4.25 (docs/features.md).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from . import _core, checks
from .weights import ClosedFormError, Weight


def as_points(xy: ArrayLike, masses: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, μ) of N >= 1 points `xy` (N, 2), finite real numbers, and their `masses` (N,),
    finite and >= 0 (None: 1 each), as float64 arrays; a ValueError or TypeError naming the
    argument otherwise."""
    a = np.asarray(xy)
    if a.dtype.kind not in "uif":
        raise TypeError(f"xy must hold real numbers (N, 2), got dtype {a.dtype}")
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"xy must be an (N, 2) array of points (x, y), got shape {a.shape}")
    if a.shape[0] == 0:
        raise ValueError("xy holds no points: a point set needs N >= 1")
    a = a.astype(np.float64)
    if not np.isfinite(a).all():
        k = int(np.argwhere(~np.isfinite(a))[0, 0])
        raise ValueError(f"xy must be finite: point {k} is {tuple(a[k])}")
    if masses is None:
        mu = np.ones(a.shape[0])
    else:
        mu = np.asarray(masses)
        if mu.dtype.kind not in "uif":
            raise TypeError(f"masses must be real numbers, got dtype {mu.dtype}")
        if mu.shape != (a.shape[0],):
            raise ValueError(f"masses must have shape ({a.shape[0]},), one per point, got {mu.shape}")
        mu = mu.astype(np.float64)
        bad = ~(np.isfinite(mu) & (mu >= 0))
        if bad.any():
            k = int(np.argwhere(bad)[0, 0])
            raise ValueError(f"masses must be finite and >= 0: masses[{k}] = {mu[k]}")
    return a[:, 0].copy(), a[:, 1].copy(), mu


def _weights(x: np.ndarray, y: np.ndarray, weight: Weight) -> np.ndarray:
    try:
        with np.errstate(over="ignore", under="ignore"):
            w = np.asarray(weight.evaluate(x, y), dtype=np.float64)
    except ClosedFormError:
        raise ClosedFormError(
            f"{weight!r} is defined on pixels only, not at points: use UniformWeight, RadialWeight or PolynomialWeight"
        ) from None
    if not np.isfinite(w).all():
        raise ValueError(f"{weight!r} is not finite at every point")
    return w


def _powers(v: np.ndarray, n: int) -> np.ndarray:
    """(N, n + 1): the columns v^0 ... v^n."""
    return np.asarray(v[:, None] ** np.arange(n + 1), dtype=np.float64)


def _finite(a: np.ndarray, what: str) -> np.ndarray:
    if not np.isfinite(a).all():
        raise ValueError(f"the {what} overflow float64: the points or the plane are too large")
    return a


def point_moments(xy: ArrayLike, order: int, weight: Weight, masses: ArrayLike | None = None) -> np.ndarray:
    """Moments m (order+1, order+1) of the points `xy` (N, 2) with `masses`, in the layout of
    `MomentEngine.moments`: m[p, q] = Σ μ_k w(x_k, y_k) x_k^p y_k^q, zero where p + q > order.

    >>> from photomoments import UniformWeight
    >>> point_moments([[1.0, 1.0], [2.0, 2.0]], 2, UniformWeight())
    array([[2., 3., 5.],
           [3., 5., 0.],
           [5., 0., 0.]])
    """
    x, y, mu = as_points(xy, masses)
    order = checks.order("order", order)
    b = mu * _weights(x, y, weight)
    with np.errstate(over="ignore", invalid="ignore"):
        m = (_powers(x, order) * b[:, None]).T @ _powers(y, order)
    p, q = np.indices(m.shape)
    m[p + q > order] = 0.0
    return _finite(m, "moments")


def point_interaction_matrix(
    xy: ArrayLike, order: int, plane: object, weight: Weight, masses: ArrayLike | None = None
) -> np.ndarray:
    """Interaction matrix (n, 6) of every moment m_pq with p + q <= `order` of the points `xy`
    (N, 2) with `masses`, rows in `moment_indices(order)` order, for the points on the plane
    `plane = (A, B, C)`, 1/Z = A x + B y + C, and moments weighted by `weight` (module doc).

    >>> from photomoments import UniformWeight
    >>> L = point_interaction_matrix([[1.0, 1.0], [2.0, 2.0]], 1, (0, 0, 1), UniformWeight())
    >>> L[0]  # m00 of points does not change
    array([0., 0., 0., 0., 0., 0.])
    """
    x, y, mu = as_points(xy, masses)
    order = checks.order("order", order)
    A, B, C = checks.plane(plane)
    terms = weight.polynomial_terms()  # ClosedFormError for a WeightMap
    b = mu * _weights(x, y, weight)
    with np.errstate(over="ignore", invalid="ignore"):
        zi = A * x + B * y + C
        zero = np.zeros_like(x)
        Lx = np.stack([-zi, zero, x * zi, x * y, -(1 + x * x), y], axis=1)
        Ly = np.stack([zero, -zi, y * zi, 1 + y * y, -x * y, -x], axis=1)
        # P_x and P_y of w = K exp(-P), P = Σ c x^i y^j.
        px, py = zero.copy(), zero.copy()
        for i, j, c in terms:
            if i > 0:
                px += c * i * x ** (i - 1) * y**j
            if j > 0:
                py += c * j * x**i * y ** (j - 1)
        X, Y = _powers(x, order), _powers(y, order)
        rows = []
        for p, q in _core.moment_indices(order):
            f = X[:, p] * Y[:, q]
            fx = (p * X[:, p - 1] * Y[:, q] if p else zero) - px * f
            fy = (q * X[:, p] * Y[:, q - 1] if q else zero) - py * f
            rows.append((b * fx) @ Lx + (b * fy) @ Ly)
    return _finite(np.array(rows).reshape(-1, 6), "interaction matrix entries")
