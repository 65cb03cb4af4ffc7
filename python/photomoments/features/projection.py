"""A current image seen only through what the luminance law needs of it with L̂ at the desired
image: g = L_I*ᵀ (I - I*) and Σ (I - I*)², summed by the core as the image is rendered
(sim.simulate's fused pass; rust/luminance.rs `project_rendered`), so that the image is never
made. The law's normal equations are then (H*, g, ‖I - I*‖), the same bits as from the image.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .. import _core
from .base import DenseFeature, Measurement, Term


class LuminanceProjection(Measurement):
    """`g` (6,) and `ssd` of a current image against `native`, the desired image's core
    `_core.Luminance` (its L_I, its plane). It serves only the normal equations with L̂ at that
    desired image; `s` is empty (there is no image)."""

    def __init__(self, g: np.ndarray, ssd: float, native: _core.Luminance) -> None:
        self.s = np.empty(0)
        self.g = np.asarray(g, np.float64)
        self.ssd = float(ssd)
        self.native = native

    def normal_equations(
        self, feature: DenseFeature, desired: Measurement, terms: Sequence[Term], native: _core.Luminance | None
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """(H*, g, ‖e‖) when `terms` is L̂ at `desired` whose core object (`native`) is the one
        this projection was summed against; ValueError for anything else."""
        if not (len(terms) == 1 and terms[0][0] == 1.0 and terms[0][1] is desired and native is self.native):
            raise ValueError(
                f"a LuminanceProjection serves only L̂ at the desired image it was projected on "
                f"(interaction='desired', the same plane), not {len(terms)} term(s) for {type(feature).__name__}"
            )
        return self.native.hessian(), self.g.copy(), math.sqrt(self.ssd)
