"""The closed loop of a simulated robot camera: render, step the law, move the camera. What
moves the camera is a `Platform`: the free camera (`FreeCamera`, the default) or an arm
(`sim.ArmPlatform`)."""

from __future__ import annotations

import math
from collections.abc import Generator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np

from .. import checks
from ..camera import Camera
from ..features import VisualFeature
from ..step import Status, Step
from .fused import Job, Measured, fused_step, measure
from .se3 import move, pose_error, saturate
from .sensor import Capture
from .status import RunStatus, StopReason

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
    statuses: list[RunStatus] = field(default_factory=list)
    converged: bool = False
    iterations: int = 0
    final_translation_error: float = math.nan
    final_rotation_error_deg: float = math.nan
    feature_names: tuple[str, ...] = ()

    @property
    def status(self) -> RunStatus | None:
        """The status of the last step (None for a run of no step)."""
        return self.statuses[-1] if self.statuses else None

    def plot(self, title: str = "") -> Figure:
        """A figure of the run: ‖e‖, the velocities and the camera path (matplotlib Figure)."""
        from .plot import trajectory_figure

        return trajectory_figure(self, title=title)


class Law(Protocol):
    """What the loop needs of a control law: a Servo, a HybridServo, or your own."""

    camera: Camera

    @property
    def feature(self) -> VisualFeature: ...

    def step(self, image: np.ndarray, plane: tuple[float, float, float] | None = None) -> Step: ...


class Observer(Protocol):
    """What `simulate` calls after each step, if given: the iteration (from 1), the image the
    law saw (through the sensor), the law's Step, the pose cMo the image was taken at and the
    velocity applied (after `velocity_limits`). The arrays are the loop's own: read them, copy
    what you keep. `app.record.Recording.run` gives one that writes a Rerun recording."""

    def __call__(
        self, iteration: int, image: np.ndarray, step: Step, cMo: np.ndarray, velocity: np.ndarray
    ) -> None: ...


class Scene(Protocol):
    """What the loop needs of a scene: an image at a pose, and the plane (A, B, C) the law
    may take as its depth (ValueError when the camera cannot see the scene any more)."""

    def render(self, camera: Camera, cMo: np.ndarray, *, dtype: type = ...) -> np.ndarray: ...

    def plane(self, cMo: np.ndarray, camera: Camera | None = None) -> tuple[float, float, float]: ...


@dataclass(frozen=True)
class Motion:
    """One step of a platform: the new pose cMo (None if the camera did not move), the twist
    applied, and "ok" or the reason the run stops there."""

    cMo: np.ndarray | None
    velocity: np.ndarray
    status: RunStatus = Status.OK


class PlatformRun(Protocol):
    """A platform during one run: it moves the camera, and adds its records to the run's."""

    def advance(self, cMo: np.ndarray, v: np.ndarray, dt: float) -> Motion: ...

    def trajectory(self, loop: Trajectory) -> Trajectory: ...


class Platform(Protocol):
    """What carries the camera: `begin` starts a run from the pose cMo_start."""

    def begin(self, cMo_start: np.ndarray) -> PlatformRun: ...


class FreeCamera:
    """A camera that moves exactly as told: c'Mo = exp(v dt)⁻¹ cMo (sim.move)."""

    def begin(self, cMo_start: np.ndarray) -> FreeCamera:
        return self

    def advance(self, cMo: np.ndarray, v: np.ndarray, dt: float) -> Motion:
        return Motion(move(cMo, v, dt), v)

    def trajectory(self, loop: Trajectory) -> Trajectory:
        return loop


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
    sensor: Capture | None = None,
    velocity_limits: tuple[float, float] | None = None,
    observer: Observer | None = None,
    platform: Platform | None = None,
    fused: bool = True,
) -> Trajectory:
    """Close the loop: render (through `sensor`, frame k at iteration k, from 1), step the
    servo (with the scene's plane when `true_depth`), move the camera by the velocity for dt
    (s), scaled down as a whole to `velocity_limits` = (m/s, rad/s) if given (ViSP's simulated
    camera: sim.VISP_VELOCITY_LIMITS); stop when the error norm falls below `threshold`, the
    servo reports a status other than "ok", the camera no longer sees the scene (status
    "left-scene") or the platform stops (`platform`: FreeCamera() by default, or
    sim.ArmPlatform, whose runs return an ArmTrajectory). `Trajectory.velocities` are the
    velocities applied, except at a step that ends the run by convergence or a status: that
    one is the law's, not applied (the camera stays). `observer`, if given, is called after
    every step, the last one too (see Observer). `fused`: where the law needs of each image only
    what the core sums as it renders it (moments; luminance with L at I*) and the scene is an
    exact plane (sim/fused.py), measure without making the image (the same bits), through the
    sensor's per-pixel operations where it draws no noise; not with an observer, which takes
    the images. False renders every image."""
    loop = run_loop(
        servo, scene, cMo_start, cMo_desired, iterations, dt, threshold, true_depth,
        sensor=sensor, velocity_limits=velocity_limits, observer=observer, platform=platform, fused=fused,
    )  # fmt: skip
    try:
        job = next(loop)
        while True:  # each fused step's job measured on this thread (sim/batch.py: many at once)
            job = loop.send(measure([job])[0])
    except StopIteration as done:
        trajectory: Trajectory = done.value
        return trajectory


