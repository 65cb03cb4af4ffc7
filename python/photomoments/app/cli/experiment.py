"""`photomoments demo` and `photomoments experiment NAME`: the paper's experiments, their
table, the paper's result beside ours, and the notes."""

from __future__ import annotations

import argparse
from typing import Any

from ...sim import RENDERERS, SENSORS
from ..experiments import EXPERIMENTS, format_table, run_experiment
from ..experiments.results import ArmResult


def add_experiment_parsers(sub: Any) -> None:
    d = sub.add_parser("demo", help="the paper's V-A positioning task for WPM, UWPM and luminance, with figures")
    d.add_argument("--out", default="photomoments-demo", help="output folder (default ./photomoments-demo)")
    d.add_argument("--iterations", type=int, default=None, help="iterations per run (default: the experiment's)")
    simulation_flags(d)
    e = sub.add_parser("experiment", help="one of the paper's simulations: " + ", ".join(EXPERIMENTS))
    e.add_argument("name", help="experiment: " + ", ".join(EXPERIMENTS))
    e.add_argument("--out", default=None, help="output folder (default ./photomoments-NAME)")
    e.add_argument("--iterations", type=int, default=None)
    e.add_argument(
        "--arm",
        action="store_true",
        help="the camera on a simulated Viper 850 arm (joint limits, joint speeds; joints.png); "
        'needs pip install "photomoments[robot]"',
    )
    simulation_flags(e)


def simulation_flags(p: argparse.ArgumentParser) -> None:
    """The simulator's options, shared by demo, experiment and study."""
    p.add_argument(
        "--renderer",
        default="exact",
        choices=list(RENDERERS),
        help="exact (float64, the default) or opencv (the first renderer, for comparison)",
    )
    p.add_argument(
        "--sensor",
        default=None,
        choices=list(SENSORS),
        help="the camera's sensor: exact, 8bit, 8bit+noise, ... (docs/simulator.md); default: the "
        "experiment's own (exact, but 8bit+noise for V-E)",
    )
    p.add_argument(
        "--velocity-limits",
        action="store_true",
        help="ViSP's simulated camera limits: no translation above 0.2 m/s, no rotation above 0.7 rad/s",
    )
    p.add_argument(
        "--rerun",
        default=None,
        metavar="FILE.rrd",
        help='record every run into a Rerun file (open it with: rerun FILE.rrd); needs the extra "photomoments[rerun]"',
    )


def experiment_command(name: str, out: str, args: argparse.Namespace) -> int:
    summary = run_experiment(
        name,
        out,
        iterations=args.iterations,
        renderer=args.renderer,
        sensor=args.sensor,
        velocity_limits=args.velocity_limits,
        recording=args.rerun,
        arm=getattr(args, "arm", False),
    )
    print(summary["title"])
    print(format_table(summary))
    print(f"paper: {summary['paper']}")
    for run in summary["runs"]:
        if run["status"] != "left-scene":
            t = ", ".join(_small(v) for v in run["final_offset_mm"])
            r = ", ".join(_small(v) for v in run["final_thetau_deg"])
            print(f"ours, {run['method']}: ({t}) mm and ({r}) deg (final camera in the desired frame, θu)")
    for run in summary["runs"]:
        if "arm" in run:
            print(f"arm, {run['method']}: {_arm_line(run['arm'])}")
    for note in summary["notes"]:
        print(f"note: {note}")
    print(f"figures and summary.json in {out}")
    if args.rerun:
        print(f"recording in {args.rerun} (open it with: rerun {args.rerun})")
    return 0


def _arm_line(arm: ArmResult) -> str:
    """What the arm did in a run, in one line."""
    limit = arm["closest_to_a_limit"]
    sv = "-" if arm["smallest_jacobian_sv"] is None else f"{arm['smallest_jacobian_sv']:.3g}"
    return (
        f"{arm['stop_reason'] or 'no limit or singularity stopped it'}; joint speed limited in "
        f"{arm['velocity_limited_steps']} steps; closest to a limit: joint {limit['joint']}, "
        f"{limit['margin_deg']:.1f} deg; smallest singular value of the Jacobian {sv}"
    )


def _small(v: float) -> str:
    """3 significant digits; 0 below 1e-3 (a micrometre, a thousandth of a degree), not -0 or 2e-06."""
    return "0" if abs(v) < 1e-3 else f"{v:.3g}"
