"""The figures of one of the paper's experiments: errors, velocities, camera paths, images
and (on the arm) joints, written as PNG files."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from ...sim.plot import camera_centres, joints_figure, plot_errors, plot_paths, plot_velocities
from ..output import save_png

if TYPE_CHECKING:
    from ...sim.arm import Arm
    from ...sim.arm_loop import ArmTrajectory
    from ...sim.loop import Trajectory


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
        files.append(save_png(fig, out / name))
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
    files.append(save_png(fig, out / "trajectory.png"))
    fig = Figure(figsize=(13, 3.4))
    diff = np.abs(initial - desired)
    titles = ("initial", "desired", "|initial - desired| (own scale)")
    for ax, img, sub in zip(fig.subplots(1, 3), (initial, desired, diff), titles, strict=True):
        top = float(img.max()) if img is diff else float(desired.max())
        ax.imshow(img, cmap="gray", vmin=0, vmax=max(top, 1e-9))
        ax.set_title(sub)
        ax.axis("off")
    fig.tight_layout()
    files.append(save_png(fig, out / "images.png"))
    return [Path(f).name for f in files]


def joints_png(out: Path, title: str, trajs: Mapping[str, ArmTrajectory], arm: Arm) -> str:
    """joints.png (joints_figure) in `out`; its file name."""
    return Path(save_png(joints_figure(trajs, arm, title), out / "joints.png")).name
