"""The V-C convergence study: many starts, every method, in parallel.

config    StudyConfig: what to run, validated (StudyConfigError names the option)
scene     what a run sees: the scene, the desired image, the current images' sensor
run       one run (study_run) and its outcome (classify)
execute   where runs execute: this process, a process pool, a Dask cluster
report    rows written as they arrive, the summary and its table
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..runner import output_dir
from .config import METHODS, StudyConfig, StudyConfigError
from .execute import Task, execute
from .report import RowWriter, format_rates, study_summary
from .run import ROW_FIELDS, classify, study_run
from .scene import check_scene_fills_view, scene_of

Progress = Callable[[int, int], None]


def run_study(
    cfg: StudyConfig,
    out: Path | str,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
) -> dict[str, Any]:
    """Run the V-C protocol for every method in `cfg`, on `workers` local processes or the
    Dask cluster at `scheduler`; write rows.jsonl and rows.csv as runs finish, then
    summary.json, config.json and convergence_map.png into `out`. `progress(done, total)`
    is called after each run. Returns the summary. A KeyboardInterrupt (or any exception)
    keeps the rows already written and propagates."""
    folder = output_dir(out)
    if cfg.surround:
        scene_of(cfg)  # still a clear error now for a bad texture
    else:
        check_scene_fills_view(cfg)
    tasks: list[Task] = [(cfg, m, s) for m in cfg.methods for s in cfg.start_poses()]
    t0 = time.perf_counter()
    with RowWriter(folder) as writer:
        for row in execute(tasks, workers=workers, scheduler=scheduler):
            writer.write(row)
            if progress is not None:
                progress(len(writer.rows), len(tasks))
    summary = study_summary(writer.rows)
    (folder / "summary.json").write_text(json.dumps(summary, indent=2))
    config = cfg.as_dict()
    config["seconds"] = round(time.perf_counter() - t0, 1)
    (folder / "config.json").write_text(json.dumps(config, indent=2))
    from ...figures import convergence_map

    convergence_map(folder / "convergence_map.png", writer.rows, cfg)
    return summary


__all__ = [
    "METHODS",
    "ROW_FIELDS",
    "StudyConfig",
    "StudyConfigError",
    "classify",
    "format_rates",
    "run_study",
    "study_run",
    "study_summary",
]
