"""Command line.

photomoments demo [--out DIR]          the paper's V-A task for WPM, UWPM and luminance
photomoments experiment NAME           iv-a, v-a or v-b, with figures and JSON
photomoments study [options]           the V-C convergence study
photomoments moments [IMAGE]           the moments and border leak of an image
"""

from __future__ import annotations

import argparse
import sys
import warnings

from .camera import Camera
from .cli_servo import add_servo_parser, servo_command
from .cli_study import add_study_parser, study_command
from .image import bundled_image, load_image
from .moments import MomentEngine, moment_indices
from .weights import BorderLeakWarning, RadialWeight, UniformWeight


def _moments_command(args: argparse.Namespace) -> int:
    img = load_image(args.image) if args.image else bundled_image()
    h, w = img.shape
    cam = Camera.default() if (w, h) == (640, 480) else Camera(w, h, 800.0 * w / 640, 800.0 * w / 640, w / 2, h / 2)
    weights = [UniformWeight(), RadialWeight(a=args.a), RadialWeight.vanishing_on(cam, 1e-6)]
    from . import simd_level

    print(f"image: {args.image or 'bundled texture.png'}  {w}x{h} {img.dtype}")
    print(
        f"camera: px={cam.px:g} py={cam.py:g} u0={cam.u0:g} v0={cam.v0:g}  "
        f"normalized extent x [{cam.extent()[0]:.3f}, {cam.extent()[1]:.3f}] "
        f"y [{cam.extent()[2]:.3f}, {cam.extent()[3]:.3f}]  kernel: {simd_level()}"
    )
    print()
    print(f"{'weight':<30} {'border max':>11} {'w>0.5':>7} {'w>0.01':>7}")
    for wt in weights:
        print(
            f"{wt!r:<30} {wt.border_max(cam, warn=False):>11.3g} "
            f"{100 * wt.coverage(cam, 0.5):>6.1f}% {100 * wt.coverage(cam, 0.01):>6.1f}%"
        )
    print()
    idx = moment_indices(args.order)
    header = f"{'m_pq':<6}" + "".join(f"{wt!r:>30}" for wt in weights)
    print(header)
    cols = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BorderLeakWarning)
        for wt in weights:
            cols.append(MomentEngine(cam, args.order, wt).moments(img))
    for p, q in idx:
        print(f"m{p}{q:<4}" + "".join(f"{m[p, q]:>30.10g}" for m in cols))
    leak = weights[1].border_leak(cam)
    print()
    print(
        f"{weights[1]!r} leaves {leak:.2g} of its peak on the border: its closed-form "
        f"interaction matrix (eq. 28) assumes 0 there. {weights[2]!r} leaves 1e-06."
    )
    return 0


def _simulation_flags(p: argparse.ArgumentParser) -> None:
    """The simulator's options, shared by demo, experiment and study."""
    from .sim import RENDERERS, SENSORS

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


def _experiment_command(name: str, out: str, args: argparse.Namespace) -> int:
    from .experiments import format_table, run_experiment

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


def _arm_line(arm: dict) -> str:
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


def main(argv: list[str] | None = None) -> int:
    from .experiments import EXPERIMENTS

    parser = argparse.ArgumentParser(
        prog="photomoments", description="Direct dense visual servoing with photometric moments."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("moments", help="print the weighted photometric moments of an image")
    p.add_argument("image", nargs="?", help="image file (default: the bundled texture)")
    p.add_argument("--order", type=int, default=3, help="highest moment order (default 3)")
    p.add_argument("--a", type=float, default=650.0, help="radial weight parameter a (default 650)")
    d = sub.add_parser("demo", help="the paper's V-A positioning task for WPM, UWPM and luminance, with figures")
    d.add_argument("--out", default="photomoments-demo", help="output folder (default ./photomoments-demo)")
    d.add_argument("--iterations", type=int, default=None, help="iterations per run (default: the experiment's)")
    _simulation_flags(d)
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
    _simulation_flags(e)
    add_study_parser(sub)
    add_servo_parser(sub)
    args = parser.parse_args(argv)
    if getattr(args, "rerun", None):
        from .record import rerun

        try:
            rerun()  # a clear error now, not after the runs
        except ImportError as e:
            print(f"photomoments: error: --rerun: {e}", file=sys.stderr)
            return 2
    try:
        if args.command == "moments":
            return _moments_command(args)
        if args.command == "demo":
            return _experiment_command("v-a", args.out, args)
        if args.command == "experiment":
            if args.name not in EXPERIMENTS:
                raise ValueError(f"unknown experiment {args.name!r}: choose one of {', '.join(EXPERIMENTS)}")
            return _experiment_command(args.name, args.out or f"photomoments-{args.name}", args)
        if args.command == "study":
            return study_command(args)
        if args.command == "servo":
            return servo_command(args)
    except BrokenPipeError:
        return 0
    except ImportError as e:  # an extra not installed: the message says which
        print(f"photomoments: error: {e}", file=sys.stderr)
        return 2
    except (OSError, ValueError, TypeError) as e:
        print(f"photomoments: error: {e}", file=sys.stderr)
        return 2
    return 1


if __name__ == "__main__":
    sys.exit(main())
