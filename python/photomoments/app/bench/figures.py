"""The benchmark's figures, from its rows: the rate of each method with its 95 % interval
(Wilson's on one scene, the bootstrap over scenes on several), one panel per perturbation
(pooled over the scenes and protocols of the run), and
the rate against the start's displacement (by the protocol's labels, in the order of their
median displacement), one line per method; and the rate per texture, a grid of scenes x
methods."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..output import save_png
from .stats import bootstrap_pooled_rate, wilson_interval

Row = Mapping[str, Any]


def _ordered(values: Sequence[str]) -> list[str]:
    return list(dict.fromkeys(values))


def rate_by_method(path: Path, rows: Sequence[Row]) -> str:
    """Bars of each method's rate, a panel per perturbation, with its 95 % interval: Wilson's
    on one scene, the bootstrap over scenes when the rows hold several (the starts are nested
    in the scenes: summary.py's `pooled`)."""
    perturbations = _ordered([r["perturbation"] for r in rows])
    methods = _ordered([r["method"] for r in rows])
    pooled = len({r["scene"] for r in rows}) > 1
    fig = Figure(figsize=(max(4.0, 1.1 * len(methods)) * len(perturbations), 3.4))
    axes = fig.subplots(1, len(perturbations), squeeze=False, sharey=True)[0]
    for ax, q in zip(axes, perturbations, strict=True):
        rates, lows, highs = [], [], []
        for m in methods:
            here = [r for r in rows if r["perturbation"] == q and r["method"] == m]
            k = sum(bool(r["converged"]) for r in here)
            rate = k / len(here) if here else 0.0
            if not here:
                lo, hi = 0.0, 0.0
            elif pooled:
                per_scene = [
                    (
                        sum(bool(r["converged"]) for r in here if r["scene"] == s),
                        sum(1 for r in here if r["scene"] == s),
                    )
                    for s in _ordered([r["scene"] for r in here])
                ]
                lo, hi = bootstrap_pooled_rate(per_scene)[1:] if len(per_scene) > 1 else wilson_interval(k, len(here))
            else:
                lo, hi = wilson_interval(k, len(here))
            rates.append(100 * rate)
            lows.append(100 * max(rate - lo, 0.0))
            highs.append(100 * max(hi - rate, 0.0))
        x = np.arange(len(methods))
        ax.bar(x, rates, color=(0.3, 0.5, 0.75), yerr=[lows, highs], capsize=3)
        ax.set_xticks(x, methods, rotation=30, ha="right", fontsize=8)
        ax.set_title(q, fontsize=9)
        ax.set_ylim(0, 100)
    axes[0].set_ylabel("converged (%), 95 % " + ("bootstrap over scenes" if pooled else "Wilson"), fontsize=8)
    fig.tight_layout()
    return save_png(fig, path)


def rate_by_distance(path: Path, rows: Sequence[Row]) -> str:
    """The rate against the start's displacement group (its label's first word), a line per
    method (a colour) and perturbation (a line style), groups in the order of their median
    displacement."""
    groups: dict[str, list[float]] = {}
    for r in rows:
        groups.setdefault(str(r["label"]).split(" ")[0], []).append(float(r["start_translation_m"]))
    order = sorted(groups, key=lambda g: float(np.median(groups[g])))
    fig = Figure(figsize=(5.5, 3.6))
    ax = fig.subplots()
    perturbations = _ordered([r["perturbation"] for r in rows])
    for i, m in enumerate(_ordered([r["method"] for r in rows])):
        for j, q in enumerate(perturbations):
            here = [r for r in rows if r["method"] == m and r["perturbation"] == q]
            ys = []
            for g in order:
                cell = [r for r in here if str(r["label"]).split(" ")[0] == g]
                ys.append(100 * sum(bool(r["converged"]) for r in cell) / len(cell) if cell else np.nan)
            label = m if q == "none" else f"{m}, {q}"
            dash = ("-", "--", ":", "-.")[j % 4]
            ax.plot(range(len(order)), ys, color=f"C{i % 10}", linestyle=dash, marker="o", label=label)
    ax.set_xticks(range(len(order)), order)
    ax.set_xlabel("start displacement (protocol's groups)")
    ax.set_ylabel("converged (%)")
    ax.set_ylim(-2, 102)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return save_png(fig, path)


def rate_by_scene(path: Path, rows: Sequence[Row]) -> str:
    """The rate per texture: a grid of scenes (rows) x methods (columns), each cell coloured by
    its rate and written "k/n", one panel per perturbation (pooled over the run's protocols)."""
    perturbations = _ordered([r["perturbation"] for r in rows])
    methods = _ordered([r["method"] for r in rows])
    scenes = _ordered([r["scene"] for r in rows])
    names = [s if not s.startswith("file:") else Path(s[5:].rpartition("@")[0]).name for s in scenes]
    width = 1.8 + max(2.4, 0.9 * len(methods))
    fig = Figure(figsize=(width * len(perturbations) + 1.0, 1.6 + 0.32 * len(scenes)), layout="constrained")
    axes = fig.subplots(1, len(perturbations), squeeze=False, sharey=True)[0]
    for ax, q in zip(axes, perturbations, strict=True):
        rate = np.full((len(scenes), len(methods)), np.nan)
        for i, s in enumerate(scenes):
            for j, m in enumerate(methods):
                here = [r for r in rows if r["perturbation"] == q and r["scene"] == s and r["method"] == m]
                if not here:
                    continue
                k = sum(bool(r["converged"]) for r in here)
                rate[i, j] = 100 * k / len(here)
                colour = "white" if rate[i, j] < 50 else "black"  # viridis: dark below, bright above
                ax.text(j, i, f"{k}/{len(here)}", ha="center", va="center", fontsize=6.5, color=colour)
        image = ax.imshow(rate, cmap="viridis", vmin=0, vmax=100, aspect="auto")
        ax.set_xticks(range(len(methods)), methods, rotation=30, ha="right", fontsize=8)
        ax.set_yticks(range(len(scenes)), names, fontsize=8)
        ax.set_title(q, fontsize=9)
    fig.colorbar(image, ax=list(axes), label="converged (%)", shrink=0.9)
    return save_png(fig, path)
