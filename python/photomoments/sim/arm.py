"""An eye-in-hand arm for the simulator: the camera on the flange of a 6-axis arm modelled with
Peter Corke's Robotics Toolbox for Python (the optional extra: pip install "photomoments[robot]").
The camera twist becomes joint velocities through the arm's Jacobian and the hand-eye
transform eMc (Arm.joint_velocity), held for a step as the robot's controller holds it
(Arm.move); joint limits, joint speed limits and singularities are enforced and reported.

    arm = sim.viper850()                     # ViSP's Adept Viper 850 with its camera's eMc
    traj = sim.simulate_arm(servo, scene, arm, cMo_start, cMo_desired, dt=0.04)
    traj.plot_joints(arm)

The model of the Viper 850 is ViSP's (modules/robot/src/real-robot/viper/vpViper.cpp and
vpViper850.cpp): its standard Denavit-Hartenberg table, its software joint limits, its
PTGrey Flea2 camera's eMc (without distortion), and the rest position of ViSP's simulated
Viper 850 (vpSimulatorViper850) as the start configuration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import checks
from ..step import Status
from .se3 import pose, skew
from .status import RunStatus, StopReason

_INSTALL = 'the arm simulator needs the Robotics Toolbox for Python: pip install "photomoments[robot]"'

#: vpViper850's Denavit-Hartenberg lengths (m); d6 includes the 0.1016 m of the tool changer.
VIPER850_DH = dict(a1=0.075, a2=0.365, a3=0.090, d1=0.335, d4=0.405, d6=0.080 + 0.1016)
#: vpViper850's software joint limits (degrees), lower and upper.
VIPER850_QLIM_DEG = ((-170.0, -190.0, -29.0, -190.0, -120.0, -360.0), (170.0, 45.0, 256.0, 190.0, 120.0, 360.0))
#: vpViper850's eMc for its PTGrey Flea2 camera without distortion: t (m), Rxyz (degrees).
VIPER850_EMC = ((-0.0456, -0.0013, 0.001), (0.15, 1.28, -90.8))
#: The rest position of ViSP's simulated Viper 850 (degrees): the camera looking down.
VIPER850_REST_DEG = (0.0, -90.0, 180.0, 0.0, 90.0, 0.0)
#: ViSP's joint speed limit (vpRobot::maxRotationVelocityDefault, rad/s), every joint.
VISP_JOINT_SPEED = 0.7


def toolbox() -> Any:
    """The roboticstoolbox module, or an ImportError saying how to install it."""
    try:
        import roboticstoolbox
    except ImportError as e:
        raise ImportError(_INSTALL) from e
    return roboticstoolbox


@dataclass(frozen=True)
class JointStep:
    """The joint velocity (rad/s) that moves the camera by a twist: `scale` < 1 when it was
    scaled down as a whole to the joint speed limits (the twist applied is `scale` times the
    one asked), `sv_min` the smallest singular value of the camera Jacobian, `status` "ok" or
    "arm-singular" (then the velocity is zero)."""

    velocity: np.ndarray
    scale: float
    sv_min: float
    status: RunStatus


@dataclass(frozen=True)
class ArmMove:
    """One step of the arm: the joints `q` after it, the mean joint velocity over it (rad/s),
    `scale` the factor the joint speed limits scaled q̇ by (the Runge-Kutta weighted mean of
    its four stages', the smallest over the substeps; 1: not limited),
    `applied` the fraction of the twist's motion made (below 1 if slowed or cut short),
    `sv_min` the smallest singular value of the camera Jacobian met, `status` "ok",
    "joint-limit" (then `joint` is the index of the joint on its limit) or "arm-singular"."""

    q: np.ndarray
    velocity: np.ndarray
    scale: float
    applied: float
    sv_min: float
    status: RunStatus
    joint: int | None = None


class Arm:
    """A 6-axis arm carrying the camera. `robot` is a Robotics Toolbox robot (its fkine and
    jacobe; its end-effector frame e is the flange), `eMc` the camera in that frame (4x4,
    default identity), `qlim` (2, 6) the joint limits in rad (default the robot's), `qd_max`
    the largest joint speed (rad/s, one number or six), `q0` the joint configuration a run
    starts from (default the model's nominal pose `qn` if it has one, else the middle of the
    limits; a singular q0 is refused), `singular_below` the smallest singular
    value of the camera Jacobian accepted (m/rad and rad/rad mixed; below it a step is
    "arm-singular"), `name` the model's, for figures and summaries."""

    def __init__(
        self,
        robot: Any,
        *,
        eMc: np.ndarray | None = None,
        qlim: np.ndarray | None = None,
        qd_max: float | np.ndarray = VISP_JOINT_SPEED,
        q0: np.ndarray | None = None,
        singular_below: float = 0.02,
        name: str = "",
    ) -> None:
        if not (hasattr(robot, "fkine") and hasattr(robot, "jacobe")) or getattr(robot, "n", None) != 6:
            kind = f"{type(robot).__name__} {getattr(robot, 'name', '')!r} with n = {getattr(robot, 'n', None)}"
            raise ValueError(f"robot must be a 6-axis Robotics Toolbox robot (fkine, jacobe, n = 6), got {kind}")
        self.robot = robot
        self.name = name or str(getattr(robot, "name", "arm"))
        self.eMc = _transform("eMc", np.eye(4) if eMc is None else eMc)
        self.qlim = _array("qlim", robot.qlim if qlim is None else qlim, (2, 6))
        if np.any(self.qlim[0] >= self.qlim[1]):
            raise ValueError(f"qlim: each lower limit must be below its upper limit, got {self.qlim.tolist()}")
        self.qd_max = np.broadcast_to(_array("qd_max", qd_max, None), (6,)).copy()
        if np.any(self.qd_max <= 0):
            raise ValueError(f"qd_max must be > 0 (rad/s), got {self.qd_max.tolist()}")
        self.singular_below = checks.real("singular_below", singular_below, non_negative=True)
        cMe = np.linalg.inv(self.eMc)
        R, t = cMe[:3, :3], cMe[:3, 3]
        self._cVe = np.block([[R, skew(t) @ R], [np.zeros((3, 3)), R]])
        if q0 is None:  # the toolbox's nominal pose if the model has one (qr, qz are singular)
            qn = getattr(robot, "qn", None)
            q0 = qn if qn is not None and np.shape(qn) == (6,) else self.qlim.mean(axis=0)
        self.q0 = self.joints("q0", q0)
        sv = float(np.linalg.svd(self.jacobian(self.q0), compute_uv=False)[-1])
        if not sv >= self.singular_below:
            raise ValueError(
                f"q0 = {_deg(self.q0)} deg is singular for this arm (smallest singular value of cJ {sv:.3g}, "
                f"below singular_below = {self.singular_below:g}): pass another q0"
            )

    def joints(self, name: str, q: object) -> np.ndarray:
        """`q` as six finite joint values within the limits, or a ValueError naming `name`."""
        q = _array(name, q, (6,))
        if np.any(q < self.qlim[0]) or np.any(q > self.qlim[1]):
            raise ValueError(f"{name} must be within the joint limits qlim, got {np.degrees(q).round(3).tolist()} deg")
        return q

    def fkine(self, q: np.ndarray) -> np.ndarray:
        """bMc: the camera in the arm's base frame (4x4) at joints q."""
        bMc: np.ndarray = np.asarray(self.robot.fkine(q).A, dtype=np.float64) @ self.eMc
        return bMc

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """cJ (6x6): the camera twist in the camera frame is cJ q̇ (cVe eJe)."""
        return self._cVe @ np.asarray(self.robot.jacobe(q), dtype=np.float64)

    def joint_velocity(self, q: np.ndarray, v: np.ndarray) -> JointStep:
        """The joint velocity q̇ = cJ⁻¹ v, scaled down as a whole (its direction kept) until no
        joint is faster than qd_max; zero and "arm-singular" where cJ is near singular."""
        return self._joint_velocity(self.joints("q", q), _array("v", v, (6,)))

    def _joint_velocity(self, q: np.ndarray, v: np.ndarray) -> JointStep:
        # Unchecked: the Runge-Kutta stages of move() may look a little past a limit.
        J = self.jacobian(q)
        sv_min = float(np.linalg.svd(J, compute_uv=False)[-1])
        if not sv_min >= self.singular_below:
            return JointStep(np.zeros(6), 1.0, sv_min, StopReason.ARM_SINGULAR)
        qd = np.linalg.solve(J, np.asarray(v, dtype=np.float64))
        peak = float(np.max(np.abs(qd) / self.qd_max))
        scale = 1.0 / peak if peak > 1.0 else 1.0
        return JointStep(qd * scale, scale, sv_min, Status.OK)

    def move(self, q: np.ndarray, v: np.ndarray, dt: float, *, substeps: int = 1) -> ArmMove:
        """The camera twist v held for dt, as a robot's Cartesian velocity controller holds it
        (the Viper 850's, and ViSP's simulated one): q̇ = joint_velocity(q, v) integrated by
        `substeps` Runge-Kutta steps of order 4. It stops on the first joint limit it would
        pass (its last step cut there), and does not move if any q̇ is "arm-singular"."""
        substeps = checks.integer("substeps", substeps, minimum=1)
        q, v, dt = self.joints("q", q), _array("v", v, (6,)), checks.real("dt", dt, positive=True)
        x, h = q.copy(), dt / substeps
        scale, applied, sv_min = 1.0, 0.0, math.inf
        for _ in range(substeps):
            stages: list[JointStep] = []
            for c in (0.0, 0.5, 0.5, 1.0):
                js = self._joint_velocity(x + c * h * stages[-1].velocity if stages else x, v)
                sv_min = min(sv_min, js.sv_min)
                if js.status != Status.OK:
                    return ArmMove(q.copy(), np.zeros(6), 1.0, 0.0, sv_min, js.status)
                stages.append(js)
            k1, k2, k3, k4 = stages
            x, fraction, joint = self._cut(x, h / 6 * (k1.velocity + 2 * k2.velocity + 2 * k3.velocity + k4.velocity))
            slowed = (k1.scale + 2 * k2.scale + 2 * k3.scale + k4.scale) / 6  # exactly 1 if not slowed
            scale, applied = min(scale, slowed), applied + fraction * slowed / substeps
            if joint is not None:
                return ArmMove(x, (x - q) / dt, scale, applied, sv_min, StopReason.JOINT_LIMIT, joint)
        return ArmMove(x, (x - q) / dt, scale, applied, sv_min, Status.OK)

    def _cut(self, x: np.ndarray, step: np.ndarray) -> tuple[np.ndarray, float, int | None]:
        """x + step, or, if that passes a limit, the part of it that brings the first joint to
        reach a limit onto it: the joints, the fraction of the step made, that joint (or None)."""
        x1 = x + step
        out = (x1 < self.qlim[0]) | (x1 > self.qlim[1])
        if not out.any():
            return x1, 1.0, None
        bound = np.where(step < 0, self.qlim[0], self.qlim[1])
        fractions = np.full(6, np.inf)
        fractions[out] = (bound[out] - x[out]) / step[out]
        j = int(np.argmin(fractions))
        fraction = min(max(float(fractions[j]), 0.0), 1.0)
        x1 = np.clip(x + fraction * step, self.qlim[0], self.qlim[1])
        x1[j] = bound[j]  # on the limit, not a rounding error past it
        return x1, fraction, j

    def margins(self, q: np.ndarray) -> np.ndarray:
        """Each joint's distance to its nearer limit (rad)."""
        m: np.ndarray = np.minimum(q - self.qlim[0], self.qlim[1] - q)
        return m

    def describe(self) -> dict[str, Any]:
        """The arm's settings, for a JSON summary (angles in degrees)."""
        return dict(
            model=self.name,
            q0_deg=_deg(self.q0),
            qlim_deg=[_deg(self.qlim[0]), _deg(self.qlim[1])],
            qd_max_deg_s=_deg(self.qd_max),
            eMc=np.round(self.eMc, 6).tolist(),
            singular_below=self.singular_below,
        )


def viper850(
    *,
    eMc: np.ndarray | None = None,
    qd_max: float | np.ndarray = VISP_JOINT_SPEED,
    q0: np.ndarray | None = None,
    singular_below: float = 0.02,
) -> Arm:
    """ViSP's Adept Viper 850 (vpViper850): its DH table (VIPER850_DH), software joint limits,
    the eMc of its PTGrey Flea2 camera, joint speeds limited to 0.7 rad/s as ViSP's simulator
    does, and its simulator's rest position (camera looking down) as q0 unless given."""
    rtb = toolbox()
    p = VIPER850_DH
    lo, hi = np.radians(VIPER850_QLIM_DEG)
    links = [
        rtb.RevoluteDH(d=p["d1"], a=p["a1"], alpha=-math.pi / 2),
        rtb.RevoluteDH(a=p["a2"]),
        rtb.RevoluteDH(a=p["a3"], alpha=-math.pi / 2, offset=-math.pi),
        rtb.RevoluteDH(d=p["d4"], alpha=math.pi / 2),
        rtb.RevoluteDH(alpha=-math.pi / 2),
        rtb.RevoluteDH(offset=-math.pi),
    ]
    for link, a, b in zip(links, lo, hi, strict=True):
        link.qlim = [a, b]
    tool = np.eye(4)
    tool[2, 3] = p["d6"]
    robot = rtb.DHRobot(links, tool=tool, name="Viper850", manufacturer="Adept")
    return Arm(
        robot,
        eMc=pose(*VIPER850_EMC) if eMc is None else eMc,
        qd_max=qd_max,
        q0=np.radians(VIPER850_REST_DEG) if q0 is None else q0,
        singular_below=singular_below,
        name="Adept Viper 850 (ViSP's vpViper850)",
    )


def _array(name: str, value: object, shape: tuple[int, ...] | None) -> np.ndarray:
    """`value` as a finite float array of `shape` (None: a number or six), or a ValueError."""
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numbers, got {value!r}") from None
    if (a.shape != shape) if shape is not None else a.shape not in ((), (6,)):
        want = "x".join(map(str, shape)) if shape else "one number or six"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name} must be finite, got {a.tolist()}")
    return a


def _transform(name: str, value: object) -> np.ndarray:
    """A 4x4 rigid transform, or a ValueError naming `name`."""
    T = _array(name, value, (4, 4))
    R = T[:3, :3]
    if np.abs(R.T @ R - np.eye(3)).max() > 1e-9 or np.linalg.det(R) < 0 or np.any(T[3] != (0, 0, 0, 1)):
        raise ValueError(f"{name} must be a rigid transform (a rotation and a translation, last row 0 0 0 1)")
    return T


def _deg(a: np.ndarray) -> list[float]:
    return [round(float(x), 6) for x in np.degrees(a)]
