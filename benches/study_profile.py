"""Where a study's time goes, and how it grows with the image size and the number of starts.

    python benches/study_profile.py              # prints the tables, writes docs/study_scaling.png
    python benches/study_profile.py --quick      # fewer repetitions, no study timings

1. One iteration of a V-C run (WPM, 4 dof, the blocks, 640x480), split into its steps: the
   render, the moments, the features and their interaction matrix, the solve, and the rest
   (the Python of the law and of the loop), timed one by one on the same images.
2. One iteration (render + control step) at 320x240 to 1920x1080, the same field of view
   (px scaled with the width), one thread.
3. The study's wall time against the number of starts (grids 1 x 1 to 9 x 9 at 3 depths),
   WPM alone, the process pool on all cores.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import photomoments as pm
from photomoments import sim
from photomoments.app.study import StudyConfig, run_study
from photomoments.app.study.run import method_servo
from photomoments.app.study.scene import scene_of


def median_ms(fn, n: int) -> float:
    fn()
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(ts))


def breakdown(n: int) -> dict[str, float]:
    cfg = StudyConfig(methods=("wpm",))
    cam = pm.Camera.default()
    scene = scene_of(cfg)
    servo = method_servo(cfg, "wpm", cam)
    feature = servo.feature
    start = cfg.start_pose(next(iter(cfg.start_poses())))
    img = scene.render(cam, start)
    m = feature.engine.moments(img)
    meas = feature.measure(img, reference=servo.desired)
    L = feature.interaction(meas)
    e = feature.error(meas, servo.desired)
    parts = {
        "render (exact, 640x480)": median_ms(lambda: scene.render(cam, start), n),
        "moments (order 8, radial weight)": median_ms(lambda: feature.engine.moments(img), n),
        "features s, ds/dm (Rust)": median_ms(lambda: pm._core.features(m, False, meas.m00_star, 1.8), n),
        "interaction matrix L_s": median_ms(lambda: feature.interaction(meas), n),
        "solve (lstsq, 4 x 4)": median_ms(lambda: np.linalg.lstsq(L[:, [0, 1, 2, 5]], e, rcond=None), n),
        "one control step (Servo.step: all of the above but the render)": median_ms(lambda: servo.step(img), n),
    }

    def loop_iteration() -> None:
        sim.simulate(servo, scene, start, sim.pose((0, 0, cfg.desired_depth)), iterations=1, dt=0.1)

    parts["one loop iteration (simulate, 1 iteration)"] = median_ms(loop_iteration, n)
    parts["the loop's Python alone, per iteration (fused pass stubbed)"] = loop_python_ms(cfg, cam, scene, start)
    return parts


class _Stub:
    """A moment kernel whose fused pass returns a result made once: the loop's Python alone."""

    def __init__(self, real, out) -> None:
        self.real, self.out = real, out

    def plane_moments(self, *args):
        return self.out

    def __getattr__(self, name):
        return getattr(self.real, name)


def loop_python_ms(cfg: StudyConfig, cam: pm.Camera, scene, start: np.ndarray, iterations: int = 300) -> float:
    """ms per iteration of a 300-iteration fused WPM run whose core pass is stubbed (so the
    law steps from the same moments every time): what the Python of `simulate`, the law and
    the pose update cost, the minimum of 9 runs."""
    servo = method_servo(cfg, "wpm", cam)
    kernel = servo.feature.engine._kernel
    servo.feature.engine._kernel = _Stub(kernel, kernel.plane_moments(*scene.fused_source(cam, start), None))
    goal = sim.pose((0, 0, cfg.desired_depth))
    best = float("inf")
    for _ in range(9):
        t0 = time.perf_counter()
        tr = sim.simulate(servo, scene, start, goal, iterations=iterations, dt=cfg.dt, threshold=0.0, true_depth=False)
        best = min(best, (time.perf_counter() - t0) / tr.iterations)
    return 1e3 * best


def by_size(n: int) -> list[tuple[str, float, float]]:
    cfg = StudyConfig(methods=("wpm",))
    scene = scene_of(cfg)
    out = []
    for w, h in ((320, 240), (640, 480), (1280, 960), (1920, 1080)):
        k = w / 640
        cam = pm.Camera(w, h, 800 * k, 800 * k, (w - 1) / 2, (h - 1) / 2)
        start = cfg.start_pose(next(iter(cfg.start_poses())))
        desired = scene.render(cam, sim.pose((0, 0, cfg.desired_depth)))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", pm.BorderLeakWarning)
            servo = pm.Servo(pm.MomentFeatures(cam, dof=4, depth=cfg.desired_depth), desired, interaction="desired")
        img = scene.render(cam, start)
        render_ms = median_ms(lambda c=cam, p=start: scene.render(c, p), n)
        step_ms = median_ms(lambda s=servo, i=img: s.step(i), n)
        out.append((f"{w}x{h}", render_ms, step_ms))
    return out


def by_starts(grids: list[int]) -> list[tuple[int, float]]:
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for g in grids:
            cfg = StudyConfig(methods=("wpm",), grid=g)
            t0 = time.perf_counter()
            run_study(cfg, Path(tmp) / f"g{g}", progress=None)
            out.append((3 * g * g, time.perf_counter() - t0))
            print(f"  grid {g}: {out[-1][0]} runs in {out[-1][1]:.1f} s", flush=True)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--figure", default=str(Path(__file__).resolve().parents[1] / "docs" / "study_scaling.png"))
    args = ap.parse_args()
    os.environ.setdefault("RAYON_NUM_THREADS", "1")
    n = 20 if args.quick else 100
    warnings.simplefilter("ignore", pm.BorderLeakWarning)

    print(f"1. one iteration of a V-C run, WPM 4 dof, blocks (median of {n}, ms; RAYON_NUM_THREADS=1)")
    parts = breakdown(n)
    for k, v in parts.items():
        print(f"  {k:<66} {v:8.3f}")
    print("\n2. by image size (ms): render, control step, sum")
    sizes = by_size(max(5, n // 5))
    for name, r, s in sizes:
        print(f"  {name:<10} {r:8.2f} {s:8.2f} {r + s:8.2f}")
    if args.quick:
        return 0
    print("\n3. study wall time by number of starts (WPM, process pool, all cores)")
    starts = by_starts([1, 3, 5, 7, 9])

    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    pixels = [int(a) * int(b) for a, b in (name.split("x") for name, _, _ in sizes)]
    ax1.plot(pixels, [r for _, r, _ in sizes], "o-", label="render")
    ax1.plot(pixels, [s for _, _, s in sizes], "s-", label="control step (WPM, 4 dof)")
    ax1.plot(pixels, [r + s for _, r, s in sizes], "^-", label="one iteration")
    for p, (name, r, st) in zip(pixels, sizes, strict=True):
        ax1.annotate(name, (p, r + st), textcoords="offset points", xytext=(0, 8), ha="center", fontsize=8)
    ax1.set(xlabel="pixels", ylabel="ms (one thread)", title="one iteration by image size")
    ax1.set_ylim(0, 1.15 * max(r + st for _, r, st in sizes))
    ax1.legend()
    ax2.plot([s for s, _ in starts], [t for _, t in starts], "o-")
    ax2.set(xlabel="runs (starts, WPM)", ylabel="wall time (s, 2 cores)", title="study time by number of starts")
    fig.savefig(args.figure, dpi=110)
    print(f"\nfigure: {args.figure}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
