"""The control law of eq. (31), v = -λ L̂⁻¹ (s - s*), kept apart from the features (ViSP's
vpServo): a `Servo` object a robot loop calls once per image.

    servo = pm.Servo(camera, desired_image, features="wpm6", depth=Z_star,
                     interaction="desired", gain=1.0)
    step = servo.step(image)             # step.velocity (6,), step.error, step.status

Features: "wpm6", "wpm4" (radial weight, default a = 650), "uwpm6", "uwpm4" (uniform weight);
6 dof (eq. 44) or SCARA (vx, vy, vz, ωz) (eq. 33). L̂ is L_s(s(t), Ẑ) ("current"),
L_s(s*, Ẑ*) ("desired") or their mean ("mean"), with Ẑ the plane passed to `step` or the
constant (0, 0, 1/Z*). No NaN or infinite velocity ever leaves `step`: a lost target, a
singular L̂ or a non-finite value gives an explicit status and a zero velocity.

"luminance" is the pure-luminance baseline (Collewet & Marchand, eqs. 10-11): s is the image
minus a border, and, as in ViSP's photometric servoing example, v = -λ (H + μ diag H)⁻¹ L_Iᵀ
(I - I*) with L_I and H = L_Iᵀ L_I at the desired image (Gauss-Newton for μ = 0,
Levenberg-Marquardt otherwise). Its `error` is the one-element ‖I - I*‖.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from . import _core
from .camera import Camera
from .image import as_image, describe_non_finite
from .features import feature_interaction, scara_features, six_dof_features, wrap_alpha
from .interaction import _plane
from .moments import MomentEngine
from .weights import RadialWeight, UniformWeight, Weight

FEATURE_SETS = ("wpm6", "wpm4", "uwpm6", "uwpm4", "luminance")
INTERACTIONS = ("current", "desired", "mean")
SCARA_DOF = [0, 1, 2, 5]  # vx, vy, vz, ωz

#: Largest condition number of L̂ accepted before the status "singular".
MAX_CONDITION = 1e12


@dataclass(frozen=True)
class Step:
    """One control step: the camera velocity (6,), the feature error s - s* (α wrapped), its
    norm, and a status: "ok", "lost" (nothing in view), "singular" (L̂ not invertible) or
    "non-finite"."""

    velocity: np.ndarray
    error: np.ndarray
    error_norm: float
    status: str
    features: np.ndarray


class Servo:
    """Visual servoing on photometric moments (eq. 31)."""

    def __init__(self, camera: Camera, desired_image, features: str = "wpm6", weight: Weight | None = None,
                 depth: float = 1.0, interaction: str = "desired", gain: float = 1.0,
                 desired_plane=None, adaptive_gain: tuple[float, float, float] | None = None,
                 mu: float = 0.01, border: int = 10, dof: int | None = None):
        if features not in FEATURE_SETS:
            raise ValueError(f"unknown features {features!r}: choose one of {', '.join(FEATURE_SETS)}")
        if interaction not in INTERACTIONS:
            raise ValueError(f"unknown interaction {interaction!r}: choose one of {', '.join(INTERACTIONS)}")
        if not isinstance(camera, Camera):
            raise TypeError(f"camera must be a photomoments.Camera, got {type(camera).__name__}")
        if not (_real(depth) and depth > 0):
            raise ValueError(f"depth (Z*) must be finite and > 0, got {depth!r}")
        if not (_real(gain) and gain > 0):
            raise ValueError(f"gain must be finite and > 0, got {gain!r}")
        if adaptive_gain is not None:
            try:
                lam0, lam_inf, slope = (float(g) for g in adaptive_gain)
            except (TypeError, ValueError):
                raise ValueError(f"adaptive_gain must be (λ(0), λ(∞), slope at 0), got {adaptive_gain!r}") from None
            if not (all(math.isfinite(g) for g in (lam0, lam_inf, slope)) and lam0 > lam_inf > 0 and slope > 0):
                raise ValueError(
                    f"adaptive_gain needs finite λ(0) > λ(∞) > 0 and a slope > 0, got {adaptive_gain!r}"
                )
            adaptive_gain = (lam0, lam_inf, slope)
        if dof not in (None, 4, 6):
            raise ValueError(f"dof must be 4 (vx, vy, vz, ωz) or 6, got {dof!r}")
        if features != "luminance" and dof is not None and dof != int(features[-1]):
            raise ValueError(f"features {features!r} control {features[-1]} dof, not {dof}")
        self.camera = camera
        self.kind = features
        self.depth = float(depth)
        self.interaction = interaction
        self.gain = float(gain)
        self.adaptive_gain = adaptive_gain
        self.default_plane = (0.0, 0.0, 1.0 / self.depth)
        plane_star = self.default_plane if desired_plane is None else _plane(desired_plane)
        if features == "luminance":
            if interaction != "desired":
                raise ValueError("the luminance law uses L_I and H at the desired image: interaction='desired'")
            if weight is not None:
                raise ValueError("the luminance feature takes no weight")
            self._init_luminance(desired_image, plane_star, mu, border, 6 if dof is None else dof)
            return
        if weight is None:
            weight = RadialWeight(a=650.0) if features.startswith("wpm") else UniformWeight()
        self.six_dof = features.endswith("6")
        self.weight = weight
        # Moments up to the order that L_m of the order-3 moments reads (4 for UWPM, 8 for WPM).
        self.engine = MomentEngine(camera, _core.required_order(3, weight.polynomial_terms()), weight)
        m_star = self.engine.moments(desired_image)
        if not (m_star[0, 0] > 0):
            raise ValueError("the desired image has nothing in view (m00 <= 0)")
        self.m00_star = float(m_star[0, 0])
        self._features = six_dof_features if self.six_dof else scara_features
        f_star = self._features(m_star, self.m00_star, self.depth)
        self.s_star = f_star.s
        self.L_star = feature_interaction(f_star, m_star, plane_star, weight)
        self._terms = weight.polynomial_terms()  # validated once, reused every step

    def _init_luminance(self, desired_image, plane_star, mu, border, dof) -> None:
        if not (_real(mu) and mu >= 0):
            raise ValueError(f"mu must be finite and >= 0 (0 is Gauss-Newton), got {mu!r}")
        if isinstance(border, bool) or not isinstance(border, int):
            raise TypeError(f"border must be an integer number of pixels, got {border!r}")
        img = _checked(desired_image, self.camera)
        cam = self.camera
        self.six_dof = dof == 6
        self.mu = float(mu)
        self.luminance = _core.Luminance(cam.width, cam.height, cam.px, cam.py, cam.u0, cam.v0, img, plane_star, border)
        cols = slice(None) if self.six_dof else SCARA_DOF
        H = self.luminance.hessian()[cols][:, cols]
        self.H_lm = H + self.mu * np.diag(np.diag(H))
        if not np.all(np.isfinite(self.H_lm)) or np.linalg.cond(self.H_lm) > MAX_CONDITION:
            raise ValueError("the desired image has too little texture: H = L_Iᵀ L_I is singular")

    def _gain(self, norm: float) -> float:
        if self.adaptive_gain is None:
            return self.gain
        lam0, lam_inf, slope = self.adaptive_gain  # ViSP's vpAdaptiveGain
        return (lam0 - lam_inf) * math.exp(-slope * norm / (lam0 - lam_inf)) + lam_inf

    def step(self, image, plane=None) -> Step:
        """The velocity for the current image; `plane` = (A, B, C) of the scene now (for
        interaction="current" or "mean"; default the constant (0, 0, 1/Z*))."""
        if self.kind == "luminance":
            return self._luminance_step(image)
        k = len(self.s_star)
        zero = np.zeros(6)
        m = self.engine.moments(image)  # raises ValueError on bad input (shape, dtype, NaN)
        if not (m[0, 0] > 1e-12 * self.m00_star):
            return Step(zero, np.full(k, np.nan), math.inf, "lost", np.full(k, np.nan))
        f = self._features(m, self.m00_star, self.depth)
        e = f.s - self.s_star
        e[-1] = wrap_alpha(e[-1])
        if self.interaction == "desired":
            L = self.L_star
        else:
            pl = self.default_plane if plane is None else _plane(plane)
            Lc = f.ds_dm @ _core.interaction_matrix(m, 3, pl, self._terms)  # eq. (30)
            L = Lc if self.interaction == "current" else 0.5 * (Lc + self.L_star)
        cols = slice(None) if self.six_dof else SCARA_DOF
        Lr = L[:, cols]
        norm = float(np.linalg.norm(e))
        if not (math.isfinite(norm) and np.isfinite(Lr).all()):
            return Step(zero, e, norm, "non-finite", f.s)
        try:
            inv = np.linalg.inv(Lr)
        except np.linalg.LinAlgError:
            return Step(zero, e, norm, "singular", f.s)
        # 1-norm condition number, from the inverse we need anyway (an SVD costs more).
        if not np.abs(Lr).sum(axis=0).max() * np.abs(inv).sum(axis=0).max() < MAX_CONDITION:
            return Step(zero, e, norm, "singular", f.s)
        vr = -self._gain(norm) * (inv @ e)
        if not np.isfinite(vr).all():
            return Step(zero, e, norm, "non-finite", f.s)
        v = np.zeros(6)
        v[cols] = vr
        return Step(v, e, norm, "ok", f.s)

    def _luminance_step(self, image) -> Step:
        img = as_image(image, self.camera)
        try:
            g, ssd = self.luminance.project(img)  # the core reports a non-finite sum itself
        except ValueError:
            msg = describe_non_finite(img)  # name the pixel, on the error path only
            if msg:
                raise ValueError(msg) from None
            raise
        norm = math.sqrt(ssd)
        e = np.array([norm])
        cols = slice(None) if self.six_dof else SCARA_DOF
        vr = -self._gain(norm) * np.linalg.solve(self.H_lm, g[cols])
        if not np.all(np.isfinite(vr)):
            return Step(np.zeros(6), e, norm, "non-finite", e)
        v = np.zeros(6)
        v[cols] = vr
        return Step(v, e, norm, "ok", e)


def _checked(image, camera: Camera):
    """The image validated for the camera; NaN or infinite pixels raise a ValueError."""
    img = as_image(image, camera)
    msg = describe_non_finite(img)
    if msg:
        raise ValueError(msg)
    return img


def _real(v) -> bool:
    """A finite real number (Python or NumPy), not a bool."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)
