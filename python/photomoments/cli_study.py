"""The `photomoments study` command: its flags (one per StudyConfig field, in one table), the
progress bar, and the translation of the library's option errors into flag errors."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any, TextIO

from .image import load_image


def _shift(text: str) -> float | str:
    """--shift: auto, paper, or a length."""
    if text in ("auto", "paper"):
        return text
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected auto, paper or a number, got {text!r}") from None


#: (flag, StudyConfig field, argparse keywords): every study option the command line knows.
STUDY_OPTIONS: list[tuple[str, str, dict[str, Any]]] = [
    (
        "--method",
        "methods",
        dict(
            nargs="+",
            default=["wpm", "uwpm", "luminance"],
            help="methods: wpm, uwpm, luminance, hybrid (WPM, then luminance near the goal)",
        ),
    ),
    (
        "--scene",
        "scene",
        dict(default="blocks", help="bundled planar scene: blocks (default), photo, texture, target, target-dark"),
    ),
    ("--texture", "texture_path", dict(default=None, help="an image file to use as the scene plane")),
    ("--plane-width", "plane_width", dict(type=float, default=None, help="width of the --texture plane in metres")),
    ("--surround", "surround", dict(action="store_true", help="allow a plane that does not fill the view")),
    ("--dof", "dof", dict(type=int, default=4, choices=[4, 6])),
    ("--gain", "gain", dict(type=float, default=1.0)),
    ("--blur", "blur", dict(type=float, default=0.0, help="Gaussian blur of every image, in pixels (optics)")),
    ("--a", "a", dict(type=float, default=650.0, help="radial weight parameter of wpm (default 650, the paper's)")),
    ("--grid", "grid", dict(type=int, default=9, help="N x N starts per depth (default 9)")),
    ("--iterations", "iterations", dict(type=int, default=300)),
    ("--threshold", "threshold", dict(type=float, default=1e-10, help="feature error that counts as converged")),
    (
        "--criterion",
        "criterion",
        dict(
            default="paper",
            choices=["paper", "pose"],
            help="paper: the threshold, SSD and pose; pose: SSD and pose only",
        ),
    ),
    ("--starts", "starts", dict(default="grid", choices=["grid", "random"], help="V-C's grid, or random starts")),
    ("--random-starts", "random_starts", dict(type=int, default=20, help="how many random starts (default 20)")),
    ("--seed", "seed", dict(type=int, default=0, help="seed of the random starts and occlusions")),
    ("--max-offset", "max_offset_m", dict(type=float, default=0.05, help="random starts: metres per axis")),
    ("--max-tilt", "max_tilt_deg", dict(type=float, default=4.0, help="random starts: degrees about x and y")),
    ("--max-turn", "max_turn_deg", dict(type=float, default=10.0, help="random starts: degrees about z")),
    ("--orientation", "orientation", dict(default="paper", choices=["paper", "full-turn"], help="how alpha reads")),
    (
        "--shift",
        "shift",
        dict(
            type=_shift,
            default="auto",
            help="6-dof shift points: auto (default; sqrt(m00 / peak of the desired image)), paper (sqrt(m00)) or a "
            "length d",
        ),
    ),
    (
        "--shift-mode",
        "shift_mode",
        dict(
            default="scaled", choices=["scaled", "fixed"], help="shift points d sqrt(m00/m00*) or d from the centroid"
        ),
    ),
    ("--intensity-scale", "intensity_scale", dict(type=float, default=1.0, help="multiply the scene's intensities")),
    ("--lighting-gain", "lighting_gain", dict(type=float, default=1.0, help="gain of the current images only")),
    ("--lighting-offset", "lighting_offset", dict(type=float, default=0.0, help="offset of the current images only")),
    ("--occlusion", "occlusion", dict(type=float, default=0.0, help="fraction of each current image hidden")),
    (
        "--hybrid-switch",
        "hybrid_switch",
        dict(type=float, default=1e-3, help="moment error below which hybrid switches to luminance (default 1e-3)"),
    ),
    ("--renderer", "renderer", dict(default="exact", choices=["exact", "opencv"])),
    ("--sensor", "sensor", dict(default="exact", help="the camera's sensor: exact, 8bit, 8bit+noise, ...")),
    ("--velocity-limits", "velocity_limits", dict(action="store_true", help="ViSP's 0.2 m/s and 0.7 rad/s")),
]


def add_study_parser(sub: Any) -> None:
    s = sub.add_parser("study", help="the V-C convergence study (243 starts by default)")
    for flag, field, kw in STUDY_OPTIONS:
        s.add_argument(flag, dest=field, **kw)
    s.add_argument("--workers", type=int, default=None, help="local processes (default: all cores)")
    s.add_argument("--scheduler", default=None, help="address of a Dask scheduler (tcp://host:8786)")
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


def flag_of(option: str) -> str:
    """The flag that sets a StudyConfig field."""
    return next((flag for flag, field, _ in STUDY_OPTIONS if field == option), "--" + option.replace("_", "-"))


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
    from .experiments import StudyConfig, StudyConfigError, format_rates, run_study

    options = {field: getattr(args, field) for _, field, _ in STUDY_OPTIONS}
    options["methods"] = tuple(options["methods"])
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
