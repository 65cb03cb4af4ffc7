"""Visual features built from the moments, with their exact Jacobians ∂s/∂m (Section III).

* `scara_features`: s_r = (x_n, y_n, a_n, α), eq. (33), for the 4 dof (vx, vy, vz, ωz):
  x_n = x_g a_n, y_n = y_g a_n, a_n = Z* sqrt(m00* / m00), x_g = m10/m00, y_g = m01/m00,
  α = ½ atan2(2 μ11, μ20 - μ02) with the centred moments of eq. (34).
* `six_dof_features`: s = (x_n, y_n, a_n, r_P1, r_P2, α), eq. (44), where r = Φ1/Φ2
  (eqs. 40-41), Φ1 = 3 μ̃30 μ̃12 + μ̃30² + 3 μ̃03 μ̃21 + μ̃03², Φ2 = -μ̃30 μ̃12 + μ̃21² - μ̃03 μ̃21
  + μ̃12², from the moments shifted (eqs. 42, 46) to P1 = x_g + sqrt(m00) (cos α, sin α) and
  P2 = x_g + sqrt(m00) (cos(α + π/2), sin(α + π/2)) (eq. 43).

The Rust core computes them on dual numbers that carry the gradient with respect to the ten
moments m_pq (p + q <= 3) along with the value (forward-mode automatic differentiation), so
∂s/∂m is exact to rounding and Appendix A (which has typos, NOTES.md) is never needed. The
feature interaction matrix is L_s = (∂s/∂m) L_m (eq. 30): `feature_interaction`.

Note that sqrt(m00) in eq. (43) carries the intensity scale: with intensities on a 0-255
scale the shift points sit about 16 times farther out than with intensities in [0, 1].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _core
from .interaction import interaction_matrix
from .moments import moment_indices
from .weights import Weight

#: The moments the features read, in this order (the columns of ∂s/∂m, the rows of L_m).
FEATURE_MOMENTS = moment_indices(3)


@dataclass(frozen=True)
class Features:
    """Feature values `s` (k,) and their Jacobian `ds_dm` (k, 10) with respect to the moments
    in FEATURE_MOMENTS; `names` labels the entries."""

    s: np.ndarray
    ds_dm: np.ndarray
    names: tuple[str, ...]


def _moments(m) -> np.ndarray:
    m = np.asarray(m, dtype=np.float64)
    if m.ndim != 2 or m.shape[0] != m.shape[1]:
        raise ValueError(f"features need moments up to order 3, a square (>=4, >=4) array; got shape {m.shape}")
    return m


def scara_features(m, m00_star: float, z_star: float) -> Features:
    """s_r = (x_n, y_n, a_n, α) of eq. (33) for moments `m` (to order >= 3), the desired area
    moment m00* and the desired depth Z*."""
    s, jac = _core.features(_moments(m), False, float(m00_star), float(z_star))
    return Features(s, jac, ("xn", "yn", "an", "alpha"))


def six_dof_features(m, m00_star: float, z_star: float) -> Features:
    """s = (x_n, y_n, a_n, r_P1, r_P2, α) of eq. (44)."""
    s, jac = _core.features(_moments(m), True, float(m00_star), float(z_star))
    return Features(s, jac, ("xn", "yn", "an", "rP1", "rP2", "alpha"))


def feature_interaction(f: Features, m, plane, weight: Weight) -> np.ndarray:
    """L_s = (∂s/∂m) L_m (eq. 30): the (k, 6) interaction matrix of the features `f` of the
    moments `m`, for the scene plane (A, B, C) and the weight the moments were computed with."""
    return f.ds_dm @ interaction_matrix(m, 3, plane, weight)


def wrap_alpha(e: float) -> float:
    """An α error wrapped into (-π/2, π/2]: α is defined modulo π (eq. 33 halves an angle)."""
    w = (e + math.pi / 2) % math.pi - math.pi / 2
    return math.pi / 2 if w == -math.pi / 2 else w
