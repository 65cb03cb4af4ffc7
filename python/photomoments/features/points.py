"""Moment features of point sets: servoing on segmented points (Tahri & Chaumette, T-RO 2005;
ViSP's `vpFeatureMomentCommon` on a DISCRETE `vpMomentObject`).

The features are MomentFeatures' (eqs. 33 and 44, the same Rust code and exact ∂s/∂m), of
the moments of the points (`photomoments.points`), with the point set's area: a point keeps
its mass as the camera moves, so m00 is constant and a_n = Z* sqrt(a*/a) reads
a = μ20 + μ02 instead (ViSP's vpMomentAreaNormalized on DISCRETE objects); so do the 6-dof
shift points. L_s = (∂s/∂m) L_m with L_m the point-set matrix, not the dense one.

No correspondence between the points is needed (the moments are sums over the set), but the
current set should hold the desired set's points: a point lost or gained changes the moments
by its share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from .. import _core, checks
from ..camera import Camera
from ..checks import Plane
from ..points import as_points, point_interaction_matrix, point_moments
from ..weights import UniformWeight, Weight
from .base import ALL_DOF, Dof, Measurement, TargetLost, VisualFeature
from .moment_formulas import (
    ORIENTATION,
    SCARA_NAMES,
    SHIFT_MODE,
    SIX_DOF_NAMES,
    Orientation,
    ShiftMode,
    ShiftRule,
    check_shift,
    wrap_alpha,
)
from .moments import LOST_FRACTION

#: The units of the points `measure` takes: pixels (u, v) of the camera, or normalized (x, y).
Units = Literal["pixel", "normalized"]
UNITS: checks.Choice[Units] = checks.Choice("units", Units)


@dataclass(frozen=True)
class PointMeasurement(Measurement):
    """Moment features of one point set: `s`, their Jacobian `ds_dm` (k, 10), the moments `m`
    (4, 4), the points `x`, `y` (normalized) and `masses`, the desired area a* = μ20* + μ02*
    and the shift length the 6-dof features used (None: sqrt(a))."""

    s: np.ndarray
    ds_dm: np.ndarray
    m: np.ndarray
    x: np.ndarray
    y: np.ndarray
    masses: np.ndarray
    area_star: float
    shift: float | None = None

    @property
    def area(self) -> float:
        """a = μ20 + μ02 of these points."""
        return _area(self.m)


def _area(m: np.ndarray) -> float:
    m00 = m[0, 0]
    return float(m[2, 0] - m[1, 0] ** 2 / m00 + m[0, 2] - m[0, 1] ** 2 / m00) if m00 > 0 else 0.0


class PointMomentFeatures(VisualFeature):
    """Moment features of a point set: (x_n, y_n, a_n, α) for 4 dof (vx, vy, vz, ωz), or
    (x_n, y_n, a_n, r_P1, r_P2, α) for 6, with a_n = Z* sqrt(a*/a), a = μ20 + μ02.

    `measure(points)` takes an (N, 2) array of points in `units` ("pixel": (u, v) of
    `camera`; "normalized": (x, y)), or (N, 3) with each point's mass (>= 0) last. `weight`
    (default UniformWeight, ViSP's) weighs each point by w(x, y), so that points fade out
    before they leave the view (RadialWeight). `depth`, `orientation`, `shift` and
    `shift_mode` are MomentFeatures', with a in place of m00: `shift="paper"` puts the 6-dof
    shift points sqrt(a) from the centroid, "auto" (default) sqrt(a / m00*) at the desired
    set (the set's RMS radius for unit masses), d a length d sqrt(a / a*).

    >>> import photomoments as pm
    >>> f = PointMomentFeatures(pm.Camera.default(), dof=4, units="normalized")
    >>> d = f.measure([[0.1, 0.0], [0.0, 0.1], [-0.1, -0.05]])
    >>> [round(float(v), 4) for v in d.s]  # x_n, y_n, a_n (= Z* at the desired set), α
    [0.0, 0.0167, 1.0, 0.438]
    """

    def __init__(
        self,
        camera: Camera,
        *,
        dof: Dof = 6,
        depth: float = 1.0,
        weight: Weight | None = None,
        units: Units = "pixel",
        orientation: Orientation = "paper",
        shift: float | ShiftRule = "auto",
        shift_mode: ShiftMode = "scaled",
    ) -> None:
        self._set_camera(camera, dof, depth)
        self.six_dof = self.dof == ALL_DOF
        weight = UniformWeight() if weight is None else weight
        if not isinstance(weight, Weight):
            raise TypeError(f"weight must be a photomoments weight, got {weight!r}")
        weight.polynomial_terms()  # ClosedFormError for a WeightMap: defined on pixels only
        self.weight = weight
        self.units: Units = UNITS(units)
        self.orientation: Orientation = ORIENTATION(orientation)
        self.shift: float | ShiftRule = check_shift(shift, self.six_dof)
        self.shift_mode: ShiftMode = SHIFT_MODE(shift_mode)
        if shift_mode == "fixed" and self.shift == "paper":
            raise ValueError('shift_mode="fixed" needs a length: shift="auto" or a number d, not "paper"')
        self.names = SIX_DOF_NAMES if self.six_dof else SCARA_NAMES

    def __repr__(self) -> str:
        return (
            f"PointMomentFeatures(dof={6 if self.six_dof else 4}, weight={self.weight!r}, depth={self.depth:g}, "
            f"units={self.units!r})"
        )

    def points(self, points: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, y, masses) of `points` ((N, 2) or (N, 3), in `units`), normalized."""
        a = np.asarray(points)
        if a.ndim == 2 and a.shape[1] == 3:
            x, y, mu = as_points(a[:, :2], a[:, 2])
        else:
            x, y, mu = as_points(a)
        if self.units == "pixel":
            x, y = self.camera.pixel_to_normalized(x, y)
        return np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64), mu

    def measure(self, image: ArrayLike, *, reference: Measurement | None = None) -> PointMeasurement:
        """The features of the points `image` ((N, 2) or (N, 3), see the class); TargetLost
        when they hold no mass (m00 = 0) or coincide (a = 0)."""
        x, y, mu = self.points(image)
        xy = np.stack([x, y], axis=1)
        m = point_moments(xy, 3, self.weight, mu)
        a = _area(m)
        if reference is None:
            if not (m[0, 0] > 0 and a > 0):
                raise TargetLost(f"the desired points have no extent (m00 = {m[0, 0]:.3g}, a = μ20 + μ02 = {a:.3g})")
            area_star = a
            shift = self._shift_length(a, float(m[0, 0]))
        else:
            if not isinstance(reference, PointMeasurement):
                raise TypeError(f"reference must be a PointMeasurement, got {type(reference).__name__}")
            area_star, shift = reference.area_star, reference.shift
            if not (m[0, 0] > 0 and a > LOST_FRACTION * area_star):
                raise TargetLost(f"the points have no extent: a = μ20 + μ02 = {a:.3g}, the desired {area_star:.3g}")
        full_turn, fixed = self.orientation == "full-turn", self.shift_mode == "fixed"
        s, jac = _core.features(m, self.six_dof, area_star, self.depth, full_turn, shift, fixed, True)
        if reference is None and not (np.isfinite(s).all() and np.isfinite(jac).all()):
            bad = ", ".join(n for n, v in zip(self.names, s, strict=True) if not math.isfinite(v)) or "their Jacobian"
            raise ValueError(f"the desired points' features are undefined ({bad}): a symmetric set?")
        return PointMeasurement(s, jac, m, x, y, mu, area_star, shift)

    def _shift_length(self, area_star: float, m00_star: float) -> float | None:
        if not self.six_dof or self.shift == "paper":
            return None
        return math.sqrt(area_star / m00_star) if self.shift == "auto" else float(self.shift)

    def error(self, current: Measurement, desired: Measurement) -> np.ndarray:
        e: np.ndarray = current.s - desired.s
        e[-1] = wrap_alpha(e[-1], 2 * math.pi if self.orientation == "full-turn" else math.pi)
        return e

    def interaction(self, measurement: Measurement, plane: Plane | None = None) -> np.ndarray:
        """L_s = (∂s/∂m) L_m, L_m of the points of `measurement` on `plane` (None: the
        default plane, (0, 0, 1/Z*))."""
        if not isinstance(measurement, PointMeasurement):
            raise TypeError(f"measurement must be a PointMeasurement, got {type(measurement).__name__}")
        pl = self.default_plane if plane is None else checks.plane(plane)
        xy = np.stack([measurement.x, measurement.y], axis=1)
        Lm = point_interaction_matrix(xy, 3, pl, self.weight, measurement.masses)
        L: np.ndarray = measurement.ds_dm @ Lm
        return L
