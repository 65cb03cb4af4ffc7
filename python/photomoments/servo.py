"""The control law of eq. (31), v = -λ L̂⁺ (s - s*), kept apart from the features (ViSP's
vpServo): a `Servo` object a robot loop calls once per image.

    feature = pm.MomentFeatures(camera, dof=6, weight=pm.RadialWeight(a=650.0), depth=Z_star)
    servo = pm.Servo(feature, desired_image, interaction="desired", gain=1.0)
    step = servo.step(image)             # step.velocity (6,), step.error, step.status

or by name, `pm.Servo.from_name("wpm6", camera, desired_image, depth=Z_star, ...)` (the shortcut
`pm.Servo(camera, desired_image, features="wpm6", ...)` delegates to it).

L̂ is L_s(s(t), Ẑ) ("current"), L_s(s*, Ẑ*) ("desired") or their mean ("mean"), with Ẑ the
plane passed to `step` (default the feature's, (0, 0, 1/Z*)). The solve is Gauss-Newton
(L̂⁻¹, or the pseudo-inverse when L̂ is not square) or, for μ > 0, Levenberg-Marquardt
v = -λ (H + μ diag H)⁻¹ L̂ᵀ e with H = L̂ᵀ L̂; μ defaults to the feature's `damping`. No NaN or
infinite velocity ever leaves `step`: a lost target, a singular L̂ or a non-finite value gives
an explicit status and a zero velocity.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _core, checks
from .camera import Camera
from .checks import Plane
from .features import DenseFeature, FeatureName, Measurement, TargetLost, Term, VisualFeature, from_name
from .features.base import INTERACTION, CostFeature, Interaction
from .step import Status, Step

INTERACTIONS: tuple[Interaction, ...] = INTERACTION.choices

#: Largest condition number of L̂ (or of the damped H) accepted before the status "singular".
MAX_CONDITION = 1e12


class _ByName(type):
    """Servo's metaclass: the shortcut Servo(camera, image, features=name, ...) is
    Servo.from_name(name, camera, image, ...); a feature object goes to the constructor."""

    def __call__(cls, feature: object, desired_image: object, /, *args: Any, **options: Any) -> Any:
        if isinstance(feature, Camera):
            if options.get("depth", 1.0) is None:  # the shortcut took depth=None for 1 m before 0.2
                options["depth"] = 1.0
            return cls.from_name(  # type: ignore[attr-defined]  # cls is Servo
                options.pop("features", "wpm6"), feature, desired_image, *args, **options
            )
        return super().__call__(feature, desired_image, *args, **options)


class Servo(metaclass=_ByName):
    """Visual servoing: the camera velocity that drives `feature`'s error to zero.

    `feature` is a VisualFeature (`Servo.from_name` builds one by name). Options:
    `interaction` (which L̂; None: the feature's `default_interaction`, "desired" for all but
    PCA's), `gain` λ (1/s) or `adaptive_gain` (λ(0), λ(∞), slope λ'(0)) as
    ViSP's vpAdaptiveGain, `mu` the Levenberg-Marquardt damping (None: the feature's; 0:
    Gauss-Newton), `desired_plane` (A, B, C) of the scene at the desired pose (None: the
    feature's default).

    >>> import photomoments as pm
    >>> cam = pm.Camera.default()
    >>> desired = pm.sim.PlanarScene(pm.bundled_image(), 1.6).render(cam, pm.sim.pose((0, 0, 1.0)))
    >>> servo = pm.Servo.from_name("wpm4", cam, desired, gain=0.5)
    >>> step = servo.step(desired)
    >>> str(step.status), float(abs(step.velocity).max())
    ('ok', 0.0)
    """

    def __init__(
        self,
        feature: VisualFeature,
        desired_image: np.ndarray,
        *,
        interaction: Interaction | None = None,
        gain: float = 1.0,
        adaptive_gain: tuple[float, float, float] | None = None,
        mu: float | None = None,
        desired_plane: Plane | None = None,
    ) -> None:
        if not isinstance(feature, VisualFeature):
            raise TypeError(f"feature must be a VisualFeature (or use Servo.from_name), got {type(feature).__name__}")
        self.feature = feature
        self.camera = feature.camera
        self.interaction: Interaction = INTERACTION(feature.default_interaction if interaction is None else interaction)
        self.gain = checks.real("gain", gain, positive=True)
        self.adaptive_gain = checks.adaptive_gain(adaptive_gain)
        self.mu = feature.damping if mu is None else checks.real("mu", mu, non_negative=True)
        self.desired_plane = None if desired_plane is None else checks.plane(desired_plane, "desired_plane")
        self._cols = list(feature.dof)
        self._scalar = isinstance(feature, (DenseFeature, CostFeature))  # a one-element error
        self.desired: Measurement = feature.measure(desired_image)
        # What stays fixed from step to step: L* for every L̂ that reads it, L*⁻¹ for Gauss-Newton
        # on a square L*, the damped H* of a dense or cost feature (a cost's raw H*, for the mean).
        self._L_star: np.ndarray | None = None
        self._L_star_inverse: np.ndarray | None = None
        self._H_star_damped: np.ndarray | None = None
        self._H_star: np.ndarray | None = None
        if self.interaction != "current":
            self._prepare_desired()

    @classmethod
    def from_name(
        cls,
        name: FeatureName,
        camera: Camera,
        desired_image: np.ndarray,
        *,
        interaction: Interaction | None = None,
        gain: float = 1.0,
        adaptive_gain: tuple[float, float, float] | None = None,
        mu: float | None = None,
        desired_plane: Plane | None = None,
        **options: Any,
    ) -> Servo:
        """The law on the feature set `name` for `camera` (`features.from_name`: "wpm6",
        "wpm4", "uwpm6", "uwpm4", "luminance"), built with `options` (weight, depth, dof, and
        the family's own: border, orientation, shift, ...); the law's options as Servo's."""
        if not isinstance(camera, Camera):
            raise TypeError(f"camera must be a photomoments.Camera, got {type(camera).__name__}")
        feature = from_name(name, camera, **options)
        return cls(
            feature,
            desired_image,
            interaction=interaction,
            gain=gain,
            adaptive_gain=adaptive_gain,
            mu=mu,
            desired_plane=desired_plane,
        )

    def _prepare_desired(self) -> None:
        f, cols = self.feature, self._cols
        if isinstance(f, CostFeature):
            H = f.cost(self.desired, self.desired, self.desired_plane).hessian
            assert H is not None
            self._H_star = H[np.ix_(cols, cols)]
            A = self._damped(self._H_star)
            if not (np.isfinite(A).all() and np.linalg.eigvalsh(0.5 * (A + A.T))[0] > 0):
                raise ValueError("the cost's Hessian at the desired image is not positive definite: too little texture")
            if self.interaction == "desired":
                self._H_star_damped = A
            return
        if isinstance(f, DenseFeature):
            H, _, _ = f.normal_equations(self.desired, self.desired, [(1.0, self.desired, self.desired_plane)])
            A = self._damped(H[np.ix_(cols, cols)])
            if _solve(A, np.zeros(len(A)), 1.0, MAX_CONDITION) is None:  # the step's own test
                raise ValueError("H = L̂ᵀL̂ at the desired image is singular: the desired image has too little texture")
            if self.interaction == "desired" and not f.reweighted:
                self._H_star_damped = A
            return
        L = f.interaction(self.desired, self.desired_plane)
        L.setflags(write=False)
        self._L_star = L
        if self.interaction == "desired" and self.mu == 0 and len(L) == len(cols):
            Lr = L[:, cols]
            try:
                inv = self._L_star_inverse = np.linalg.inv(Lr)
            except np.linalg.LinAlgError:
                self._L_star_inverse = None  # every step reports "singular"
            else:  # a step's checks of L̂ = L*, made once: finite, and its 1-norm condition
                cond = np.abs(Lr).sum(axis=0).max() * np.abs(inv).sum(axis=0).max()
                self._fixed_checks: tuple[bool, bool] = (bool(np.isfinite(Lr).all()), bool(cond < MAX_CONDITION))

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
        """The velocity for the current image; `plane` = (A, B, C) of the scene now, for L̂
        "current" or "mean" (None: the feature's default). A bad image raises ValueError or TypeError."""
        f, d, at = self.feature, self.desired, self.interaction != "desired"
        try:  # with L̂ at this image, a feature may sum s and L̂ in one pass (measure_at)
            cur = f.measure_at(image, plane, reference=d) if at else f.measure(image, reference=d)
        except TargetLost:
            return self.step_measurement(None, plane)
        return self.step_measurement(cur, plane)

    def step_measurement(self, current: Measurement | None, plane: Plane | None = None) -> Step:
        """`step` from the current image's measurement by the law's feature (None: nothing
        measured, TargetLost: status "lost"); sim.simulate's fused pass needs no image."""
        f, cur = self.feature, current
        if cur is None:
            nan = np.full(len(self.desired.s) if not self._scalar else 1, np.nan)
            return Step(np.zeros(6), nan, math.inf, Status.LOST, nan)
        if not isinstance(cur, Measurement):
            raise TypeError(f"current must be a Measurement of the law's feature, got {type(cur).__name__}")
        if plane is not None:
            plane = checks.plane(plane)
        if isinstance(f, CostFeature):
            return self._newton(f, cur, plane)
        if isinstance(f, DenseFeature):
            H, g, norm = f.normal_equations(cur, self.desired, self._terms(cur, plane))
            e = np.array([norm])
            return self._finish(self._levenberg_marquardt(H, g, norm, self._H_star_damped), e, norm, e)
        e = f.error(cur, self.desired)
        norm = float(np.linalg.norm(e))
        inv = self._L_star_inverse if self.interaction == "desired" and not self.mu else None
        if inv is not None:  # -λ L*⁻¹ e, L*'s checks made once (_prepare_desired)
            finite, conditioned = self._fixed_checks
            if not (math.isfinite(norm) and finite):
                return self._finish(Status.NON_FINITE, e, norm, cur.s)
            return self._finish(-self._gain(norm) * (inv @ e) if conditioned else Status.SINGULAR, e, norm, cur.s)
        L = self._L_star
        if self.interaction != "desired":
            Lc = f.interaction(cur, plane)
            L = Lc if self.interaction == "current" else 0.5 * (Lc + L)
        assert L is not None
        Lr = L[:, self._cols]
        if not (math.isfinite(norm) and np.isfinite(Lr).all()):
            return Step(np.zeros(6), e, norm, Status.NON_FINITE, cur.s)
        if self.mu:
            v = self._levenberg_marquardt(Lr.T @ Lr, Lr.T @ e, norm, None, sliced=True)
        else:
            v = self._gauss_newton(Lr, e, norm)
        return self._finish(v, e, norm, cur.s)

    def _gauss_newton(self, Lr: np.ndarray, e: np.ndarray, norm: float) -> np.ndarray | Status:
        """-λ(‖e‖) L̂⁺ e, or a status."""
        if Lr.shape[0] != Lr.shape[1]:
            sv = np.linalg.svd(Lr, compute_uv=False)
            if not sv[-1] * MAX_CONDITION > sv[0]:
                return Status.SINGULAR
            pinv: np.ndarray = -self._gain(norm) * (np.linalg.pinv(Lr) @ e)
            return pinv
        # Inverse, 1-norm condition and velocity in one Rust call (a kept L*⁻¹: step_measurement).
        v = _solve(Lr, e, self._gain(norm), MAX_CONDITION)
        return Status.SINGULAR if v is None else v

    def _levenberg_marquardt(
        self, H: np.ndarray, g: np.ndarray, norm: float, fixed: np.ndarray | None, *, sliced: bool = False
    ) -> np.ndarray | Status:
        """-λ(‖e‖) (H + μ diag H)⁻¹ g over the feature's dof; `fixed` the damped H* (checked
        when it was cached) to use instead of H. One Rust call: the solve, the condition check."""
        cols = self._cols
        if not sliced:
            H, g = H[np.ix_(cols, cols)], g[cols]
        A = self._damped(H) if fixed is None else fixed
        if not (np.isfinite(A).all() and np.isfinite(g).all()):
            return Status.NON_FINITE
        v = _solve(A, g, self._gain(norm), MAX_CONDITION if fixed is None else math.inf)
        return Status.SINGULAR if v is None else v

    def _newton(self, f: CostFeature, cur: Measurement, plane: Plane | None) -> Step:
        """A cost feature's Newton step -λ(δ) Ĥ⁻¹ ∇c, with δ = (∇cᵀ Ĥ⁻¹ ∇c)^½ its error."""
        c = f.cost(cur, self.desired, plane, hessian=self.interaction != "desired")
        cols, fixed = self._cols, self._H_star_damped
        g, value = c.gradient[cols], np.array([c.value])
        if fixed is None:
            assert c.hessian is not None and (self.interaction == "current" or self._H_star is not None)
            H = c.hessian[np.ix_(cols, cols)]
            fixed = self._damped(H if self.interaction == "current" else 0.5 * (H + self._H_star))
        if not (np.isfinite(fixed).all() and np.isfinite(g).all() and math.isfinite(c.value)):
            return Step(np.zeros(6), np.array([math.nan]), math.nan, Status.NON_FINITE, value)
        u = _solve(fixed, g, 1.0, MAX_CONDITION if fixed is not self._H_star_damped else math.inf)
        decrement = -float(g @ u) if u is not None else -1.0
        if u is None or not decrement >= 0:  # singular, or Ĥ not positive definite: no descent
            return Step(np.zeros(6), np.array([math.nan]), math.nan, Status.SINGULAR, value)
        delta = math.sqrt(decrement)
        return self._finish(self._gain(delta) * u, np.array([delta]), delta, value)

    def _finish(self, vr: np.ndarray | Status, e: np.ndarray, norm: float, s: np.ndarray) -> Step:
        if isinstance(vr, Status):
            return Step(np.zeros(6), e, norm, vr, s)
        if not np.isfinite(vr).all():
            return Step(np.zeros(6), e, norm, Status.NON_FINITE, s)
        v = np.zeros(6)
        v[self._cols] = vr
        return Step(v, e, norm, Status.OK, s)


def _solve(A: np.ndarray, b: np.ndarray, gain: float, max_condition: float) -> np.ndarray | None:
    """-gain A⁻¹ b, or None when A is singular or its 1-norm condition is not below max_condition
    (Rust; float64 whatever a user's feature returns); a non-finite result comes back as is."""
    return _core.solve_square(np.asarray(A, np.float64), np.asarray(b, np.float64), gain, max_condition)
