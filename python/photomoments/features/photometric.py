"""Lighting-invariant moments (issue 20): moments of the image normalised, under the weight,
to the desired image's mean and spread, so that a change of light I -> g I + o (g > 0, the
same over the image) leaves them as they were. docs/features.md, "Under other light", has the
derivation; in short, with w the weight and dA the pixel's area:

    m_pq = ∬ w x^p y^q I dA,   n_00 = ∬ w I² dA,   M_pq = ∬ w x^p y^q dA (the weight alone)
    μ = m_00 / M_00,   σ² = n_00 / M_00 - μ²            (the weighted mean and variance of I)
    m̂_pq = (σ*/σ) (m_pq - μ M_pq) + μ* M_pq          (the moments of (σ*/σ)(I - μ) + μ*)

Under I -> g I + o: m -> g m + o M, n_00 -> g² n_00 + 2 g o m_00 + o² M_00, μ -> g μ + o,
σ -> g σ, so m̂ is unchanged (to rounding). At the desired image m̂ = m.

What the normalisation costs: m̂_00 = μ* M_00 = m_00* at every image, so the mass a_n of the
paper (eq. 33) no longer reads depth. The depth feature is read from the second-order spread
instead, S = m̂_20 + m̂_02 - (m̂_10² + m̂_01²)/m̂_00 (the trace of the centred second moments):
a_n = Z* (S*/S)^¼, which for a shape is Z (its second moments grow as Z⁻⁴), and x_n = x_g a_n,
y_n = y_g a_n as in the paper; α and the 6-dof r_P1, r_P2 are the paper's, of m̂.

The interaction matrix is exact: M does not move (the weight is fixed in the image), and
under brightness constancy I² moves with the image as I does, so n_00 has the interaction
row of an order-0 moment computed from the moments of I² (eq. 28 with I² for I: the same
border assumption). Then L_m̂ = (∂m̂/∂(m, n_00)) [L_m; L_n00] (`normalised_moments`' J), and
L_s = (∂s/∂m̂) L_m̂.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .. import _core, checks
from ..moments import moment_indices
from .base import TargetLost

#: What a moment feature reads of the light: "raw" the image's moments (the paper's), "affine"
#: the moments normalised to the desired image's weighted mean and spread (this module).
Photometric = Literal["raw", "affine"]
PHOTOMETRIC: checks.Choice[Photometric] = checks.Choice("photometric", Photometric)

_IDX = moment_indices(3)


@dataclass(frozen=True)
class Reference:
    """The desired image's weighted mean `mu`, spread `sigma` and second-order spread `spread`
    (S*), which the normalisation and a_n read."""

    mu: float
    sigma: float
    spread: float


def mean_and_spread(m00: float, n00: float, M00: float) -> tuple[float, float]:
    """(μ, σ) of an image from its m_00, n_00 and the weight's M_00; ValueError when σ is not
    above rounding (σ <= 1e-12 |μ|: a uniform image, no contrast to normalise)."""
    mu = m00 / M00
    var = n00 / M00 - mu * mu
    if not var > 1e-24 * mu * mu or not math.isfinite(var):
        raise ValueError(f"the image has no contrast under the weight (weighted variance {var:.3g})")
    return mu, math.sqrt(var)


def normalised_moments(
    m: np.ndarray, n00: float, M: np.ndarray, mu_star: float, sigma_star: float
) -> tuple[np.ndarray, np.ndarray]:
    """m̂_pq (p + q <= 3, in `moment_indices(3)` order) and J = ∂m̂/∂(m_pq, n_00), (10, 11):
    the ten moments of `m` then n_00. `M` the weight's own moments (to order >= 3)."""
    mu, sigma = mean_and_spread(float(m[0, 0]), n00, float(M[0, 0]))
    mv = np.array([m[p, q] for p, q in _IDX])
    Mv = np.array([M[p, q] for p, q in _IDX])
    c = mv - mu * Mv
    k = sigma_star / sigma
    mh = k * c + mu_star * Mv
    dmu = np.zeros(11)
    dmu[0] = 1.0 / M[0, 0]
    dsigma = np.zeros(11)  # σ = sqrt(n00/M00 - μ²)
    dsigma[10] = 0.5 / (sigma * M[0, 0])
    dsigma[0] = -mu / (sigma * M[0, 0])
    J = np.zeros((10, 11))
    J[:, :10] = k * np.eye(10)
    J -= k * np.outer(Mv, dmu)
    J -= (k / sigma) * np.outer(c, dsigma)
    return mh, J


