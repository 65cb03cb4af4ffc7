"""Figures of the experiments and of the convergence study (matplotlib, Agg, PNG)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

VEL_LABELS = ["vx", "vy", "vz", "ωx", "ωy", "ωz"]


def experiment_figures(out: Path, setup, trajs: dict, cdMo, initial, desired) -> list[str]:
    files = []
    n = len(trajs)
    # Feature errors: one panel per method.
    fig, axes = plt.subplots(1, n, figsize=(5 * n, 3.6), squeeze=False)
    for ax, (label, tr) in zip(axes[0], trajs.items()):
        it = np.arange(len(tr.error_norms))
        if tr.errors.shape[1] > 1:
            for k in range(tr.errors.shape[1]):
                ax.plot(it, tr.errors[:, k], lw=1)
            ax.set_ylabel("s - s*")
            ax2 = ax.twinx()
            ax2.semilogy(it, np.maximum(tr.error_norms, 1e-16), "k--", lw=1)
            ax2.set_ylabel("‖e‖ (dashed)")
        else:
            ax.semilogy(it, np.maximum(tr.error_norms, 1e-16), "k")
            ax.set_ylabel("‖I - I*‖")
        status = tr.statuses[-1] if tr.statuses else ""
        ax.set_title(f"{label}: " + ("converged" if tr.converged else "not converged" if status == "ok" else status))
        ax.set_xlabel("iteration")
    fig.suptitle(setup.title)
    fig.tight_layout()
    files.append(_save(fig, out / "errors.png"))
    # Velocities.
    fig, axes = plt.subplots(1, n, figsize=(5 * n, 3.6), squeeze=False)
    for ax, (label, tr) in zip(axes[0], trajs.items()):
        for k in range(6):
            ax.plot(tr.velocities[:, k], lw=1, label=VEL_LABELS[k])
        ax.set_title(f"{label}: camera velocity")
        ax.set_xlabel("iteration")
        ax.set_ylabel("m/s, rad/s")
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    files.append(_save(fig, out / "velocities.png"))
    # 3-D trajectory of the camera centre, in the object (scene) frame: every path, and a
    # close-up around the start and the goal (a diverging run would hide the others).
    centres = {label: np.array([np.linalg.inv(p)[:3, 3] for p in tr.poses]) for label, tr in trajs.items()}
    goal = np.linalg.inv(cdMo)[:3, 3]
    start = next(iter(centres.values()))[0]
    mid, half = (start + goal) / 2, max(1.5 * float(np.linalg.norm(start - goal)), 0.02)
    fig = plt.figure(figsize=(11, 5))
    for k, title in enumerate(("camera path (object frame)", f"close-up: ±{half * 100:.3g} cm about start and goal")):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        for label, c in centres.items():
            if k == 1:  # points outside the box become gaps in the line
                c = np.where((np.abs(c - mid) <= half).all(axis=1, keepdims=True), c, np.nan)
            ax.plot(c[:, 0], c[:, 1], c[:, 2], label=label)
        ax.scatter(*start, marker="o", s=25, c="k", label="start")
        ax.scatter(*goal, marker="*", s=120, c="k", label="desired")
        if k == 1:
            ax.set_xlim(mid[0] - half, mid[0] + half)
            ax.set_ylim(mid[1] - half, mid[1] + half)
            ax.set_zlim(mid[2] - half, mid[2] + half)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
        ax.invert_zaxis()
        ax.set_title(title, fontsize=10)
        if k == 0:
            ax.legend(fontsize=8)
    fig.tight_layout()
    files.append(_save(fig, out / "trajectory.png"))
    # Images.
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.4))
    diff = np.abs(initial - desired)
    for ax, img, title in zip(axes, (initial, desired, diff), ("initial", "desired", "|initial - desired| (own scale)")):
        top = float(img.max()) if img is diff else float(desired.max())
        ax.imshow(img, cmap="gray", vmin=0, vmax=max(top, 1e-9))
        ax.set_title(title)
        ax.axis("off")
    fig.tight_layout()
    files.append(_save(fig, out / "images.png"))
    return [Path(f).name for f in files]


COLOURS = {"converged": (0.2, 0.65, 0.3), "above-threshold": (0.6, 0.85, 0.55),
           "wrong-equilibrium": (0.95, 0.6, 0.1), "failed": (0.8, 0.15, 0.15)}


def convergence_map(path: Path, rows, cfg) -> str:
    methods = [m for m in cfg.methods if any(r["method"] == m for r in rows)]
    depths = list(cfg.depths)
    xs = np.linspace(-cfg.span, cfg.span, cfg.grid) if cfg.grid > 1 else np.array([0.0])
    fig, axes = plt.subplots(len(methods), len(depths), figsize=(3.2 * len(depths), 3.0 * len(methods)), squeeze=False)
    for i, m in enumerate(methods):
        for j, z in enumerate(depths):
            ax = axes[i][j]
            img = np.ones((len(xs), len(xs), 3))
            for r in rows:
                if r["method"] == m and abs(r["depth"] - z) < 1e-9:
                    ix = int(np.argmin(np.abs(xs - r["x"])))
                    iy = int(np.argmin(np.abs(xs - r["y"])))
                    img[iy, ix] = COLOURS[r["outcome"]]
            half = (xs[1] - xs[0]) / 2 if len(xs) > 1 else 0.05
            ax.imshow(img, origin="lower", extent=(xs[0] - half, xs[-1] + half, xs[0] - half, xs[-1] + half))
            n = sum(1 for r in rows if r["method"] == m and abs(r["depth"] - z) < 1e-9)
            c = sum(1 for r in rows if r["method"] == m and abs(r["depth"] - z) < 1e-9 and r["converged"])
            ax.set_title(f"{m}, start depth {z:g} m: {c}/{n}", fontsize=9)
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in COLOURS.values()]
    fig.legend(handles, list(COLOURS), loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(f"convergence from {cfg.rotation_deg:g} deg about the optical axis, desired at {cfg.desired_depth:g} m")
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    return _save(fig, Path(path))


def _save(fig, path: Path) -> str:
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)
