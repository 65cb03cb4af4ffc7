"""`photomoments bench`: many benchmark runs on the study's machinery (its local pool and Dask
back-ends, rows written as they finish, atomic files, resume, a row for a run that raises),
and the tables the statistics make of them.

    run_bench(BenchConfig(protocols=("random-6dof",), scenes=("texture",), methods=("wpm",),
                          perturbations=("none",), starts=8), "out/")

writes config.json, rows.jsonl, rows.csv, then summary.json (`cells`: per protocol, scene,
method and perturbation, with the 95 % Wilson interval; `pooled`: over scenes, with the
bootstrap interval; `paired`: McNemar, Holm-corrected), leaderboard.md and three figures
(figures.py: rate_by_method.png, rate_by_distance.png, rate_by_scene.png).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from ..methods import canonical
from ..output import atomic_write_text, output_dir
from ..study.execute import batches, execute_with, flat
from ..study.report import RowWriter, read_rows
from .perturb import Perturbation
from .protocols import protocol
from .run import BenchRow, bench_run, bench_runs, scene_of
from .scenes import bench_scene
from .summary import paired_comparisons, pooled_summary, summarize

#: One run: protocol, scene, method, perturbation, start index, the starts' count, the seed.
BenchTask = tuple[str, str, str, str, int, int, int]
ROW_FIELDS: tuple[str, ...] = tuple(BenchRow.__annotations__)
#: Runs of one cell a task by default (`photomoments bench --batch`): PCA-VS's runs then share
#: each read of the basis (8 methods x 8 starts, 2 workers: batches of 1 took 1.22-1.26x as
#: long, the same rows; docs/benchmarks.md).
BATCH = 4
CELL = ("protocol", "scene", "method", "perturbation")


@dataclass(frozen=True)
class BenchConfig:
    """What a benchmark runs: every protocol x scene x method x perturbation, `starts` seeded
    starts each (drawn by the protocol from `seed`)."""

    protocols: tuple[str, ...] = ("random-6dof",)
    scenes: tuple[str, ...] = ("texture",)
    methods: tuple[str, ...] = ("wpm",)
    perturbations: tuple[str, ...] = ("none",)
    starts: int = 20
    seed: int = 0

    def __post_init__(self) -> None:
        for name, values in (("protocols", self.protocols), ("scenes", self.scenes)):
            if not values:
                raise ValueError(f"{name} must name at least one")
        object.__setattr__(self, "protocols", tuple(protocol(p).name for p in self.protocols))
        object.__setattr__(self, "scenes", tuple(bench_scene(s).name for s in self.scenes))
        object.__setattr__(self, "methods", tuple(canonical(m) for m in self.methods))
        object.__setattr__(self, "perturbations", tuple(str(Perturbation.parse(p)) for p in self.perturbations))
        for name in ("methods", "perturbations"):
            values = getattr(self, name)
            if not values or len(set(values)) != len(values):
                raise ValueError(f"{name} must name at least one, each once, got {list(values)}")
        if self.starts < 1:
            raise ValueError(f"starts must be at least 1, got {self.starts}")

    def tasks(self) -> list[BenchTask]:
        """Every run, in a fixed order (v-d's once, on its table: run.scene_of)."""
        return [
            (p, s, m, q, i, self.starts, self.seed)
            for p in self.protocols
            for s in dict.fromkeys(scene_of(p, s) for s in self.scenes)
            for m in self.methods
            for q in self.perturbations
            for i in range(self.starts)
        ]


def bench_task(task: BenchTask) -> BenchRow:
    """One task's row; a run that raises gives a row with status "error: ..." and the
    benchmark goes on (an interrupt still stops it)."""
    p, s, m, q, i, count, seed = task
    try:
        return bench_run(p, s, m, q, i, count=count, seed=seed)
    except Exception as e:
        return error_row(task, e)


def bench_batch(tasks: list[BenchTask]) -> list[BenchRow]:
    """The rows of tasks of one cell, the runs stepping together (run.bench_runs: the same
    rows but for `seconds`); a run that raises gives its error row, as in bench_task."""
    p, s, m, q, _, count, seed = tasks[0]
    try:
        got = bench_runs(p, s, m, q, [t[4] for t in tasks], count=count, seed=seed)
    except Exception as e:
        got = [e] * len(tasks)
    return [error_row(t, r) if isinstance(r, Exception) else r for t, r in zip(tasks, got, strict=True)]


def error_row(task: BenchTask, e: BaseException) -> BenchRow:
    """The row of a task whose run raised: status "error: ..." (summaries leave it out)."""
    p, s, m, q, i, _, _ = task
    return BenchRow(
        protocol=p,
        scene=s,
        method=m,
        perturbation=q,
        start=i,
        label="",
        start_translation_m=float("nan"),
        start_rotation_deg=float("nan"),
        converged=False,
        status=f"error: {type(e).__name__}: {e}"[:300],
        iterations=0,
        translation_error_m=None,
        rotation_error_deg=None,
        final_ssd=None,
        seconds=0.0,
    )


def _key(row: BenchRow | BenchTask) -> tuple[Any, ...]:
    if isinstance(row, tuple):
        return row[:5]
    return (row["protocol"], row["scene"], row["method"], row["perturbation"], row["start"])


def run_bench(
    cfg: BenchConfig,
    out: Path | str,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    batch: int = BATCH,
) -> dict[str, Any]:
    """Run `cfg` into `out` (or only its missing runs, `resume`: a ValueError if the saved
    config differs); returns summary.json's content. `batch`: runs of one cell a task,
    stepping together on every core of the process that runs them (bench_batch)."""
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        raise ValueError(f"batch must be a whole number of runs, at least 1, got {batch!r}")
    folder = output_dir(out)
    saved = asdict(cfg)
    tasks, done = cfg.tasks(), list[BenchRow]()
    if resume:
        path = folder / "config.json"
        if not path.is_file():
            raise ValueError(f"nothing to resume in {folder}: no config.json")
        before = {k: tuple(v) if isinstance(v, list) else v for k, v in json.loads(path.read_text()).items()}
        if before != {k: tuple(v) if isinstance(v, list) else v for k, v in saved.items()}:
            raise ValueError(f"the benchmark in {folder} was run with another configuration: {before}")
        keys = {_key(t) for t in tasks}
        done = [r for r in read_rows(folder) if _key(r) in keys]  # type: ignore[arg-type, misc]
        have = {_key(r) for r in done}
        tasks = [t for t in tasks if _key(t) not in have]
    else:
        atomic_write_text(folder / "config.json", json.dumps(saved, indent=2))
    with RowWriter(folder, done, ROW_FIELDS) as writer:
        if batch == 1:
            rows_in = execute_with(bench_task, tasks, workers=workers, scheduler=scheduler)
        else:
            chunks = batches(tasks, batch, key=lambda t: t[:4])
            rows_in = flat(execute_with(bench_batch, chunks, workers=workers, scheduler=scheduler))
        for row in rows_in:
            writer.write(row)
    rows = [dict(r) for r in writer.rows if not str(r["status"]).startswith("error")]
    summary: dict[str, Any] = {
        "cells": summarize(rows, CELL),
        "pooled": pooled_summary(rows) if len(cfg.scenes) > 1 else [],
        "paired": paired_comparisons(rows) if len(cfg.methods) > 1 else [],
        "errors": sum(1 for r in writer.rows if str(r["status"]).startswith("error")),
    }
    atomic_write_text(folder / "summary.json", json.dumps(summary, indent=2))
    atomic_write_text(folder / "leaderboard.md", leaderboard(summary))
    if rows:
        from .figures import rate_by_distance, rate_by_method, rate_by_scene

        rate_by_method(folder / "rate_by_method.png", rows)
        rate_by_distance(folder / "rate_by_distance.png", rows)
        rate_by_scene(folder / "rate_by_scene.png", rows)
    return summary


def leaderboard(summary: dict[str, Any]) -> str:
    """The methods ranked by rate in each (protocol, scene, perturbation), with intervals."""
    lines = ["# Leaderboard", ""]
    groups: dict[tuple[str, ...], list[dict[str, Any]]] = {}
    for c in summary["cells"]:
        cell = c["cell"]
        groups.setdefault((cell["protocol"], cell["scene"], cell["perturbation"]), []).append(c)
    for (p, s, q), cells in groups.items():
        lines += [
            f"## {p}, {s}, {q}",
            "",
            "| rank | method | converged | rate | 95 % interval |",
            "|---|---|---|---|---|",
        ]
        for i, c in enumerate(sorted(cells, key=lambda c: -c["rate"]), 1):
            lo, hi = c["ci95"]
            row = f"| {i} | `{c['cell']['method']}` | {c['converged']}/{c['runs']} | {100 * c['rate']:.1f} % |"
            lines.append(f"{row} {100 * lo:.1f}-{100 * hi:.1f} % |")
        lines.append("")
    if summary["errors"]:
        lines.append(f"{summary['errors']} runs raised (their rows say why); they are left out above.")
    return "\n".join(lines) + "\n"
