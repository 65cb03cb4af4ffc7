"""The study's figure: each start coloured by its outcome, one panel per method (and start
depth, on V-C's grid)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from ..output import save_png

if TYPE_CHECKING:
    from .config import StudyConfig

COLOURS = {
    "converged": (0.2, 0.65, 0.3),
    "above-threshold": (0.6, 0.85, 0.55),
    "wrong-equilibrium": (0.95, 0.6, 0.1),
    "failed": (0.8, 0.15, 0.15),
    "error": (0.45, 0.45, 0.45),
}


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
    return save_png(fig, Path(path))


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
    return save_png(fig, Path(path))
