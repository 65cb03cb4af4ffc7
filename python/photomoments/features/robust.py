"""The M-estimators of robust luminance (`LuminanceFeature(robust=...)`): the per-pixel
weights of the residuals, in NumPy, the same formula as the core's (rust/robust.rs), which
the law uses; these serve the NumPy path of several interaction terms and the tests."""

from __future__ import annotations

from typing import Literal

import numpy as np

from .. import checks

#: The M-estimators of `LuminanceFeature(robust=...)` (rust/robust.rs).
Robust = Literal["tukey", "huber"]
ROBUST: checks.Choice[Robust] = checks.Choice("robust", Robust)
TUKEY_C, HUBER_K, MAD_TO_SIGMA = 4.6851, 1.345, 1.4826


def robust_weights(e: np.ndarray, estimator: Robust) -> np.ndarray:
    """The M-estimator's per-pixel weights of the residuals `e` (NumPy; the core's are the
    same formula): u = |e - med(e)| / (1.4826 MAD), Tukey (1 - (u/c)²)² below c, Huber min(1, k/u)."""
    d = np.abs(e - np.median(e))
    scale = MAD_TO_SIGMA * float(np.median(d))
    with np.errstate(divide="ignore", invalid="ignore"):
        u = d / scale if scale > 0 else np.where(d == 0, 0.0, np.inf)
        if ROBUST(estimator) == "tukey":
            return np.where(u < TUKEY_C, (1 - (u / TUKEY_C) ** 2) ** 2, 0.0)
        return np.where(u <= HUBER_K, 1.0, HUBER_K / u)
