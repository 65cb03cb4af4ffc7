"""The `photomoments bench` command: the benchmark's runs (app/bench/runner.py) from flags."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..bench.protocols import PROTOCOLS
from ..bench.runner import BATCH, BenchConfig, run_bench
from ..bench.scenes import file_scene


def add_bench_parser(sub: Any) -> None:
    """The benchmark's parser."""
    p = sub.add_parser(
        "bench",
        help="the benchmark: protocols x scenes x methods x perturbations, seeded starts (docs/benchmark.md)",
    )
    p.add_argument("--protocol", nargs="+", default=["random-6dof"], help=f"protocols: {', '.join(PROTOCOLS)}")
    p.add_argument("--scene", nargs="+", default=None, help="scenes of app/bench/scenes.py (default texture)")
    p.add_argument(
        "--texture", default=None, metavar="FILE", help="an image file as one more scene (with --plane-width)"
    )
    p.add_argument("--plane-width", type=float, default=None, metavar="M", help="the --texture plane's width (m)")
    p.add_argument("--method", nargs="+", default=["wpm"], help="methods, NAME or NAME:KEY=VALUE,... (default wpm)")
    p.add_argument("--perturb", nargs="+", default=["none"], help="perturbations, NAME:STRENGTH or none (default none)")
    p.add_argument("--starts", type=int, default=20, help="seeded starts per cell (default 20)")
    p.add_argument("--seed", type=int, default=0, help="seed of the starts and the perturbations (default 0)")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: every core)")
    p.add_argument("--scheduler", default=None, help="a Dask scheduler's address, to run there")
    p.add_argument(
        "--batch",
        type=int,
        default=BATCH,
        metavar="N",
        help=f"runs of one cell a task, stepping together (the same rows; default {BATCH}: PCA-VS then reads its "
        "basis once for N images; docs/benchmarks.md)",
    )
    p.add_argument("--out", default=None, help="output folder (default photomoments-bench)")
    p.add_argument("--resume", default=None, metavar="DIR", help="run only the missing runs of the benchmark in DIR")


def _scenes(args: argparse.Namespace) -> tuple[str, ...]:
    """--scene's names, and --texture's file as `file:PATH@WIDTH` (alone: only it)."""
    if (args.texture is None) != (args.plane_width is None):
        raise ValueError("--texture FILE and --plane-width M go together (the file's plane width in metres)")
    if args.texture is None:
        return tuple(args.scene or ["texture"])
    return (*(args.scene or []), file_scene(args.texture, args.plane_width))


def bench_command(args: argparse.Namespace) -> int:
    cfg = BenchConfig(
        protocols=tuple(args.protocol),
        scenes=_scenes(args),
        methods=tuple(args.method),
        perturbations=tuple(args.perturb),
        starts=args.starts,
        seed=args.seed,
    )
    if args.resume and args.out and args.out != args.resume:
        raise ValueError(f"--resume {args.resume} writes there: drop --out {args.out}")
    out = args.resume or args.out or "photomoments-bench"
    try:
        summary = run_bench(
            cfg, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume is not None, batch=args.batch
        )
    except KeyboardInterrupt:
        print(f"\nphotomoments: interrupted; --resume {out} runs the rest", file=sys.stderr)
        return 130
    for c in summary["cells"]:
        lo, hi = c["ci95"]
        cell = c["cell"]
        print(
            f"{cell['protocol']:12s} {cell['scene']:10s} {cell['method']:14s} {cell['perturbation']:14s} "
            f"{c['converged']:4d}/{c['runs']:<4d} {100 * c['rate']:5.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]"
        )
    print(f"rows, summary.json and leaderboard.md in {out}")
    return 0
