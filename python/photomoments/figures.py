"""Figures of runs, experiments and the convergence study, through matplotlib's object API
(`matplotlib.figure.Figure`): no pyplot state and no backend change, so importing this in a
notebook leaves its session alone. PNG files are written with Figure.savefig."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

if TYPE_CHECKING:
    from .experiments.study.config import StudyConfig
    from .sim.arm import Arm
    from .sim.arm_loop import ArmTrajectory
    from .sim.loop import Trajectory

VEL_LABELS = ("vx", "vy", "vz", "ωx", "ωy", "ωz")
COLOURS = {
    "converged": (0.2, 0.65, 0.3),
    "above-threshold": (0.6, 0.85, 0.55),
    "wrong-equilibrium": (0.95, 0.6, 0.1),
    "failed": (0.8, 0.15, 0.15),
    "error": (0.45, 0.45, 0.45),
}


def _outcome(tr: Trajectory) -> str:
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
    ax.set_title(f"{label}: {_outcome(tr)}" if label else _outcome(tr))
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


def experiment_figures(
    out: Path, title: str, trajs: Mapping[str, Trajectory], cdMo: np.ndarray, initial: np.ndarray, desired: np.ndarray
) -> list[str]:
    """errors.png, velocities.png, trajectory.png and images.png of an experiment in `out`."""
    files = []
    n = len(trajs)
    for name, plot in (("errors.png", plot_errors), ("velocities.png", plot_velocities)):
        fig = Figure(figsize=(5 * n, 3.6))
        for ax, (label, tr) in zip(fig.subplots(1, n, squeeze=False)[0], trajs.items(), strict=True):
            plot(ax, tr, label)
        if name == "errors.png":
            fig.suptitle(title)
        fig.tight_layout()
        files.append(_save(fig, out / name))
    # Every camera path, and a close-up around the start and the goal (a diverging run
    # would hide the others).
    centres = {label: camera_centres(tr) for label, tr in trajs.items()}
    goal = np.linalg.inv(cdMo)[:3, 3]
    start = next(iter(centres.values()))[0]
    mid, half = (start + goal) / 2, max(1.5 * float(np.linalg.norm(start - goal)), 0.02)
    fig = Figure(figsize=(11, 5))
    for k, sub in enumerate(("camera path (object frame)", f"close-up: ±{half * 100:.3g} cm about start and goal")):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        plot_paths(ax, centres, goal, box=(mid, half) if k else None)
        ax.set_title(sub, fontsize=10)
        if k == 0:
            ax.legend(fontsize=8)
    fig.tight_layout()
    files.append(_save(fig, out / "trajectory.png"))
    fig = Figure(figsize=(13, 3.4))
    diff = np.abs(initial - desired)
    titles = ("initial", "desired", "|initial - desired| (own scale)")
    for ax, img, sub in zip(fig.subplots(1, 3), (initial, desired, diff), titles, strict=True):
        top = float(img.max()) if img is diff else float(desired.max())
        ax.imshow(img, cmap="gray", vmin=0, vmax=max(top, 1e-9))
        ax.set_title(sub)
        ax.axis("off")
    fig.tight_layout()
    files.append(_save(fig, out / "images.png"))
    return [Path(f).name for f in files]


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
        row[0].set_title(f"{label}: {_outcome(tr)}", fontsize=10)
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


def joints_png(out: Path, title: str, trajs: Mapping[str, ArmTrajectory], arm: Arm) -> str:
    """joints.png (joints_figure) in `out`; its file name."""
    return Path(_save(joints_figure(trajs, arm, title), out / "joints.png")).name


def random_starts_map(path: Path, rows: Sequence[Mapping[str, Any]], cfg: StudyConfig) -> str:
    """The outcomes of random starts: one panel per method, each start at its (x, y) offset,
    coloured by outcome."""
    methods = [m for m in cfg.methods if any(r["method"] == m for r in rows)]
    fig = Figure(figsize=(3.4 * max(1, len(methods)), 3.4))
    axes = fig.subplots(1, max(1, len(methods)), squeeze=False)[0]
    lim = 1.1 * cfg.max_offset_m * 100
    for ax, m in zip(axes, methods, strict=False):
        here = [r for r in rows if r["method"] == m]
        for r in here:
            ax.scatter(100 * r["x"], 100 * r["y"], s=30, color=COLOURS[r["outcome"]], edgecolors="k", linewidths=0.3)
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_title(f"{m}: {sum(r['converged'] for r in here)}/{len(here)}", fontsize=9)
        ax.set_xlabel("start x offset (cm)")
        ax.set_ylabel("start y offset (cm)")
    handles = [Rectangle((0, 0), 1, 1, color=c) for c in COLOURS.values()]
    fig.legend(handles, list(COLOURS), loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(f"{len(rows) // max(1, len(methods))} random starts (seed {cfg.seed}), {cfg.dof} dof", fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 0.93))
    return _save(fig, Path(path))


def convergence_map(path: Path, rows: Sequence[Mapping[str, Any]], cfg: StudyConfig) -> str:
    """The study's outcomes on its start grid, one panel per method and start depth (random
    starts: random_starts_map)."""
    if cfg.starts == "random":
        return random_starts_map(path, rows, cfg)
    methods = [m for m in cfg.methods if any(r["method"] == m for r in rows)]
    depths = list(cfg.depths)
    xs = np.linspace(-cfg.span, cfg.span, cfg.grid) if cfg.grid > 1 else np.array([0.0])
    fig = Figure(figsize=(3.2 * len(depths), 3.0 * max(1, len(methods))))
    axes = fig.subplots(max(1, len(methods)), len(depths), squeeze=False)
    half = (xs[1] - xs[0]) / 2 if len(xs) > 1 else 0.05
    for i, m in enumerate(methods):
        for j, z in enumerate(depths):
            ax = axes[i][j]
            img = np.ones((len(xs), len(xs), 3))
            here = [r for r in rows if r["method"] == m and abs(r["depth"] - z) < 1e-9]
            for r in here:
                img[int(np.argmin(np.abs(xs - r["y"]))), int(np.argmin(np.abs(xs - r["x"])))] = COLOURS[r["outcome"]]
            ax.imshow(img, origin="lower", extent=(xs[0] - half, xs[-1] + half, xs[0] - half, xs[-1] + half))
            ax.set_title(f"{m}, start depth {z:g} m: {sum(r['converged'] for r in here)}/{len(here)}", fontsize=9)
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
    handles = [Rectangle((0, 0), 1, 1, color=c) for c in COLOURS.values()]
    fig.legend(handles, list(COLOURS), loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(
        f"convergence from {cfg.rotation_deg:g} deg about the optical axis, desired at {cfg.desired_depth:g} m"
    )
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    return _save(fig, Path(path))


def _save(fig: Figure, path: Path) -> str:
    """Write the PNG atomically: a temporary file beside it, then a rename, so that a kill
    leaves the old figure or the new one, never half of one."""
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)
    return str(path)