def spread(mh: np.ndarray) -> tuple[float, np.ndarray]:
    """S = m̂_20 + m̂_02 - (m̂_10² + m̂_01²)/m̂_00 and ∂S/∂m̂ (10,)."""
    m00, m10, m01, m20, _, m02 = mh[:6]
    S = m20 + m02 - (m10 * m10 + m01 * m01) / m00
    dS = np.zeros(10)
    dS[0] = (m10 * m10 + m01 * m01) / (m00 * m00)
    dS[1], dS[2] = -2 * m10 / m00, -2 * m01 / m00
    dS[3] = dS[5] = 1.0
    return float(S), dS


def affine_features(
    mh: np.ndarray, six_dof: bool, ref: Reference, z_star: float, full_turn: bool, shift: float | None
) -> tuple[np.ndarray, np.ndarray]:
    """s and ∂s/∂m̂ (k, 10): the paper's features of m̂ (eqs. 33, 44; their α, r_P1, r_P2),
    with a_n = Z* (S*/S)^¼ and x_n = x_g a_n, y_n = y_g a_n (the module's docstring)."""
    square = np.zeros((4, 4))
    for (p, q), v in zip(_IDX, mh, strict=True):
        square[p, q] = v
    s, jac = _core.features(square, six_dof, float(mh[0]), z_star, full_turn, shift, shift is not None)
    S, dS = spread(mh)
    an = z_star * (ref.spread / S) ** 0.25 if S > 0 else math.nan
    dan = -0.25 * an / S * dS
    m00, m10, m01 = mh[:3]
    xg, yg = m10 / m00, m01 / m00
    dxg, dyg = np.zeros(10), np.zeros(10)
    dxg[0], dxg[1] = -xg / m00, 1.0 / m00
    dyg[0], dyg[2] = -yg / m00, 1.0 / m00
    s = np.array(s, dtype=np.float64)
    jac = np.array(jac, dtype=np.float64)
    s[0], s[1], s[2] = xg * an, yg * an, an
    jac[0] = an * dxg + xg * dan
    jac[1] = an * dyg + yg * dan
    jac[2] = dan
    return s, jac


def affine_measure(
    m: np.ndarray,
    n: np.ndarray,
    M: np.ndarray,
    ref: Reference | None,
    six_dof: bool,
    z_star: float,
    full_turn: bool,
    shift: float | None,
) -> tuple[np.ndarray, np.ndarray, Reference]:
    """s, ∂s/∂(m, n_00) (k, 11) and the reference of an image's moments `m`, those of its
    square `n` and the weight's `M`; `ref` None for the desired image (ValueError if it has
    no contrast or no spread), the desired's for a current one (TargetLost if it has none)."""
    if ref is None:
        mu, sigma = mean_and_spread(float(m[0, 0]), float(n[0, 0]), float(M[0, 0]))  # ValueError: no contrast
        S, _ = spread(normalised_moments(m, float(n[0, 0]), M, mu, sigma)[0])
        if not S > 0:
            raise ValueError(f"the desired image's normalised moments have no spread (S* = {S:.3g})")
        ref = Reference(mu, sigma, S)
    try:
        mh, J = normalised_moments(m, float(n[0, 0]), M, ref.mu, ref.sigma)
    except ValueError as e:
        raise TargetLost(f"nothing to normalise: {e}") from None
    s, dsdmh = affine_features(mh, six_dof, ref, z_star, full_turn, shift)
    return s, dsdmh @ J, ref
