"""One simulated iteration against what a user would write with OpenCV (issue 21's first goal):
a WPM step of the V-C study (4 dof, the blocks, 640x480, the exact renderer, one thread) from
`sim.simulate`, beside `cv2.warpPerspective` (float32, bilinear) plus `cv2.moments` on the same
homography, interleaved, as ratios measured in the same run.

    python benches/iteration.py               # 15 rounds (about a minute)
    python benches/iteration.py --rounds 5

Contenders, each as a median over rounds of the median of its calls in the round:
* `simulate` per iteration, fused (the default: render and measure in one pass, sim/fused.py)
  and with `fused=False` (render the image, then measure it: the path before the fused pass);
  a run of ITERATIONS iterations from one converging start, divided by ITERATIONS;
* its parts at the start pose: the fused moments, the render alone, the moments of a rendered
  image, one control step from the measurement;
* the V-C study's luminance law (L at the desired image) the same two ways, and WPM through an
  8-bit sensor with a gain (applied in the fused pass, rust/pixel_ops.rs);
* the OpenCV pair: warp the scene's texture through the pose's homography, then its moments.
"""

from __future__ import annotations

import argparse
import os

for var in ("RAYON_NUM_THREADS", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"  # before the core builds its pool and NumPy loads BLAS

import statistics  # noqa: E402
import time  # noqa: E402

import cv2  # noqa: E402

import photomoments as pm  # noqa: E402
from photomoments import sim  # noqa: E402
from photomoments.app.study import StudyConfig  # noqa: E402
from photomoments.app.study.run import method_servo  # noqa: E402
from photomoments.app.study.scene import scene_of  # noqa: E402

#: Iterations of each timed run (the start converges in 216, so every one is a real step).
ITERATIONS = 20
#: The V-C start (x, y, Z, 0, 0, rz): a 25 degree turn at the desired depth, which converges.
START = (0.0, 0.0, 1.8, 0.0, 0.0, 25.0)


def contenders() -> dict[str, tuple[int, object]]:
    """name -> (calls per timing, the function): per-iteration times divide by the calls."""
    cv2.setNumThreads(1)
    cfg = StudyConfig(methods=("wpm",))
    cam = pm.Camera.default()
    scene = scene_of(cfg)
    servo = method_servo(cfg, "wpm", cam)
    engine = servo.feature.engine
    start, goal = cfg.start_pose(START), sim.pose((0, 0, cfg.desired_depth))
    H = scene.homography(cam, start)
    texture = scene.texture
    img = scene.render(cam, start)
    meas = servo.feature.measure_moments(engine.moments(img), reference=servo.desired)
    plane = scene.plane(start)

    def run(fused: bool, sensor: sim.Sensor | None = None):
        kw = dict(iterations=ITERATIONS, dt=0.1, threshold=0.0, sensor=sensor, fused=fused)
        return lambda: sim.simulate(servo, scene, start, goal, **kw)

    eight_bit = sim.Sensor(bits=8, gain=1.2)

    def opencv():
        warped = cv2.warpPerspective(texture, H, (cam.width, cam.height), flags=cv2.INTER_LINEAR)
        cv2.moments(warped)

    lum = method_servo(cfg, "luminance", cam)

    def lum_run(fused: bool):
        return lambda: sim.simulate(lum, scene, start, goal, iterations=ITERATIONS, dt=0.1, threshold=0.0, fused=fused)

    return {
        "simulate, fused (per iteration)": (ITERATIONS, run(True)),
        "simulate, fused=False (per iteration)": (ITERATIONS, run(False)),
        "WPM, 8-bit sensor (gain 1.2): simulate, fused": (ITERATIONS, run(True, eight_bit)),
        "WPM, 8-bit sensor (gain 1.2): simulate, fused=False": (ITERATIONS, run(False, eight_bit)),
        "  fused render + moments": (1, lambda: scene.moments(engine, start)),
        "  render (exact)": (1, lambda: scene.render(cam, start)),
        "  moments of the float64 image": (1, lambda: engine.moments(img)),
        "  control step from the measurement": (1, lambda: servo.step_measurement(meas, plane)),
        "luminance (L at I*): simulate, fused": (ITERATIONS, lum_run(True)),
        "luminance (L at I*): simulate, fused=False": (ITERATIONS, lum_run(False)),
        "cv2.warpPerspective f32 bilinear + cv2.moments": (1, opencv),
        "  cv2.warpPerspective alone": (
            1,
            lambda: cv2.warpPerspective(texture, H, (cam.width, cam.height), flags=cv2.INTER_LINEAR),
        ),
    }


def table(rounds: int, calls: int = 8) -> str:
    funcs = contenders()
    per_round: dict[str, list[float]] = {k: [] for k in funcs}
    for _ in range(rounds):
        for name, (n, fn) in funcs.items():
            times = []
            for _ in range(max(1, calls // n)):
                t0 = time.perf_counter()
                fn()  # type: ignore[operator]
                times.append((time.perf_counter() - t0) / n)
            per_round[name].append(statistics.median(times))
    med = {k: statistics.median(v) for k, v in per_round.items()}
    ref = med["cv2.warpPerspective f32 bilinear + cv2.moments"]
    lines = [
        f"{'median over ' + str(rounds) + ' interleaved rounds, one thread':<50} {'time':>9} {'/ OpenCV pair':>14}"
    ]
    lines += [f"{k:<50} {v * 1e3:>7.3f}ms {v / ref:>13.2f}x" for k, v in med.items()]
    lines.append("target: simulate's iteration at most 1.0x the OpenCV pair (issue 21)")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args()
    print(f"photomoments {pm.__version__}, SIMD level {pm.simd_level()}")
    print(table(args.rounds))


if __name__ == "__main__":
    main()
