"""docs/near_goal.png from the `near-*` runs in this folder: every method near the goal (18
starts within 2 cm and 3°, the photograph, 4 dof, exact sensor) under each perturbation;
each cell: starts within 1 mm and 1°, and the median final distance to the pose.
python docs/bench-runs/issue20/near_figure.py"""

from __future__ import annotations

import gzip
import json
import math
from pathlib import Path
from statistics import median

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

HERE = Path(__file__).parent
RUNS = (
    ("near-clean", "none"),
    ("near-g1.5-o-0.1", "gain 1.5,\noffset −0.1"),
    ("near-lights1", "moving lights\n(strength 1)"),
    ("near-occ0.05", "5 % patch"),
    ("near-occ0.2", "20 % patch"),
)
METHODS = (
    ("wpm", "WPM"),
    ("wpm:photometric=affine", "WPM, affine"),
    ("hybrid:robust=tukey,hand_back=residual", "robust hybrid"),
    ("luminance", "luminance"),
    ("luminance:photometric=affine", "ZN-SSD"),
    ("luminance:photometric=affine,field=2", "ZN, field=2"),
    ("luminance:photometric=affine,field=4", "ZN, field=4"),
    ("luminance:robust=tukey", "luminance, Tukey"),
    ("mi", "mutual information"),
)


def cell(run: str, method: str) -> tuple[int, int, float] | None:
    """(converged, starts, median final translation error in m) or None if not run; a
    method run later on the same starts is in near-f4-* (field=4)."""
    rs = []
    for folder in (run, run.replace("near-", "near-f4-")):
        if (HERE / folder).is_dir():
            with gzip.open(HERE / folder / "rows.jsonl.gz", "rt") as f:
                rs += [r for r in map(json.loads, f) if r["method"] == method]
    if not rs:
        return None
    errors = [math.inf if r["translation_error_m"] is None else r["translation_error_m"] for r in rs]
    return sum(r["converged"] for r in rs), len(rs), median(errors)


def main() -> None:
    grid = np.full((len(METHODS), len(RUNS)), np.nan)
    fig, ax = plt.subplots(figsize=(10, 5.6), constrained_layout=True)
    for i, (method, _) in enumerate(METHODS):
        for j, (run, _) in enumerate(RUNS):
            c = cell(run, method)
            if c is None:
                ax.text(j, i, "not run", ha="center", va="center", fontsize=8, color="0.4")
                continue
            k, n, err = c
            grid[i, j] = math.log10(max(min(err, 10.0), 1e-7))
            mm = f"{err * 1e3:.2g} mm" if err < 0.1 else ("left" if math.isinf(err) else f"{err:.2g} m")
            ax.text(j, i, f"{k}/{n}\n{mm}", ha="center", va="center", fontsize=8)
    image = ax.imshow(grid, cmap="RdYlGn_r", vmin=-7, vmax=0, aspect="auto")
    ax.set_xticks(range(len(RUNS)), [label for _, label in RUNS])
    ax.set_yticks(range(len(METHODS)), [label for _, label in METHODS])
    ax.set_title("Near the goal (18 starts within 2 cm, 3°; photograph, 4 dof, exact sensor):\n"
                 "starts ending within 1 mm and 1°, median final distance")  # fmt: skip
    fig.colorbar(image, ax=ax, label="log10 median final distance (m)")
    out = HERE.parents[1] / "near_goal.png"
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
