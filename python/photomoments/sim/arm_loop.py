"""The closed loop on an eye-in-hand arm: `simulate`'s loop, each twist turned into joint
velocities (sim.arm) and the camera moved by the arm's forward kinematics."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .. import checks
from ..servo import Status
from .arm import Arm, _transform
from .loop import Law, Observer, Scene, Trajectory, close_loop, loop_arguments
from .sensor import Sensor

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def _empty() -> np.ndarray:
    return np.zeros((0, 6))


@dataclass
class ArmTrajectory(Trajectory):
    """A Trajectory on an arm, with the joints q at every pose (rad), and, for each step that
    commanded the arm, the mean joint velocity over it (rad/s), the factor the joint speed
    limits scaled q̇ by (1: not limited) and the smallest singular value of the camera
    Jacobian; `bMo` the object in the base frame, and `stop_reason`, why the arm stopped the
    run ("" if it did not). A run's last step (converged, or a status from the law) commands
    nothing, and an "arm-singular" step does not move."""

    joints: np.ndarray = field(default_factory=_empty)
    joint_velocities: np.ndarray = field(default_factory=_empty)
    joint_scales: np.ndarray = field(default_factory=lambda: np.zeros(0))
    jacobian_sv_min: np.ndarray = field(default_factory=lambda: np.zeros(0))
    bMo: np.ndarray = field(default_factory=lambda: np.eye(4))
    stop_reason: str = ""

    @property
    def velocity_limited_steps(self) -> int:
        """How many steps the joint speed limits slowed down."""
        return int(np.count_nonzero(self.joint_scales < 1.0))

    def plot_joints(self, arm: Arm, title: str = "") -> Figure:
        """The joints, their velocities, their margins to the limits and the smallest singular
        value of the camera Jacobian against the iteration (matplotlib Figure)."""
        from ..figures import joints_figure

        return joints_figure({"arm": self}, arm, title)


def simulate_arm(
    servo: Law,
    scene: Scene,
    arm: Arm,
    cMo_start: np.ndarray,
    cMo_desired: np.ndarray,
    iterations: int = 200,
    dt: float = 1.0,
    threshold: float = 1e-10,
    true_depth: bool = True,
    *,
    q0: np.ndarray | None = None,
    sensor: Sensor | None = None,
    velocity_limits: tuple[float, float] | None = None,
    observer: Observer | None = None,
    substeps: int = 1,
) -> ArmTrajectory:
    """`simulate` with the camera on `arm`: the arm starts at joints `q0` (default arm.q0) and
    the object is placed in its base frame where the camera sees it at `cMo_start`
    (bMo = bMc(q0) cMo_start). Each twist (scaled to `velocity_limits` first, if given) is
    held for dt by the arm (Arm.move, `substeps` Runge-Kutta steps): joint velocities
    q̇ = cJ⁻¹ v, scaled down as a whole to the joint speed limits (ArmTrajectory.joint_scales
    says where); the camera goes to bMc(q). A joint that would pass a limit stops on it and
    ends the run ("joint-limit"); a near-singular Jacobian ends it without moving
    ("arm-singular"). `observer` as simulate's."""
    if not isinstance(arm, Arm):
        raise TypeError(f"arm must be a sim.Arm (for example sim.viper850()), got {type(arm).__name__}")
    iterations, dt, threshold = loop_arguments(iterations, dt, threshold)
    substeps = checks.integer("substeps", substeps, minimum=1)
    q = arm.joints("q0", arm.q0 if q0 is None else q0)
    bMo = arm.fkine(q) @ _transform("cMo_start", cMo_start)
    joints, qds, scales, svs = [q], [], [], []
    reason = ""

    def advance(cMo: np.ndarray, v: np.ndarray) -> tuple[np.ndarray | None, np.ndarray, Status]:
        nonlocal reason
        m = arm.move(joints[-1], v, dt, substeps=substeps)
        qds.append(m.velocity)
        scales.append(m.scale)
        svs.append(m.sv_min)
        if m.status == Status.ARM_SINGULAR:
            reason = (
                f"the arm's Jacobian is near singular at iteration {len(qds)}: its smallest singular value "
                f"{m.sv_min:.4g} is below {arm.singular_below:g}"
            )
            return None, np.zeros(6), m.status
        joints.append(m.q)
        if m.joint is not None:
            side = "lower" if m.q[m.joint] <= arm.qlim[0, m.joint] else "upper"
            degrees = math.degrees(m.q[m.joint])
            reason = f"joint {m.joint + 1} reached its {side} limit ({degrees:.2f} deg) at iteration {len(qds)}"
        return np.linalg.inv(arm.fkine(m.q)) @ bMo, m.applied * np.asarray(v, dtype=np.float64), m.status

    fields = close_loop(
        servo,
        scene,
        cMo_start,
        cMo_desired,
        advance,
        iterations=iterations,
        threshold=threshold,
        true_depth=true_depth,
        sensor=sensor,
        velocity_limits=velocity_limits,
        observer=observer,
    )
    return ArmTrajectory(
        **fields,
        joints=np.array(joints),
        joint_velocities=np.array(qds).reshape(-1, 6),
        joint_scales=np.array(scales, dtype=np.float64),
        jacobian_sv_min=np.array(svs, dtype=np.float64),
        bMo=bMo,
        stop_reason=reason,
    )
