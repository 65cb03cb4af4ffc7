"""The control law of eq. (31), v = -λ L̂⁺ (s - s*), kept apart from the features (ViSP's
vpServo): a `Servo` object a robot loop calls once per image.

    feature = pm.MomentFeatures(camera, dof=6, weight=pm.RadialWeight(a=650.0), depth=Z_star)
    servo = pm.Servo(feature, desired_image, interaction="desired", gain=1.0)
    step = servo.step(image)             # step.velocity (6,), step.error, step.status

or, the shortcut, `pm.Servo(camera, desired_image, features="wpm6", depth=Z_star, ...)`.

L̂ is L_s(s(t), Ẑ) ("current"), L_s(s*, Ẑ*) ("desired") or their mean ("mean"), with Ẑ the
plane passed to `step` (default the feature's, (0, 0, 1/Z*)). The solve is Gauss-Newton
(L̂⁻¹, or the pseudo-inverse when L̂ is not square) or, for μ > 0, Levenberg-Marquardt
v = -λ (H + μ diag H)⁻¹ L̂ᵀ e with H = L̂ᵀ L̂; μ defaults to the feature's `damping`. No NaN or
infinite velocity ever leaves `step`: a lost target, a singular L̂ or a non-finite value gives
an explicit status and a zero velocity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Literal

import numpy as np

from . import _core, checks
from .camera import Camera
from .checks import Plane
from .features import DenseFeature, Measurement, TargetLost, Term, VisualFeature, from_name
from .weights import Weight

Interaction = Literal["current", "desired", "mean"]
INTERACTIONS: tuple[str, ...] = ("current", "desired", "mean")

#: Largest condition number of L̂ (or of the damped H) accepted before the status "singular".
MAX_CONDITION = 1e12


class Status(str, Enum):
    """How a control step (or a simulated run) ended. Compares equal to its string value."""

    OK = "ok"
    LOST = "lost"  # nothing in view to measure
    SINGULAR = "singular"  # L̂ (or the damped H) not invertible
    NON_FINITE = "non-finite"  # a NaN or infinite value on the way
    LEFT_SCENE = "left-scene"  # simulator: the camera went behind the scene plane
    JOINT_LIMIT = "joint-limit"  # arm simulator: a joint reached its limit (it stops there)
    ARM_SINGULAR = "arm-singular"  # arm simulator: the arm's Jacobian is (near) singular

    def __str__(self) -> str:
        return str(self.value)

    def __format__(self, spec: str) -> str:
        return format(str(self.value), spec)


@dataclass(frozen=True)
class Step:
    """One control step: the camera velocity (6,) in the camera frame (m/s, rad/s), the
    feature error e = s - s* (a dense feature reports the one-element ‖e‖), its norm, the
    status, and the feature values s (for a dense feature, ‖e‖ again)."""

    velocity: np.ndarray
    error: np.ndarray
    error_norm: float
    status: Status
    features: np.ndarray


class Servo:
    """Visual servoing: the camera velocity that drives `feature`'s error to zero.

    `feature` is a VisualFeature, or a Camera with `features` naming a feature set ("wpm6",
    "wpm4", "uwpm6", "uwpm4", "luminance") built with `weight`, `depth` (Ẑ*, m), `dof` and
    `border` (the shortcut; those four are refused with a feature object). Options:
    `interaction` (which L̂), `gain` λ (1/s) or `adaptive_gain` (λ(0), λ(∞), slope λ'(0)) as
    ViSP's vpAdaptiveGain, `mu` the Levenberg-Marquardt damping (None: the feature's; 0:
    Gauss-Newton), `desired_plane` (A, B, C) of the scene at the desired pose (None: the
    feature's default).
    """

    def __init__(
        self,
        feature: VisualFeature | Camera,
        desired_image: np.ndarray,
        *,
        features: str | None = None,
        weight: Weight | None = None,
        depth: float | None = None,
        dof: int | None = None,
        border: int | None = None,
        interaction: Interaction = "desired",
        gain: float = 1.0,
        adaptive_gain: tuple[float, float, float] | None = None,
        mu: float | None = None,
        desired_plane: Plane | None = None,
    ) -> None:
        checks.one_of("interaction", interaction, INTERACTIONS)
        if isinstance(feature, Camera):
            feature = from_name(
                "wpm6" if features is None else features,
                feature,
                weight=weight,
                depth=1.0 if depth is None else depth,
                dof=dof,
                border=border,
            )
        elif not isinstance(feature, VisualFeature):
            raise TypeError(f"feature must be a VisualFeature or a Camera, got {type(feature).__name__}")
        else:
            given = [
                k
                for k, v in dict(features=features, weight=weight, depth=depth, dof=dof, border=border).items()
                if v is not None
            ]
            if given:
                raise TypeError(f"{', '.join(given)}: options of the feature object, not of Servo, when given one")
        self.feature = feature
        self.camera = feature.camera
        self.interaction: Interaction = interaction
        self.gain = checks.real("gain", gain, positive=True)
        self.adaptive_gain = _adaptive(adaptive_gain)
        self.mu = feature.damping if mu is None else checks.real("mu", mu, non_negative=True)
        self.desired_plane = None if desired_plane is None else checks.plane(desired_plane, "desired_plane")
        self._cols = list(feature.dof)
        self._dense = isinstance(feature, DenseFeature)
        self.desired: Measurement = feature.measure(desired_image)
        # What stays fixed from step to step: L* and its inverse, or the damped H*.
        self._L_star: np.ndarray | None = None
        self._fixed: np.ndarray | None = None
        if interaction != "current":
            self._prepare_desired()

    def _prepare_desired(self) -> None:
        f, cols = self.feature, self._cols
        if self._dense:
            assert isinstance(f, DenseFeature)
            H, _, _ = f.normal_equations(self.desired, self.desired, [(1.0, self.desired, self.desired_plane)])
            A = self._damped(H[np.ix_(cols, cols)])
            if _solve(A, np.zeros(len(A)), 1.0, MAX_CONDITION) is None:  # the step's own test
                raise ValueError("H = L̂ᵀL̂ at the desired image is singular: the desired image has too little texture")
            if self.interaction == "desired":
                self._fixed = A
            return
        L = f.interaction(self.desired, self.desired_plane)
        L.setflags(write=False)
        self._L_star = L
        if self.interaction == "desired" and self.mu == 0 and len(L) == len(cols):
            try:
                self._fixed = np.linalg.inv(L[:, cols])
            except np.linalg.LinAlgError:
                self._fixed = None  # every step reports "singular"

    @property
    def s_star(self) -> np.ndarray:
        """The desired feature values s*."""
        return self.desired.s

    @property
    def L_star(self) -> np.ndarray | None:
        """L̂ at the desired measurement (read-only), when the interaction uses it and the
        feature is not dense; None otherwise."""
        return self._L_star

    def _damped(self, H: np.ndarray) -> np.ndarray:
        return H + self.mu * np.diag(np.diag(H)) if self.mu else H

    def _gain(self, norm: float) -> float:
        if self.adaptive_gain is None:
            return self.gain
        lam0, lam_inf, slope = self.adaptive_gain  # ViSP's vpAdaptiveGain
        return (lam0 - lam_inf) * math.exp(-slope * norm / (lam0 - lam_inf)) + lam_inf

    def _terms(self, current: Measurement, plane: Plane | None) -> list[Term]:
        if self.interaction == "desired":
            return [(1.0, self.desired, self.desired_plane)]
        if self.interaction == "current":
            return [(1.0, current, plane)]
        return [(0.5, current, plane), (0.5, self.desired, self.desired_plane)]

    def step(self, image: np.ndarray, plane: Plane | None = None) -> Step:
        """The velocity for the current image; `plane` = (A, B, C) of the scene now, for
        interaction "current" or "mean" (None: the feature's default plane). A bad image
        (shape, dtype, NaN pixels) raises ValueError or TypeError."""
        f = self.feature
        try:
            cur = f.measure(image, reference=self.desired)
        except TargetLost:
            nan = np.full(len(self.desired.s) if not self._dense else 1, np.nan)
            return Step(np.zeros(6), nan, math.inf, Status.LOST, nan)
        if plane is not None:
            plane = checks.plane(plane)
        if self._dense:
            assert isinstance(f, DenseFeature)
            H, g, norm = f.normal_equations(cur, self.desired, self._terms(cur, plane))
            e = np.array([norm])
            return self._finish(self._solve_normal(H, g, norm), e, norm, e)
        e = f.error(cur, self.desired)
        norm = float(np.linalg.norm(e))
        L = self._L_star
        if self.interaction != "desired":
            Lc = f.interaction(cur, plane)
            L = Lc if self.interaction == "current" else 0.5 * (Lc + L)
        assert L is not None
        Lr = L[:, self._cols]
        if not (math.isfinite(norm) and np.isfinite(Lr).all()):
            return Step(np.zeros(6), e, norm, Status.NON_FINITE, cur.s)
        return self._finish(self._solve(Lr, e, norm), e, norm, cur.s)

    def _solve(self, Lr: np.ndarray, e: np.ndarray, norm: float) -> np.ndarray | Status:
        """-λ(‖e‖) L̂⁺ e (Gauss-Newton) or the Levenberg-Marquardt step, or a status."""
        if self.mu:
            return self._solve_normal(Lr.T @ Lr, Lr.T @ e, norm, sliced=True)
        if Lr.shape[0] != Lr.shape[1]:
            sv = np.linalg.svd(Lr, compute_uv=False)
            if not sv[-1] * MAX_CONDITION > sv[0]:
                return Status.SINGULAR
            return -self._gain(norm) * (np.linalg.pinv(Lr) @ e)
        inv = self._fixed if self.interaction == "desired" else None
        if inv is None:
            # Inverse, 1-norm condition number and velocity in one Rust call (9 µs in NumPy).
            v = _solve(Lr, e, self._gain(norm), MAX_CONDITION)
            return Status.SINGULAR if v is None else v
        # 1-norm condition number, from the inverse we need anyway (an SVD costs more).
        if not np.abs(Lr).sum(axis=0).max() * np.abs(inv).sum(axis=0).max() < MAX_CONDITION:
            return Status.SINGULAR
        return -self._gain(norm) * (inv @ e)

    def _solve_normal(self, H: np.ndarray, g: np.ndarray, norm: float, *, sliced: bool = False) -> np.ndarray | Status:
        """-λ(‖e‖) (H + μ diag H)⁻¹ g over the feature's dof."""
        cols = self._cols
        if not sliced:
            H, g = H[np.ix_(cols, cols)], g[cols]
        A = self._fixed if (self._dense and self._fixed is not None) else self._damped(H)
        if not (np.isfinite(A).all() and np.isfinite(g).all()):
            return Status.NON_FINITE
        # One Rust call: the solve and the 1-norm condition check (the fixed A was checked).
        v = _solve(A, g, self._gain(norm), math.inf if A is self._fixed else MAX_CONDITION)
        return Status.SINGULAR if v is None else v

    def _finish(self, vr: np.ndarray | Status, e: np.ndarray, norm: float, s: np.ndarray) -> Step:
        if isinstance(vr, Status):
            return Step(np.zeros(6), e, norm, vr, s)
        if not np.isfinite(vr).all():
            return Step(np.zeros(6), e, norm, Status.NON_FINITE, s)
        v = np.zeros(6)
        v[self._cols] = vr
        return Step(v, e, norm, Status.OK, s)


def _solve(A: np.ndarray, b: np.ndarray, gain: float, max_condition: float) -> np.ndarray | None:
    """-gain A⁻¹ b, or None when A is singular or its 1-norm condition number is not below
    max_condition (Rust; float64 whatever a user's feature returns). A non-finite result
    comes back as it is, for the law to report "non-finite"."""
    return _core.solve_square(np.asarray(A, np.float64), np.asarray(b, np.float64), gain, max_condition)


def _adaptive(adaptive_gain: object) -> tuple[float, float, float] | None:
    if adaptive_gain is None:
        return None
    try:
        lam0, lam_inf, slope = (float(g) for g in adaptive_gain)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise ValueError(f"adaptive_gain must be (λ(0), λ(∞), slope at 0), got {adaptive_gain!r}") from None
    if not (all(math.isfinite(g) for g in (lam0, lam_inf, slope)) and lam0 > lam_inf > 0 and slope > 0):
        raise ValueError(f"adaptive_gain needs finite λ(0) > λ(∞) > 0 and a slope > 0, got {adaptive_gain!r}")
    return lam0, lam_inf, slope
