"""The study's wall time against the number of workers: the local process pool and a local
Dask cluster (`study --scheduler`), on the same starts, and a check that every back-end
writes the same rows.

    python benches/study_scaling.py                 # V-C on the blocks, a 5 x 5 grid, WPM: 75 runs
    python benches/study_scaling.py --grid 9 --workers 1 2 4

Needs dask[distributed] (the `test` or `dask` extra). Prints one table; the rows of every
run are compared with the first's, bit for bit, after sorting by start.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from photomoments.app.study import StudyConfig, run_study


def rows(folder: Path) -> list[str]:
    """The rows as sorted JSON lines (the order in which runs finish varies)."""
    return sorted(json.dumps(json.loads(line), sort_keys=True) for line in (folder / "rows.jsonl").open())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grid", type=int, default=5)
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--method", nargs="+", default=["wpm"])
    args = ap.parse_args()
    from dask.distributed import LocalCluster

    cfg = StudyConfig(methods=tuple(args.method), grid=args.grid)
    n_runs = len(cfg.methods) * len(list(cfg.start_poses()))
    results: list[tuple[str, int, float, bool]] = []
    reference: list[str] | None = None
    with tempfile.TemporaryDirectory() as tmp:
        for backend in ("pool", "dask"):
            for n in args.workers:
                out = Path(tmp) / f"{backend}-{n}"
                if backend == "pool":
                    t0 = time.perf_counter()
                    run_study(cfg, out, workers=n, progress=None)
                    seconds = time.perf_counter() - t0
                else:
                    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as c:
                        t0 = time.perf_counter()
                        run_study(cfg, out, scheduler=c.scheduler_address, progress=None)
                        seconds = time.perf_counter() - t0
                got = rows(out)
                reference = got if reference is None else reference
                results.append((backend, n, seconds, got == reference))
                print(f"{backend} x{n}: {seconds:.1f} s", flush=True)
    print(f"\n{n_runs} runs ({', '.join(cfg.methods)}, grid {cfg.grid}); wall time, and rows equal to the first run's")
    print(f"{'back-end':<10} {'workers':>7} {'wall (s)':>9} {'runs/s':>7} {'speed-up':>9}  same rows")
    base = {b: next(s for bb, n, s, _ in results if bb == b) for b in ("pool", "dask")}
    for backend, n, seconds, same in results:
        print(
            f"{backend:<10} {n:>7} {seconds:>9.1f} {n_runs / seconds:>7.2f} {base[backend] / seconds:>8.2f}x  "
            f"{'yes' if same else 'NO'}"
        )
    return 0 if all(same for *_, same in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
