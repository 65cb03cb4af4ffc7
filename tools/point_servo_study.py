"""Servoing on segmented points with PointMomentFeatures: how often it reaches the pose.

    python tools/point_servo_study.py [--starts 40] [--seed 5]

Random planar point sets (5 to 14 points in a 30 cm square), the desired pose 0.8 m in front
of the plane; seeded random starts (tilts up to 15° about x and y, up to 60° about the
optical axis, 8 cm sideways, 0.6 to 1.2 m deep; 4 dof: the tilts left out). The camera moves
exactly (SE(3)) by each velocity for dt = 0.1 s, λ = 1, the desired L̂ (the default), 200
steps; converged: within 1e-4 m and 0.01° of the pose. Prints the count for 4 dof and, for 6
dof, for each shift length: "auto" (the set's RMS radius), sqrt(2π) RMS (the dense "auto"
length of a uniform disc of that RMS radius) and "paper" (sqrt(a)). docs/features.md has the
numbers.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import photomoments as pm
from photomoments import sim

CAM = pm.Camera.default()
DESIRED = sim.pose((0.0, 0.0, 0.8))


def pixels(cMo: np.ndarray, P: np.ndarray) -> np.ndarray:
    Pc = P @ cMo[:3, :3].T + cMo[:3, 3]
    u, v = CAM.normalized_to_pixel(Pc[:, 0] / Pc[:, 2], Pc[:, 1] / Pc[:, 2])
    return np.stack([u, v], axis=1)


def converges(feature: pm.PointMomentFeatures, P: np.ndarray, start: np.ndarray, steps: int = 200) -> bool:
    servo = pm.Servo(feature, pixels(DESIRED, P))
    cMo = start
    for _ in range(steps):
        step = servo.step(pixels(cMo, P))
        if step.status != "ok":
            return False
        cMo = sim.move(cMo, step.velocity, 0.1)
    t, r = sim.pose_error(cMo, DESIRED)
    return t < 1e-4 and r < 0.01


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--starts", type=int, default=40)
    ap.add_argument("--seed", type=int, default=5)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    counts = {"4 dof": 0, "6 dof, auto": 0, "6 dof, sqrt(2π) RMS": 0, "6 dof, paper": 0}
    for _ in range(args.starts):
        r = (rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(-60, 60))
        t = (rng.uniform(-0.08, 0.08), rng.uniform(-0.08, 0.08), rng.uniform(0.6, 1.2))
        points = np.random.default_rng(int(rng.integers(0, 1000)))
        P = np.zeros((int(rng.integers(5, 15)), 3))
        P[:, :2] = points.uniform(-0.15, 0.15, (len(P), 2))
        xy = pixels(DESIRED, P)
        x, y = CAM.pixel_to_normalized(xy[:, 0], xy[:, 1])
        rms = math.sqrt(((x - x.mean()) ** 2 + (y - y.mean()) ** 2).mean())
        counts["4 dof"] += converges(pm.PointMomentFeatures(CAM, dof=4, depth=0.8), P, sim.pose(t, (0, 0, r[2])))
        for name, shift in (("auto", "auto"), ("sqrt(2π) RMS", math.sqrt(2 * math.pi) * rms), ("paper", "paper")):
            f = pm.PointMomentFeatures(CAM, dof=6, depth=0.8, shift=shift)
            counts[f"6 dof, {name}"] += converges(f, P, sim.pose(t, r))
    for name, n in counts.items():
        print(f"{name}: {n} of {args.starts} starts converge")


if __name__ == "__main__":
    main()
