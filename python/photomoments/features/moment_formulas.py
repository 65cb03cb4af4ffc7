"""The features of eqs. (33) and (44) as functions of the moments, for a caller that holds
moments (MomentFeatures, features/moments.py, measures images): s and the exact ∂s/∂m from
the Rust core's dual numbers, and L_s = (∂s/∂m) L_m (eq. 30)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from .. import _core, checks
from ..interaction import interaction_matrix
from ..weights import Weight


@dataclass(frozen=True)
class Features:
    """Feature values `s` (k,) and their Jacobian `ds_dm` (k, 10) with respect to the moments
    in FEATURE_MOMENTS; `names` labels the entries."""

    s: np.ndarray
    ds_dm: np.ndarray
    names: tuple[str, ...]


SCARA_NAMES = ("xn", "yn", "an", "alpha")
SIX_DOF_NAMES = ("xn", "yn", "an", "rP1", "rP2", "alpha")

#: How α is measured: the paper's (modulo π) or over a full turn.
Orientation = Literal["paper", "full-turn"]
ORIENTATION: checks.Choice[Orientation] = checks.Choice("orientation", Orientation)
ORIENTATIONS = ORIENTATION.choices
#: Where the 6-dof shift points sit, besides a number d (MomentFeatures).
ShiftRule = Literal["auto", "paper"]
SHIFT_RULE: checks.Choice[ShiftRule] = checks.Choice("shift", ShiftRule)
SHIFTS = SHIFT_RULE.choices
#: Whether the shift length follows m00 (scaled) or stays fixed.
ShiftMode = Literal["scaled", "fixed"]
SHIFT_MODE: checks.Choice[ShiftMode] = checks.Choice("shift_mode", ShiftMode)
SHIFT_MODES = SHIFT_MODE.choices


def check_shift(shift: object, six_dof: bool = True) -> float | ShiftRule:
    """The `shift` option: "auto", "paper", or a length d > 0 (6 dof only); a ValueError
    naming it otherwise. The one check of MomentFeatures and the study's config."""
    if isinstance(shift, str):
        return SHIFT_RULE(shift)
    d = checks.real("shift", shift, positive=True)
    if not six_dof:
        raise ValueError("shift places the 6-dof shift points: it needs dof=6")
    return d


def _moments(m: object) -> np.ndarray:
    a = np.asarray(m, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f"features need moments up to order 3, a square (>=4, >=4) array; got shape {a.shape}")
    return a


def scara_features(m: object, m00_star: float, z_star: float) -> Features:
    """s = (x_n, y_n, a_n, α) of eq. (33) for moments `m` (to order >= 3), the desired area
    moment m00* and the desired depth Z* (m)."""
    s, jac = _core.features(_moments(m), False, float(m00_star), float(z_star))
    return Features(s, jac, SCARA_NAMES)


def six_dof_features(m: object, m00_star: float, z_star: float) -> Features:
    """s = (x_n, y_n, a_n, r_P1, r_P2, α) of eq. (44)."""
    s, jac = _core.features(_moments(m), True, float(m00_star), float(z_star))
    return Features(s, jac, SIX_DOF_NAMES)


def feature_interaction(f: Features, m: ArrayLike, plane: object, weight: Weight) -> np.ndarray:
    """L_s = (∂s/∂m) L_m (eq. 30): the (k, 6) interaction matrix of the features `f` of the
    moments `m`, for the scene plane (A, B, C) and the weight the moments were computed with."""
    L: np.ndarray = f.ds_dm @ interaction_matrix(m, 3, plane, weight)
    return L


def wrap_alpha(e: float, period: float = math.pi) -> float:
    """An α error wrapped into (-period/2, period/2]: the paper's α is defined modulo π (eq. 33
    halves an angle); the full-turn α modulo 2π."""
    half = period / 2
    w = (e + half) % period - half
    return half if w == -half else w


def check_desired(names: tuple[str, ...], s: np.ndarray, jac: np.ndarray) -> None:
    """ValueError when the desired image's features `s` (named `names`) or their Jacobian are
    not finite."""
    if not (np.isfinite(s).all() and np.isfinite(jac).all()):
        # A current image's undefined features are the law's to report (status non-finite);
        # a desired one's would make every later step meaningless.
        bad = ", ".join(n for n, v in zip(names, s, strict=True) if not math.isfinite(v)) or "their Jacobian"
        raise ValueError(
            f"the desired image's features are undefined ({bad}): too little structure in view "
            "for the moments (for example one bright pixel, or a symmetric pattern)"
        )
