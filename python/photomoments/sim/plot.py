"""Figures of one simulated run (Trajectory.plot, ArmTrajectory.plot_joints) and the axes
they are made of, through matplotlib's object API (`matplotlib.figure.Figure`): no pyplot
state and no backend change, so a notebook's session is left alone."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

if TYPE_CHECKING:
    from .arm import Arm
    from .arm_loop import ArmTrajectory
    from .loop import Trajectory

VEL_LABELS = ("vx", "vy", "vz", "ωx", "ωy", "ωz")


def outcome(tr: Trajectory) -> str:
    status = tr.statuses[-1] if tr.statuses else ""
    return "converged" if tr.converged else "not converged" if status == "ok" else str(status)


def plot_errors(ax: Axes, tr: Trajectory, label: str = "") -> None:
    """The feature errors s - s* and ‖e‖ (log scale, dashed) against the iteration."""
    it = np.arange(len(tr.error_norms))
    if tr.errors.shape[1] > 1:
        names = tr.feature_names if len(tr.feature_names) == tr.errors.shape[1] else ()
        for k in range(tr.errors.shape[1]):
            ax.plot(it, tr.errors[:, k], lw=1, label=names[k] if names else None)
        if names:
            ax.legend(fontsize=7, ncol=2, loc="lower right")
        ax.set_ylabel("s - s*")
        ax2 = ax.twinx()
        ax2.semilogy(it, np.maximum(tr.error_norms, 1e-16), "k--", lw=1)
        ax2.set_ylabel("‖e‖ (dashed)")
    else:
        ax.semilogy(it, np.maximum(tr.error_norms, 1e-16), "k")
        ax.set_ylabel("‖I - I*‖")
    ax.set_title(f"{label}: {outcome(tr)}" if label else outcome(tr))
    ax.set_xlabel("iteration")


def plot_velocities(ax: Axes, tr: Trajectory, label: str = "") -> None:
    """The six velocity components against the iteration."""
    for k in range(6):
        ax.plot(tr.velocities[:, k], lw=1, label=VEL_LABELS[k])
    ax.set_title(f"{label}: camera velocity" if label else "camera velocity")
    ax.set_xlabel("iteration")
    ax.set_ylabel("m/s, rad/s")
    ax.legend(fontsize=7, ncol=2)


def camera_centres(tr: Trajectory) -> np.ndarray:
    """The camera centre in the object (scene) frame at every pose, (N+1, 3)."""
    return np.array([np.linalg.inv(p)[:3, 3] for p in tr.poses])


def plot_paths(
    ax: Any, centres: Mapping[str, np.ndarray], goal: np.ndarray, box: tuple[np.ndarray, float] | None = None
) -> None:
    """Camera paths on a 3-D axes; `box` = (centre, half width) clips to a close-up."""
    start = next(iter(centres.values()))[0]
    for label, c in centres.items():
        if box is not None:  # points outside the box become gaps in the line
            c = np.where((np.abs(c - box[0]) <= box[1]).all(axis=1, keepdims=True), c, np.nan)
        ax.plot(c[:, 0], c[:, 1], c[:, 2], label=label)
    ax.scatter(*start, marker="o", s=25, c="k", label="start")
    ax.scatter(*goal, marker="*", s=120, c="k", label="desired")
    if box is not None:
        mid, half = box
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.invert_zaxis()


def trajectory_figure(tr: Trajectory, title: str = "") -> Figure:
    """One run in one figure: errors, velocities and the camera path (object frame)."""
    fig = Figure(figsize=(15, 4.2))
    plot_errors(fig.add_subplot(1, 3, 1), tr)
    plot_velocities(fig.add_subplot(1, 3, 2), tr)
    ax = fig.add_subplot(1, 3, 3, projection="3d")
    plot_paths(ax, {"camera": camera_centres(tr)}, camera_centres(tr)[-1])
    ax.set_title("camera path (object frame); * = last pose", fontsize=10)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def joints_figure(trajs: Mapping[str, ArmTrajectory], arm: Arm, title: str = "") -> Figure:
    """One row per run on the arm: the joints q - q(0), their velocities against the speed
    limit, each joint's margin to its nearer limit, and the smallest singular value of the
    camera Jacobian against the singular threshold, all against the iteration (degrees)."""
    fig = Figure(figsize=(17, 3.4 * len(trajs)))
    axes = fig.subplots(len(trajs), 4, squeeze=False)
    names = [f"q{j + 1}" for j in range(6)]
    for row, (label, tr) in zip(axes, trajs.items(), strict=True):
        q = np.degrees(tr.joints)
        margins = np.degrees(np.array([arm.margins(x) for x in tr.joints]))
        for j in range(6):
            row[0].plot(q[:, j] - q[0, j], lw=1, label=names[j])
            row[1].plot(np.degrees(tr.joint_velocities[:, j]), lw=1, label=names[j])
            row[2].plot(margins[:, j], lw=1, label=names[j])
        row[0].set_title(f"{label}: {outcome(tr)}", fontsize=10)
        row[0].set_ylabel("q - q(0) (deg)")
        speed = np.degrees(arm.qd_max.min())
        row[1].set_title(f"joint velocity; limit {speed:.3g} deg/s, reached in {tr.velocity_limited_steps} steps")
        row[1].set_ylabel("deg/s")
        row[2].set_title("distance to the nearer joint limit", fontsize=10)
        row[2].set_ylabel("deg")
        row[2].set_ylim(bottom=0)
        row[3].semilogy(tr.jacobian_sv_min, "k", lw=1, label="σ_min(cJ)")
        row[3].axhline(arm.singular_below, color="r", ls="--", lw=1, label="singular below")
        row[3].set_title("smallest singular value of the camera Jacobian", fontsize=10)
        for ax in row:
            ax.set_xlabel("iteration")
            ax.title.set_fontsize(10)
        row[0].legend(fontsize=7, ncol=3)
        row[3].legend(fontsize=7)
    fig.suptitle(f"{title}, on the {arm.name}" if title else arm.name)
    fig.tight_layout()
    return fig
