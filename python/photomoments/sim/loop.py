"""The closed loop of a simulated robot camera: render, step the servo, move the camera."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np

from .. import checks
from ..camera import Camera
from ..features import VisualFeature
from ..servo import Status, Step
from .se3 import move, pose_error, saturate
from .sensor import Sensor

if TYPE_CHECKING:
    from matplotlib.figure import Figure


@dataclass
class Trajectory:
    """What `simulate` returns: per-iteration poses cMo (N+1, 4, 4), velocities (N, 6),
    feature errors (N, k) and their norms (N,), statuses (N,); whether it converged, the
    number of iterations, the final pose error (m, degrees) from the desired pose, and the
    names of the error's entries."""

    poses: np.ndarray
    velocities: np.ndarray
    errors: np.ndarray
    error_norms: np.ndarray
    statuses: list[Status] = field(default_factory=list)
    converged: bool = False
    iterations: int = 0
    final_translation_error: float = math.nan
    final_rotation_error_deg: float = math.nan
    feature_names: tuple[str, ...] = ()

    @property
    def status(self) -> Status | None:
        """The status of the last step (None for a run of no step)."""
        return self.statuses[-1] if self.statuses else None

    def plot(self, title: str = "") -> Figure:
        """A figure of the run: ‖e‖, the velocities and the camera path (matplotlib Figure)."""
        from ..figures import trajectory_figure

        return trajectory_figure(self, title=title)


class Law(Protocol):
    """What the loop needs of a control law: a Servo, a HybridServo, or your own."""

    camera: Camera

    @property
    def feature(self) -> VisualFeature: ...

    def step(self, image: np.ndarray, plane: tuple[float, float, float] | None = None) -> Step: ...


class Scene(Protocol):
    """What the loop needs of a scene: an image at a pose, and the plane (A, B, C) the law
    may take as its depth (ValueError when the camera cannot see the scene any more)."""

    def render(self, camera: Camera, cMo: np.ndarray, *, dtype: type = ...) -> np.ndarray: ...

    def plane(self, cMo: np.ndarray, camera: Camera | None = None) -> tuple[float, float, float]: ...


def simulate(
    servo: Law,
    scene: Scene,
    cMo_start: np.ndarray,
    cMo_desired: np.ndarray,
    iterations: int = 200,
    dt: float = 1.0,
    threshold: float = 1e-10,
    true_depth: bool = True,
    *,
    sensor: Sensor | None = None,
    velocity_limits: tuple[float, float] | None = None,
) -> Trajectory:
    """Close the loop: render (through `sensor`, frame k at iteration k, from 1), step the
    servo (with the scene's plane when `true_depth`), move the camera by the velocity for dt
    (s), scaled down as a whole to `velocity_limits` = (m/s, rad/s) if given (ViSP's simulated
    camera: sim.VISP_VELOCITY_LIMITS); stop when the error norm falls below `threshold`, the
    servo reports a status other than "ok", or the camera no longer sees the scene
    (status "left-scene"). `Trajectory.velocities` are the velocities applied."""
    iterations = checks.integer("iterations", iterations, minimum=0)
    dt = checks.real("dt", dt, positive=True)
    threshold = checks.real("threshold", threshold, non_negative=True)
    if velocity_limits is not None:
        vmax, wmax = (checks.real("velocity_limits", x, positive=True) for x in velocity_limits)
    cMo = np.array(cMo_start, dtype=np.float64)
    poses, vels, errs, norms = [cMo.copy()], [], [], []
    statuses: list[Status] = []
    converged = False
    for k in range(iterations):
        try:
            plane = scene.plane(cMo, servo.camera)
        except ValueError:  # the camera went behind the plane: nothing to servo on
            statuses.append(Status.LEFT_SCENE)
            break
        img = scene.render(servo.camera, cMo)
        if sensor is not None:
            img = sensor.capture(img, frame=k + 1)
        step = servo.step(img, plane=plane if true_depth else None)
        v = step.velocity if velocity_limits is None else saturate(step.velocity, vmax, wmax)
        statuses.append(step.status)
        errs.append(step.error)
        norms.append(step.error_norm)
        vels.append(v)
        if step.status != Status.OK:
            break
        if step.error_norm < threshold:
            converged = True
            break
        cMo = move(cMo, v, dt)
        poses.append(cMo.copy())
    t_err, r_err = pose_error(cMo, np.asarray(cMo_desired, dtype=np.float64))
    k = len(errs[0]) if errs else 0
    return Trajectory(
        poses=np.array(poses),
        velocities=np.array(vels).reshape(-1, 6),
        errors=np.array(errs).reshape(len(errs), k),
        error_norms=np.array(norms),
        statuses=statuses,
        converged=converged,
        iterations=len(norms),
        final_translation_error=t_err,
        final_rotation_error_deg=r_err,
        feature_names=tuple(servo.feature.names),
    )
