"""Soak: many control steps in one process, with the resident memory printed along the way.

    python benches/soak.py                      # 100 000 WPM steps, 20 000 luminance steps
    python benches/soak.py --steps 10000

A robot loop runs for days: memory must stay flat. The images cycle through 64 renders of a
small camera motion (so every step does real work), and every 50th step renders a new view at a random pose
through the scene's mip pyramid; every tenth of the run prints the RSS (from
/proc/self/statm on Linux, resource.getrusage's peak elsewhere) and the pyramid's levels
(they are built once, when a view first needs them). Exit status 1 if the RSS grew by more than
`--max-growth-mb` between the first and the last tenth.
"""

from __future__ import annotations

import argparse
import os
import resource
import time
import warnings

import numpy as np

import photomoments as pm
from photomoments import sim
from photomoments.app import scenes


def rss_mb() -> float:
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except OSError:  # not Linux: the peak, which cannot fall
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def soak(name: str, servo: pm.Servo, images: list[np.ndarray], steps: int, scene: sim.PlanarScene) -> float:
    marks = []
    rng = np.random.default_rng(1)
    t0 = time.perf_counter()
    for k in range(steps):
        if k % 50 == 0:  # a new view now and then: the renderer and its cache in the loop too
            t = tuple(rng.uniform(-0.02, 0.02, 3) + np.array([0.0, 0.0, rng.uniform(1.7, 4.0)]))
            images[k % len(images)] = scene.render(
                servo.camera, sim.pose(t, tuple(rng.uniform(-2, 2, 3))), dtype=np.float32
            )
        step = servo.step(images[k % len(images)])
        if step.status != "ok" or not np.all(np.isfinite(step.velocity)):
            raise SystemExit(f"{name}: step {k} returned {step.status}")
        if k % (steps // 10) == 0 or k == steps - 1:
            marks.append(rss_mb())
            print(
                f"  {name:<10} step {k + 1:>7}: RSS {marks[-1]:7.1f} MB, mip levels built: "
                f"{scene._mipmap().levels}, {1e6 * (time.perf_counter() - t0) / (k + 1):6.0f} µs a step",
                flush=True,
            )
    return marks[-1] - marks[1]  # from the first tenth on: the start holds one-off allocations


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=100_000)
    ap.add_argument("--max-growth-mb", type=float, default=5.0)
    args = ap.parse_args()
    warnings.simplefilter("ignore", pm.BorderLeakWarning)
    cam = pm.Camera.default()
    scene = scenes.scene("photo")
    goal = sim.pose((0, 0, 1.8))
    rng = np.random.default_rng(0)
    poses = [
        sim.pose(tuple(rng.uniform(-0.02, 0.02, 3) + np.array([0.0, 0.0, 1.8])), tuple(rng.uniform(-2, 2, 3)))
        for _ in range(64)
    ]
    images = [scene.render(cam, p, dtype=np.float32) for p in poses]
    desired = scene.render(cam, goal, dtype=np.float32)
    print(f"start: RSS {rss_mb():.1f} MB")
    growth = {
        "wpm6": soak("wpm6", pm.Servo(cam, desired, features="wpm6", depth=1.8), images, args.steps, scene),
        "luminance": soak(
            "luminance", pm.Servo(cam, desired, features="luminance", depth=1.8), images, args.steps // 5, scene
        ),
    }
    for name, g in growth.items():
        print(f"{name}: RSS grew by {g:+.2f} MB from the first tenth to the end")
    return 0 if all(g <= args.max_growth_mb for g in growth.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
