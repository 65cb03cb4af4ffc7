"""Runs stepping together (sim.simulate_many, `--batch`) against one run at a time and against
the process pool, on the V-C study's runs, in the same run of this script (the order of the
ways rotating between rounds, so that a slow spell of the machine hits each), with the rows
checked equal.

    python benches/batch.py              # grid 3 (27 starts) x wpm, luminance: 3 rounds
    python benches/batch.py --rounds 1

The ways: "one by one" (one process, one thread: `--workers 1`), "pool" (`--workers N`, N
processes of one thread each, the study's default), "batch" (`--workers 1 --batch B`: one
process, the core's pool on every core), for B = 9 and 27 (every start of a method at once).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from photomoments.app.study import StudyConfig, run_study

WAYS = {
    "one by one": {"workers": 1},
    "pool": {"workers": os.cpu_count() or 1},
    "batch 9": {"workers": 1, "batch": 9},
    "batch 27": {"workers": 1, "batch": 27},
}


def _rows(folder: Path) -> list[str]:
    return sorted(json.dumps(json.loads(r), sort_keys=True) for r in (folder / "rows.jsonl").read_text().splitlines())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    cfg = StudyConfig(methods=("wpm", "luminance"), grid=3)
    names = list(WAYS)
    times: dict[str, list[float]] = {n: [] for n in names}
    rows: dict[str, list[str]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for name in names[r % len(names) :] + names[: r % len(names)]:
                out = Path(tmp) / f"{name}-{r}"
                t0 = time.perf_counter()
                run_study(cfg, out, **WAYS[name])  # type: ignore[arg-type]
                times[name].append(time.perf_counter() - t0)
                rows.setdefault(name, _rows(out))
                assert _rows(out) == rows[names[0]], f"{name}: other rows"
    runs = len(rows[names[0]])
    print(f"{runs} runs a way, {os.cpu_count()} cores, {args.rounds} rounds; the rows of every way equal")
    base = min(times["one by one"])
    for name in names:
        best = min(times[name])
        print(
            f"{name:>11}: best {best:6.2f} s (all: {', '.join(f'{t:.2f}' for t in times[name])}), {base / best:4.2f}x"
        )


if __name__ == "__main__":
    main()
