"""Where the study's runs execute: in this process, on a local process pool, or on a Dask
cluster. Each back-end yields the rows as the runs finish (in no particular order)."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable, Iterator

from .config import Start, StudyConfig
from .run import StudyRow, error_row, study_run

Task = tuple[StudyConfig, str, Start]


def run_task(task: Task) -> StudyRow:
    """One (config, method, start) task: its row; a run that raises gives a row with outcome
    "error" and the message, and the study goes on (an interrupt still stops it)."""
    cfg, method, start = task
    try:
        return study_run(cfg, method, start)
    except Exception as e:
        return error_row(method, start, e)


def execute(tasks: list[Task], *, workers: int | None = None, scheduler: str | None = None) -> Iterator[StudyRow]:
    """The rows of `tasks`: on the Dask scheduler at `scheduler` if given, else on `workers`
    local processes (default: every core; 1 runs in this process)."""
    if scheduler:
        yield from _on_dask(tasks, scheduler)
        return
    n = workers or os.cpu_count() or 1
    if n <= 1:
        yield from map(run_task, tasks)
        return
    yield from _on_pool(tasks, n)


def _on_pool(tasks: Iterable[Task], n: int) -> Iterator[StudyRow]:
    import multiprocessing as mp

    # fork on Linux: the workers inherit the imported package and start at once (the core
    # builds its own thread pool in a forked child: rust/pool.rs). macOS and Windows spawn.
    method = "fork" if sys.platform.startswith("linux") else "spawn"
    pool = mp.get_context(method).Pool(n, initializer=_one_thread_each)
    try:
        yield from pool.imap_unordered(run_task, tasks)
        pool.close()
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.join()


def _one_thread_each() -> None:
    """A worker renders on one thread: the pool already keeps every core busy (the core's
    thread pool reads this before its first use)."""
    os.environ["RAYON_NUM_THREADS"] = "1"


def _on_dask(tasks: list[Task], scheduler: str) -> Iterator[StudyRow]:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise ValueError("a Dask scheduler needs dask.distributed: pip install 'dask[distributed]'") from None
    try:
        client = Client(scheduler, timeout=10)
    except (OSError, TimeoutError) as e:
        raise ValueError(f"cannot reach the Dask scheduler at {scheduler}: {e}") from None
    try:
        # One render thread per task, as in the local pool: a worker's threads already share
        # its cores (takes effect in a worker whose core has not rendered yet).
        client.run(_one_thread_each)
        futures = client.map(run_task, tasks, pure=False)
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        client.close()