#: A run of the loop as a generator: it yields the job of each fused step, takes back what the
#: core measured of it (fused.measure), and returns the Trajectory.
RunLoop = Generator[Job, Measured, Trajectory]


def run_loop(
    servo: Law,
    scene: Scene,
    cMo_start: np.ndarray,
    cMo_desired: np.ndarray,
    iterations: int = 200,
    dt: float = 1.0,
    threshold: float = 1e-10,
    true_depth: bool = True,
    *,
    sensor: Capture | None = None,
    velocity_limits: tuple[float, float] | None = None,
    observer: Observer | None = None,
    platform: Platform | None = None,
    fused: bool = True,
) -> RunLoop:
    """`simulate`'s loop (its arguments), as a generator (RunLoop): the arguments are checked
    at the first `next`."""
    iterations = checks.integer("iterations", iterations, minimum=0)
    dt = checks.real("dt", dt, positive=True)
    threshold = checks.real("threshold", threshold, non_negative=True)
    if velocity_limits is not None:
        vmax, wmax = (checks.real("velocity_limits", x, positive=True) for x in velocity_limits)
    if observer is not None and not callable(observer):
        raise TypeError(f"observer must be callable (see sim.Observer), got {type(observer).__name__}")
    if not isinstance(fused, bool):
        raise TypeError(f"fused must be True or False, got {fused!r}")
    fast = fused_step(servo, scene) if fused and observer is None else None
    ops_of = getattr(sensor, "pixel_ops", None) if sensor is not None else None
    if sensor is not None and not callable(ops_of):
        fast = None  # a capture that cannot say what it does to each pixel
    run = (FreeCamera() if platform is None else platform).begin(cMo_start)
    cMo = np.array(cMo_start, dtype=np.float64)
    poses, vels, errs, norms = [cMo.copy()], [], [], []
    statuses: list[RunStatus] = []
    converged = False
    for k in range(iterations):
        try:
            plane = scene.plane(cMo, servo.camera)
        except ValueError:  # the camera went behind the plane: nothing to servo on
            statuses.append(StopReason.LEFT_SCENE)
            break
        ops = None if ops_of is None or fast is None else ops_of(k + 1, servo.camera.shape)
        if fast is not None and (ops_of is None or ops is not None):  # ops None: it draws noise
            law_plane = plane if true_depth else None
            measured = yield fast.request(cMo, law_plane, ops)
            step = fast.finish(measured, law_plane)
        else:
            img = scene.render(servo.camera, cMo)
            if sensor is not None:
                img = sensor.capture(img, frame=k + 1)
            step = servo.step(img, plane=plane if true_depth else None)
        v = step.velocity if velocity_limits is None else saturate(step.velocity, vmax, wmax)
        errs.append(step.error)
        norms.append(step.error_norm)
        if step.status != Status.OK or step.error_norm < threshold:
            statuses.append(step.status)
            vels.append(v)
            converged = step.status == Status.OK
            if observer is not None:
                observer(k + 1, img, step, cMo, v)
            break
        motion = run.advance(cMo, v, dt)
        if observer is not None:  # the pose the image was taken at, the twist the robot applied
            observer(k + 1, img, step, cMo, motion.velocity)
        statuses.append(motion.status)
        vels.append(motion.velocity)
        if motion.cMo is not None:
            cMo = motion.cMo
            poses.append(cMo.copy())
        if motion.status != Status.OK:
            break
    t_err, r_err = pose_error(cMo, np.asarray(cMo_desired, dtype=np.float64))
    n = len(errs[0]) if errs else 0
    loop = Trajectory(
        poses=np.array(poses),
        velocities=np.array(vels).reshape(-1, 6),
        errors=np.array(errs).reshape(len(errs), n),
        error_norms=np.array(norms),
        statuses=statuses,
        converged=converged,
        iterations=len(norms),
        final_translation_error=t_err,
        final_rotation_error_deg=r_err,
        feature_names=tuple(servo.feature.names),
    )
    return run.trajectory(loop)
