"""Where the study's runs execute: in this process, on a local process pool, or on a Dask
cluster. Each back-end yields the rows as the runs finish (in no particular order). With
`batch` > 1 a task is up to that many runs of one method that step together
(sim.simulate_many: the same rows), on every core of the process that runs it."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import TypeVar

from .config import Start, StudyConfig
from .run import StudyRow, error_row, study_run, study_runs

Task = tuple[StudyConfig, str, Start]
T = TypeVar("T")
R = TypeVar("R")
K = TypeVar("K")


def run_task(task: Task) -> StudyRow:
    """One (config, method, start) task: its row; a run that raises gives a row with outcome
    "error" and the message, and the study goes on (an interrupt still stops it)."""
    cfg, method, start = task
    try:
        return study_run(cfg, method, start)
    except Exception as e:
        return error_row(method, start, e)


def run_batch(tasks: list[Task]) -> list[StudyRow]:
    """The rows of tasks of one config and method, stepping together (study_runs); if the
    batch itself raises (its law cannot be built), every run's error row."""
    cfg, method, _ = tasks[0]
    starts = [start for _, _, start in tasks]
    try:
        return study_runs(cfg, method, starts)
    except Exception as e:
        return [error_row(method, s, e) for s in starts]


def execute(
    tasks: list[Task], *, workers: int | None = None, scheduler: str | None = None, batch: int = 1
) -> Iterator[StudyRow]:
    """The study's rows of `tasks` (execute_with of run_task; of run_batch in batches of
    `batch` runs of one method)."""
    if batch <= 1:
        return execute_with(run_task, tasks, workers=workers, scheduler=scheduler)
    chunks = batches(tasks, batch, key=lambda t: t[1])
    return flat(execute_with(run_batch, chunks, workers=workers, scheduler=scheduler))


def batches(tasks: Sequence[T], size: int, key: Callable[[T], K]) -> list[list[T]]:
    """`tasks` cut into lists of at most `size`, each of consecutive tasks of one `key`."""
    out: list[list[T]] = []
    for t in tasks:
        if out and len(out[-1]) < size and key(out[-1][0]) == key(t):
            out[-1].append(t)
        else:
            out.append([t])
    return out


def flat(results: Iterable[list[R]]) -> Iterator[R]:
    """The rows of each batch, as the batches finish."""
    for rows in results:
        yield from rows


def execute_with(
    run: Callable[[T], R], tasks: Sequence[T], *, workers: int | None = None, scheduler: str | None = None
) -> Iterator[R]:
    """`run(task)` of each of `tasks` (a module-level function, for the pool and Dask: the
    study's run_task, the benchmark's bench_task), as they finish: on the Dask scheduler at
    `scheduler` if given, else on `workers` local processes (default: every core; 1 runs in
    this process)."""
    if scheduler:
        yield from _on_dask(tasks, scheduler, run)
        return
    n = workers or os.cpu_count() or 1
    if n <= 1:
        yield from map(run, tasks)
        return
    yield from _on_pool(tasks, n, run)


def _on_pool(tasks: Iterable[T], n: int, run: Callable[[T], R]) -> Iterator[R]:
    import multiprocessing as mp

    # fork on Linux: the workers inherit the imported package and start at once (the core
    # builds its own thread pool in a forked child: rust/pool.rs). macOS and Windows spawn.
    method = "fork" if sys.platform.startswith("linux") else "spawn"
    pool = mp.get_context(method).Pool(n, initializer=_one_thread_each)
    try:
        yield from pool.imap_unordered(run, tasks)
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


def _on_dask(tasks: Sequence[T], scheduler: str, run: Callable[[T], R]) -> Iterator[R]:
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
        futures = client.map(run, tasks, pure=False)
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        client.close()
