"""The `photomoments study` command: its flags (one per StudyConfig field, generated from the
field's type, default and help), the progress bar, and the translation of the config's
option errors into flag errors."""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import fields
from types import UnionType
from typing import Any, Literal, TextIO, Union, get_args, get_origin, get_type_hints

from ...image import load_image
from ..study import StudyConfig, StudyConfigError, format_rates, run_study


def _shift(text: str) -> float | str:
    """--shift: auto, paper, or a length."""
    if text in ("auto", "paper"):
        return text
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected auto, paper or a number, got {text!r}") from None


def flag_of(option: str) -> str:
    """The flag that sets a StudyConfig field."""
    f = next(f for f in fields(StudyConfig) if f.name == option)
    return str(f.metadata.get("flag", "--" + option.replace("_", "-")))


def _argument(name: str, hint: Any, default: Any, help: str) -> dict[str, Any]:
    """argparse's keywords for a StudyConfig field of type `hint`: its type (or action),
    choices, nargs and default, and its help with the default."""
    kw: dict[str, Any] = dict(default=default, help=f"{help} (default {default})" if default is not None else help)
    if name == "shift":
        return dict(kw, type=_shift)
    origin, args = get_origin(hint), get_args(hint)
    if hint is bool:
        return dict(kw, action="store_true", help=help)
    if origin is tuple:  # tuple[X, ...]: one or more values
        kw.update(nargs="+", default=list(default))
        hint, origin, args = args[0], get_origin(args[0]), get_args(args[0])
    if origin in (Union, UnionType) and type(None) in args:  # X | None
        hint = next(a for a in args if a is not type(None))
        origin, args = get_origin(hint), get_args(hint)
    if origin is Literal:
        return dict(kw, type=type(args[0]), choices=list(args))
    return dict(kw, type=hint)


def add_study_parser(sub: Any) -> None:
    """The study's parser: one flag per StudyConfig field (its type, choices, default and help
    read from the field), then the flags of the run itself."""
    s = sub.add_parser("study", help="the V-C convergence study (243 starts by default)")
    hints = get_type_hints(StudyConfig)
    for f in fields(StudyConfig):
        s.add_argument(flag_of(f.name), dest=f.name, **_argument(f.name, hints[f.name], f.default, f.metadata["help"]))
    s.add_argument("--workers", type=int, default=None, help="local processes (default: all cores)")
    s.add_argument("--scheduler", default=None, help="address of a Dask scheduler (tcp://host:8786)")
    s.add_argument(
        "--batch",
        type=int,
        default=1,
        metavar="N",
        help="runs of one method a task, stepping together on every core of its process (the same rows; "
        "default 1; with --workers 1, N runs use all cores in one process: docs/benchmarks.md)",
    )
    s.add_argument("--out", default=None, help="output folder (default ./photomoments-study)")
    s.add_argument(
        "--resume",
        default=None,
        metavar="DIR",
        help="finish the interrupted study in DIR: run only its missing starts (give the same options)",
    )
    s.add_argument(
        "--rerun",
        default=None,
        metavar="FILE.rrd",
        help="record one start, every method, into a Rerun file first (open it with: rerun FILE.rrd); needs "
        'pip install "photomoments[rerun]"',
    )
    s.add_argument(
        "--rerun-start",
        type=int,
        default=0,
        metavar="N",
        help="the start --rerun records, from 0 (default 0), in the study's order: depth by depth, then y, then x",
    )


class ProgressBar:
    """A progress line on `stream`: redrawn in place on a terminal, one line per tenth in a log."""

    def __init__(self, stream: TextIO = sys.stderr) -> None:
        self.stream = stream
        self.t0 = time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        if not self.stream.isatty() and done % max(1, total // 10) and done != total:
            return
        width = 30
        fill = int(width * done / total)
        rate = done / max(time.perf_counter() - self.t0, 1e-9)
        eta = (total - done) / rate if rate > 0 else 0
        self.stream.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {done}/{total} runs, {eta:5.0f} s left")
        self.stream.flush()


def study_command(args: argparse.Namespace) -> int:
    options = {f.name: getattr(args, f.name) for f in fields(StudyConfig)}
    try:
        cfg = StudyConfig(**options)
    except StudyConfigError as e:
        raise ValueError(f"{flag_of(e.option)} {e.reason}") from None
    if args.texture_path:
        load_image(args.texture_path)  # a clear error now rather than in every worker
    if args.resume and args.out and args.out != args.resume:
        raise ValueError(f"--resume {args.resume} writes there: drop --out {args.out}")
    out = args.resume or args.out or "photomoments-study"
    n_starts = sum(1 for _ in cfg.start_poses())
    if args.rerun and not 0 <= args.rerun_start < n_starts:
        raise ValueError(
            f"--rerun-start must be in 0..{n_starts - 1} (the study has {n_starts} starts), got {args.rerun_start}"
        )
    try:
        summary = run_study(
            cfg,
            out,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=ProgressBar(),
            resume=args.resume is not None,
            recording=args.rerun,
            recording_start=args.rerun_start,
            batch=args.batch,
        )
    except KeyboardInterrupt:
        print(
            f"\nphotomoments: interrupted; the rows already run are in {out}/rows.jsonl and rows.csv "
            f"(--resume {out} with the same options runs the rest)",
            file=sys.stderr,
        )
        return 130
    print(file=sys.stderr)
    print(format_rates(summary))
    print(f"rows, summary.json and convergence_map.png in {out}")
    if args.rerun:
        print(f"start {args.rerun_start} of every method recorded in {args.rerun} (open it with: rerun {args.rerun})")
    return 0
