"""What a visual feature is to the control law: the small protocol every feature family
implements (ViSP's vpBasicFeature, without the state).

A feature family turns an image into a `Measurement` (the feature values `s` and whatever
its interaction matrix needs), compares two measurements (`error`, e = s - s*, with any
wrapping the feature needs) and gives its interaction matrix at a measurement and a scene
plane (`interaction`, L_s with ṡ = L_s v). `Servo` needs nothing else, so a new family is one
new module; see `tests/test_servo.py` for a toy feature written in twenty lines.

Frames and units: v = (vx, vy, vz, ωx, ωy, ωz) in the camera frame (m/s, rad/s); planes are
(A, B, C) with 1/Z = A x + B y + C in normalized image coordinates (1/m).

A dense feature (one value per pixel, `DenseFeature`) also provides the normal equations
L̂ᵀL̂ and L̂ᵀe directly, so that the law never holds an (N, 6) matrix or an N-vector.

A cost feature (`CostFeature`: mutual information) has no error vector to drive to zero: the
law minimises its scalar cost c by Newton steps, v = -λ (H + μ diag H)⁻¹ ∇c, from the cost's
gradient and Hessian in v, and reports the Newton decrement δ = (∇cᵀ Ĥ⁻¹ ∇c)^½ as its error
(δ²/2 is the decrease the quadratic model still predicts: zero at the optimum, whatever the
optimum's value).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .. import checks
from ..camera import Camera
from ..checks import Plane

#: All six velocity components (vx, vy, vz, ωx, ωy, ωz), by index.
ALL_DOF: tuple[int, ...] = (0, 1, 2, 3, 4, 5)
#: The SCARA (4-dof) components (vx, vy, vz, ωz), by index.
SCARA_DOF: tuple[int, ...] = (0, 1, 2, 5)
#: The `dof` option of the feature families: all six, or the SCARA four.
Dof = Literal[4, 6]
DOF: checks.Choice[Dof] = checks.Choice("dof", Dof)
#: Where the law evaluates L̂: at the current measurement, the desired one, or their mean.
Interaction = Literal["current", "desired", "mean"]
INTERACTION: checks.Choice[Interaction] = checks.Choice("interaction", Interaction)


class TargetLost(ValueError):
    """The image holds nothing this feature can measure (for moments: m00 = 0). `Servo.step`
    turns it into the status "lost"; measuring a desired image raises it as a ValueError."""


class Measurement:
    """A feature measured on one image. `s` holds the feature values, in the order of the
    feature's `names` (for a dense feature, one value per pixel)."""

    s: np.ndarray


class VisualFeature(ABC):
    """A visual feature family for `Servo`.

    Attributes every feature sets: `camera` (the Camera its images come from), `names`
    (labels of the entries of s; for a dense feature, a one-element summary label), `dof`
    (indices of the velocity components it controls, ALL_DOF or SCARA_DOF), `damping` (the
    Levenberg-Marquardt μ it asks of the law by default; 0 for Gauss-Newton),
    `default_interaction` (the L̂ the law uses unless told: the measured best of the family)
    and `default_plane` (the plane (A, B, C) used when the law passes None).
    """

    camera: Camera
    names: tuple[str, ...]
    dof: tuple[int, ...] = ALL_DOF
    damping: float = 0.0
    default_interaction: Interaction = "desired"
    default_plane: Plane = (0.0, 0.0, 1.0)

    def _set_camera(self, camera: Camera, dof: Dof, depth: float) -> None:
        """Check and set what every image feature has: `camera`, `dof` (6, or the SCARA 4),
        the desired depth `depth` (m) and the default plane (0, 0, 1/Z*) it gives."""
        if not isinstance(camera, Camera):
            raise TypeError(f"camera must be a photomoments.Camera, got {type(camera).__name__}")
        self.dof = ALL_DOF if DOF(dof) == 6 else SCARA_DOF
        self.camera = camera
        self.depth = checks.depth("depth (Z*)", depth)
        self.default_plane = (0.0, 0.0, 1.0 / self.depth)

    @abstractmethod
    def measure(self, image: np.ndarray, *, reference: Measurement | None = None) -> Measurement:
        """Measure one image. `reference` is the desired measurement, for features
        normalized by it (a_n of eq. 33 needs m00*); None measures a desired image. Raises
        ValueError or TypeError for a bad image, TargetLost when nothing can be measured."""

    def measure_at(self, image: np.ndarray, plane: Plane | None, *, reference: Measurement) -> Measurement:
        """`measure` a current image of which the law will also ask L_s for `plane`
        (`Servo.step` with L̂ at the current image). A feature that sums both in one pass
        (PCA-VS: one read of its basis) keeps L_s in the measurement; the others measure."""
        return self.measure(image, reference=reference)

    @abstractmethod
    def error(self, current: Measurement, desired: Measurement) -> np.ndarray:
        """e = s - s* (k,), wrapped where the feature is periodic."""

    @abstractmethod
    def interaction(self, measurement: Measurement, plane: Plane | None = None) -> np.ndarray:
        """L_s (k, 6) at `measurement` for the scene plane (A, B, C); None: default_plane."""


#: One term c · L(measurement, plane) of an interaction matrix L̂ = Σ c L: what `Servo`'s
#: interaction option ("current", "desired", "mean") means, handed to a dense feature.
Term = tuple[float, Measurement, "Plane | None"]


class DenseFeature(VisualFeature):
    """A feature with one value per pixel: the law asks it for the normal equations.
    `reweighted`: its H changes from step to step even with L̂ at the desired image (an
    M-estimator's weights), so the law must not keep H* (Servo asks every step)."""

    reweighted: bool = False

    @abstractmethod
    def normal_equations(
        self, current: Measurement, desired: Measurement, terms: Sequence[Term]
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """(H, g, ‖e‖) for L̂ = Σ c L(measurement, plane) over `terms`: H = L̂ᵀL̂ (6, 6),
        g = L̂ᵀ e (6,) with e = error(current, desired), and the norm of e."""


@dataclass(frozen=True)
class Cost:
    """A cost feature's cost at a current measurement: its `value`, its `gradient` (6,) in v
    (∂c/∂v, camera frame) and, when asked for, its `hessian` (6, 6) in v (else None)."""

    value: float
    gradient: np.ndarray
    hessian: np.ndarray | None


class CostFeature(VisualFeature):
    """A feature whose law minimises a scalar cost c(current, desired) rather than driving an
    error e to zero: `cost` gives c, ∇c and ∇²c in v. As a VisualFeature its s is the
    one-element c, `error` is c − c(desired, desired) (the cost above its value at the goal
    image, which an optimum under other lighting need not reach) and `interaction` the
    (1, 6) gradient; `Servo` uses `cost` itself."""

    @abstractmethod
    def cost(
        self, current: Measurement, desired: Measurement, plane: Plane | None = None, *, hessian: bool = True
    ) -> Cost:
        """c, ∇c at the current measurement for the scene plane (None: default_plane) and,
        with `hessian`, ∇²c there."""

    def error(self, current: Measurement, desired: Measurement) -> np.ndarray:
        at_goal = self.cost(desired, desired, hessian=False).value
        return np.array([self.cost(current, desired, hessian=False).value - at_goal])

    def interaction(self, measurement: Measurement, plane: Plane | None = None) -> np.ndarray:
        """∇c (1, 6) at `measurement` (whose desired measurement it was measured against)."""
        reference = getattr(measurement, "reference", None) or measurement
        return self.cost(measurement, reference, plane, hessian=False).gradient.reshape(1, 6)
