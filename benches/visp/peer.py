"""Peer benchmark against ViSP 3.5: the same images through ViSP and photomoments, one table.

    python benches/visp/peer.py                 # values and times, one table (docs/visp.md)
    python benches/visp/peer.py --quick         # fewer repetitions, for a smoke run
    python benches/visp/peer.py servo           # ViSP's photometric servoing example, measured

Values: moments to order 8 (vpMomentObject::fromImage, BLACK), L of every m_pq up to order 3
on a tilted plane (vpFeatureMomentBasic), L[x_n], L[y_n], L[a_n] (vpFeatureMomentCommon),
L_I (vpFeatureLuminance), a render (vpImageSimulator) and one luminance control step
(vpServo, current L), each with the largest relative difference. Times: the median of each
operation, ViSP's in C++ (visp_peer.cpp, std::chrono) and ours in Python (time.perf_counter),
in interleaved rounds, one thread everywhere; for L and L_I also ours in Rust alone, as ViSP's
are (criterion, rust_times.py; rows left out without cargo).

The C++ programs (visp_peer.cpp, photometric_servo.cpp) are built with
`g++ -O2 SRC $(pkg-config --cflags --libs visp)` into benches/visp/build/ (ignored by git),
once per source and ViSP version. Without ViSP the script says how to install it and exits 2.
"""

# ruff: noqa: E402
from __future__ import annotations

import os

