"""The V-C convergence study: many starts, every method, in parallel.

config    StudyConfig: what to run, validated (StudyConfigError names the option)
scene     what a run sees: the scene, the desired image, the current images' sensor
learnt    what a learnt method (pca) learns first, once per process
run       one run (study_run), its row (StudyRow) and its outcome (classify)
execute   where runs execute: this process, a process pool, a Dask cluster
report    rows written as they arrive, the summary (MethodSummary) and its table
figures   the convergence map
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..methods import parse_method
from ..output import atomic_write_text, output_dir
from .config import METHODS, Method, StudyConfig, StudyConfigError
from .execute import Task, execute
from .learnt import learn_pca
from .report import MethodSummary, RowWriter, format_rates, read_rows, study_summary
from .run import ROW_FIELDS, StudyRow, classify, record_start, study_run
from .scene import check_scene_fills_view, scene_of

Progress = Callable[[int, int], None]


def run_study(
    cfg: StudyConfig,
    out: Path | str,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
    resume: bool = False,
    recording: Path | str | None = None,
    recording_start: int = 0,
    batch: int = 1,
) -> dict[str, MethodSummary]:
    """Run the V-C protocol for every method in `cfg`, on `workers` local processes or the
    Dask cluster at `scheduler`; write config.json first (learning.json next when a method
    learns first: its seconds, apart from the runs'), rows.jsonl and rows.csv as runs
    finish, then summary.json, config.json (with the time) and convergence_map.png into
    `out`, each file atomically. `progress(done, total)` is called after each run. Returns
    the summary. A KeyboardInterrupt (or any exception, or a kill) keeps the rows already
    written; `resume=True` then runs only the missing starts of the study in `out` (a
    ValueError if its config.json differs from `cfg`), and ends with the summary an
    uninterrupted run gives; a resume may add methods (`cfg.methods` a superset of the
    saved ones: their runs are the missing ones). `recording`: an .rrd file to record one start into first, every
    method of it, in this process (record_start: start number `recording_start`). `batch`: runs
    of one method a task, stepping together on every core of the process that runs them
    (sim.simulate_many; the same rows: execute.py)."""
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        raise ValueError(f"batch must be a whole number of runs, at least 1, got {batch!r}")
    folder = output_dir(out)
    if cfg.surround:
        scene_of(cfg)  # still a clear error now for a bad texture
    else:
        check_scene_fills_view(cfg)
    tasks: list[Task] = [(cfg, m, s) for m in cfg.methods for s in cfg.start_poses()]
    done: list[StudyRow] = []
    if resume:
        if check_same_config(folder, cfg):  # methods added: the study is the larger one now
            atomic_write_text(folder / "config.json", json.dumps(cfg.as_dict(), indent=2))
        keys = {_key(m, s) for _, m, s in tasks}
        done = [r for r in read_rows(folder) if _row_key(r) in keys]
        have = {_row_key(r) for r in done}
        tasks = [t for t in tasks if _key(t[1], t[2]) not in have]
    else:
        atomic_write_text(folder / "config.json", json.dumps(cfg.as_dict(), indent=2))
    learning = {}
    for method in (m for m in cfg.methods if parse_method(m).name == "pca"):  # learnt once, timed apart
        _, seconds = learn_pca(cfg, method)
        views = parse_method(method).get("views", cfg.pca_views)
        learning[method] = {"views": views, "seconds": round(seconds, 1)}
    if learning:
        atomic_write_text(folder / "learning.json", json.dumps(learning, indent=2))
    if recording is not None:
        record_start(cfg, recording_start, recording)
    t0 = time.perf_counter()
    total = len(done) + len(tasks)
    with RowWriter(folder, done) as writer:
        for row in execute(tasks, workers=workers, scheduler=scheduler, batch=batch):
            writer.write(row)
            if progress is not None:
                progress(len(writer.rows), total)
    summary = study_summary(writer.rows)
    atomic_write_text(folder / "summary.json", json.dumps(summary, indent=2))
    config = cfg.as_dict()
    config["seconds"] = round(time.perf_counter() - t0, 1)
    atomic_write_text(folder / "config.json", json.dumps(config, indent=2))
    from .figures import convergence_map

    convergence_map(folder / "convergence_map.png", writer.rows, cfg)
    return summary


def _key(method: str, start: tuple[float, ...]) -> tuple[Any, ...]:
    return (method, *start)


def _row_key(row: StudyRow) -> tuple[Any, ...]:
    return (row["method"], row["x"], row["y"], row["depth"], row["rx"], row["ry"], row["rz"])


def check_same_config(folder: Path, cfg: StudyConfig) -> bool:
    """A ValueError naming the options in which the study in `folder` differs from `cfg`,
    but for methods that `cfg` adds; whether it adds some."""
    path = folder / "config.json"
    if not path.is_file():
        raise ValueError(f"nothing to resume in {folder}: no config.json (the study never started there)")
    saved = json.loads(path.read_text())
    saved.pop("seconds", None)
    now = cfg.as_dict()
    added = set(saved.get("methods", ())) < set(now["methods"])
    if added:
        saved["methods"] = now["methods"]
    diff = sorted(k for k in set(saved) | set(now) if saved.get(k) != now.get(k))
    if diff:
        shown = ", ".join(f"{k} = {saved.get(k)!r} there, {now.get(k)!r} now" for k in diff)
        raise ValueError(f"the study in {folder} was run with other options: {shown}")
    return added


__all__ = [
    "METHODS",
    "ROW_FIELDS",
    "Method",
    "MethodSummary",
    "StudyConfig",
    "StudyConfigError",
    "StudyRow",
    "classify",
    "format_rates",
    "record_start",
    "run_study",
    "study_run",
    "study_summary",
]