# One thread everywhere, before NumPy, OpenCV and the Rust core start their pools.
for _var in ("RAYON_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import datetime
import json
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

# The siblings below, when this file is loaded by path (tests/test_visp.py, benches/).
sys.path.insert(0, str(Path(__file__).resolve().parent))

from peer_values import CAMERA, STEP_CAMERA, Ours, compare_values, make_setup, run_visp
from rust_times import rust_times
from visp_build import INSTALL_MORE, KLIMT, build, compiler, missing_reason, run_json, visp_version


def median_time(fn: Callable[[], object], reps: int) -> tuple[float, float]:
    """(median, min) of `reps` timed calls in µs, after one untimed call."""
    fn()
    t = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return statistics.median(t) * 1e6, min(t) * 1e6


REPS = {"moments": 30, "L": 2000, "L_I": 20, "render": 20, "step": 20}
QUICK_REPS = {"moments": 3, "L": 20, "L_I": 3, "render": 3, "step": 3}

# The timed operations: (key, photomoments' callable, ViSP's JSON member, repetitions key).
TIMED = (
    ("moments", "moments", "moments", "moments"),
    ("L", "L", "basic", "L"),
    ("L_I", "L_I", "luminance", "L_I"),
    ("step", "step", "step", "step"),
    ("render", "render", "render_color", "render"),
    ("render_gray", "render_bilinear", "render_gray", "render"),
)


def compare(work: Path, *, rounds: int = 5, reps: dict[str, int] | None = None, timing: bool = True) -> dict:
    """Build, run both sides, compare. `rounds` interleaved timing rounds (ViSP's program,
    then ours); each side's time is the median over the rounds of each round's median."""
    import cv2

    cv2.setNumThreads(1)
    reps = reps or REPS
    exe = build("visp_peer")
    s = make_setup(work)
    ours = Ours(s)
    v = run_visp(exe, s, reps if timing else {k: 1 for k in reps})
    result: dict = {"values": compare_values(s, v, ours), "plane": list(s.plane)}
    if not timing:
        return result
    visp_t: dict[str, list[float]] = {k: [] for k, *_ in TIMED}
    ours_t: dict[str, list[float]] = {k: [] for k, *_ in TIMED}
    for r in range(rounds):
        if r > 0:
            v = run_visp(exe, s, reps)
        for key, _fn, member, _rep in TIMED:
            visp_t[key].append(v[member]["time"]["median_us"])
        for key, fn, _member, rep in TIMED:
            ours_t[key].append(median_time(getattr(ours, fn), reps[rep])[0])
    result["times_us"] = {
        k: {"visp": statistics.median(visp_t[k]), "ours": statistics.median(ours_t[k])} for k, *_ in TIMED
    }
    result["times_by_round_us"] = {"visp": visp_t, "ours": ours_t}
    result["reps"] = reps
    result["rounds"] = rounds
    # ViSP's L and L_I are C++ arithmetic alone: ours at that level too (criterion, Rust).
    result["rust_us"] = rust_times(1.0 if rounds == 1 else 3.0)
    return result


# --------------------------------------------------------------------------------------------
# Reporting


def machine() -> str:
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import photomoments as pm

    cxx = compiler()
    gxx = subprocess.run([cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0] if cxx else "?"
    return (
        f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; ViSP {visp_version()} "
        f"(pkg-config), {gxx}; Python {platform.python_version()}, NumPy {np.__version__}, "
        f"photomoments {pm.__version__} (SIMD {pm.simd_level()}); one thread; "
        f"{datetime.date.today().isoformat()}"
    )


def fmt(x: float) -> str:
    return f"{x:.1e}"


def fmt_us(t: float) -> str:
    return f"{t / 1000:.2f} ms" if t >= 1000 else f"{t:.2f} µs"


def agreement(r: dict, model: str) -> str:
    n, off = r["interior_pixels"], r["pixels_off_model"]
    if off == 0:
        return f"ViSP = {model} at every one of {n} interior pixels"
    return f"ViSP = {model} at all but {off} of {n} interior pixels (there by {r['max_abs_minus_model']:.0f})"


def table(res: dict) -> str:
    v = res["values"]
    A, B, C = res["plane"]
    w, h = CAMERA[:2]
    sw, sh = STEP_CAMERA[:2]
    x = v["xn"]
    xv = x["L_xn_vx"]
    rc, rg = v["render_color"], v["render_gray"]
    lines = [
        "| values | photomoments | ViSP 3.5 | largest relative difference |",
        "|---|---|---|---|",
        f"| moments m_pq, p + q <= 8, {w}x{h} | `MomentEngine(cam, 8, UniformWeight()).moments(I) / 255` "
        f"| `vpMomentObject(8).fromImage(I, cam, BLACK)` | {fmt(v['moments']['rel_by_order'])} "
        f"(entry by entry: {fmt(v['moments']['rel_entry'])}) |",
        f"| L[m_pq], p + q <= 3, plane (A, B, C) = ({A:.3f}, {B:.3f}, {C:.3f}) "
        f"| `interaction_matrix(m, 3, plane, UniformWeight())` | `vpFeatureMomentBasic::update(A, B, C)` "
        f"| {fmt(v['L']['rel_row'])} |",
        f"| x_n, y_n, a_n and their L, same plane | `scara_features`, `feature_interaction` (chain rule) "
        f"| `vpFeatureMomentCommon` | s: {fmt(x['rel_s'])}; L: {fmt(x['rel_row_others'])} in 17 of 18 entries; "
        f"the vx entry of L[x_n]: {fmt(x['rel_row_all'])}, ours - ViSP = {xv['ours'] - xv['visp']:.6f} "
        f"= A·x_n/2 ({xv['A_xn_over_2']:.6f}) |",
        f"| L_I, {w}x{h}, border 10, Z = 1, raw | 5-point gradient | 7-tap filter | {fmt(v['L_I']['rel_raw'])} "
        f"(‖ΔL‖/‖L‖: {fmt(v['L_I']['rel_raw_frobenius'])}): the filters differ |",
        f"| L_I, the formula, each against NumPy with its own filter | 5-point: {fmt(v['L_I']['rel_ours_vs_numpy5'])} "
        f"| 7-tap: {fmt(v['L_I']['rel_visp_vs_numpy7'])} | |",
        f"| render, {w}x{h}, bilinear, ViSP COLORED (its default; the example's) "
        f"| `PlanarScene(..., antialias=False).render` (float64) | `vpImageSimulator` "
        f"| {agreement(rc, 'grey(round(ours))')}; max abs(ViSP - ours) {rc['max_abs_minus_ours']:.2f} |",
        f"| render, same, ViSP GRAY_SCALED | same | `vpImageSimulator(GRAY_SCALED)` "
        f"| {agreement(rg, 'floor(ours)')}; mean ViSP - ours {rg['mean_minus_ours']:+.3f} |",
        f"| one luminance step, {sw}x{sh}, λ = 30, current L: velocity | `Servo(..., interaction='current', mu=0)` "
        f"| `vpServo::computeControlLaw()` | {fmt(v['step']['rel'])} (‖Δv‖/‖v‖): the filters differ |",
        f"| the step, the law: -λ L⁺ (I - I*) in NumPy with each side's filter "
        f"| 5-point: {fmt(v['step']['rel_ours_vs_numpy5'])} | 7-tap: {fmt(v['step']['rel_visp_vs_numpy7'])} | |",
    ]
    if "times_us" in res:
        t = res["times_us"]
        names = {
            "moments": f"moments to order 8, {w}x{h} uint8",
            "L": "L of the 10 m_pq, p + q <= 3, from the moments",
            "L_I": f"L_I ({w}x{h}: N x 6) from the image",
            "step": f"one luminance step ({sw}x{sh}, current L)",
            "render": f"one render, {w}x{h}: ours exact (anti-aliased), ViSP COLORED",
            "render_gray": f"one render, {w}x{h}: ours antialias=False, ViSP GRAY_SCALED",
        }
        lines += [
            "",
            "| times (median, one thread) | photomoments | ViSP 3.5 | ViSP time / photomoments time |",
            "|---|---|---|---|",
        ]
        for k, name in names.items():
            lines.append(
                f"| {name} | {fmt_us(t[k]['ours'])} | {fmt_us(t[k]['visp'])} | {t[k]['visp'] / t[k]['ours']:.1f}x |"
            )
            if k in (res.get("rust_us") or {}):
                r = res["rust_us"][k]
                lines.append(
                    f"| the same in Rust (criterion, no Python call) | {fmt_us(r)} | {fmt_us(t[k]['visp'])} "
                    f"| {t[k]['visp'] / r:.1f}x |"
                )
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# ViSP's photometric servoing example


def servo_example(texture: Path, steps: int) -> dict:
    exe = build("photometric_servo")
    runs = {}
    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "trace.csv"
        runs["example"] = run_json([str(exe), str(texture), str(steps)])
        runs["run_through"] = run_json([str(exe), str(texture), str(steps), "--run-through", "--trace", str(trace)])
        rows = np.loadtxt(trace, delimiter=",", ndmin=2)
    tail = rows[rows[:, 0] > steps - 50]
    runs["last_50"] = {
        "t_m": [float(tail[:, 3].min()), float(tail[:, 3].max())],
        "r_deg": [float(tail[:, 4].min()), float(tail[:, 4].max())],
    }
    runs["after_399"] = {"t_m": float(rows[398, 3]), "r_deg": float(rows[398, 4])} if len(rows) >= 399 else None
    return runs


def servo_table(res: dict) -> str:
    ex, rt = res["example"], res["run_through"]
    st, end, t = rt["stop_test"], rt["end"], rt["time_us"]
    last, a399 = res["last_50"], res["after_399"]
    n = end["steps"]
    lines = [
        "| ViSP's photometric servoing example (equivalent, no display) | ViSP 3.5 |",
        "|---|---|",
        f"| start | {rt['start']['t_m']:.3f} m, {rt['start']['r_deg']:.2f}° from the goal |",
        f"| stop test ‖e‖² <= 10⁴ first met at step | {st['step']} "
        f"(the example stops there: step {ex['end']['steps']}) |",
        f"| pose error there | {st['t_m']:.1e} m, {st['r_deg']:.1e}° |",
    ]
    if a399:
        lines.append(
            f"| after 399 steps (the example's `iter < 400` bound) | {a399['t_m']:.1e} m, {a399['r_deg']:.1e}° |"
        )
    lines += [
        f"| after {n} steps | {end['t_m']:.1e} m, {end['r_deg']:.1e}° (‖e‖² = {end['e2']:.0f}) |",
        f"| steps {n - 49} to {n}: range | {last['t_m'][0]:.1e} to {last['t_m'][1]:.1e} m, "
        f"{last['r_deg'][0]:.1e} to {last['r_deg'][1]:.1e}° |",
        f"| time per step, median (mean), one thread "
        f"| {t['step_median'] / 1000:.1f} ms ({t['step_mean'] / 1000:.1f} ms): "
        f"render {t['render_median'] / 1000:.1f}, `buildFrom` {t['feature_median'] / 1000:.2f}, "
        f"`computeControlLaw` {t['law_median'] / 1000:.1f} ms |",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("what", nargs="?", choices=("table", "servo"), default="table")
    ap.add_argument("--rounds", type=int, default=5, help="interleaved timing rounds (table)")
    ap.add_argument("--quick", action="store_true", help="few repetitions, one round (table)")
    ap.add_argument("--json", type=Path, help="also write the raw results here")
    ap.add_argument("--texture", type=Path, default=KLIMT, help="servo: the texture (default: %(default)s)")
    ap.add_argument("--steps", type=int, default=400, help="servo: steps at most (default: %(default)s)")
    args = ap.parse_args(argv)

    if reason := missing_reason():
        print(f"{reason}\n{INSTALL_MORE}", file=sys.stderr)
        return 2
    if args.what == "servo":
        if not args.texture.is_file():
            print(
                f"{args.texture} not found: sudo apt-get install visp-images-data (or --texture PATH)", file=sys.stderr
            )
            return 2
        res = servo_example(args.texture, args.steps)
        print(f"Machine: {machine()}\n")
        print(servo_table(res))
    else:
        with tempfile.TemporaryDirectory() as tmp:
            res = compare(Path(tmp), rounds=1 if args.quick else args.rounds, reps=QUICK_REPS if args.quick else REPS)
        print(f"Machine: {machine()}\n")
        print(table(res))
    if args.json:
        args.json.write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
