"""Issue 21's fixed benchmark workload, on the path of today and on the path before the issue
(`fused=False`: every image rendered, then measured), in the same run, task by task, one thread.

    python benches/workload.py            # 112 runs on each path: 2 min 17 s here
    python benches/workload.py --quick    # 16 runs on each path

The workload: the V-C protocol (the paper's 4-dof study starts; a run that does not converge
makes its 300 iterations) at 7 of its 243 starts (every 40th), on two scenes (the procedural
texture and the photograph), by the four methods of before the issue (WPM, UWPM, luminance, the
hybrid), clean and under a lighting change (`lighting:0.2`). Each task runs on both paths in
turn (the order alternating), so a slow spell of the machine hits both; the rows of the two
paths must be equal (the fused pass gives the same bits), and the script says so.
"""

from __future__ import annotations

import argparse
import os

for var in ("RAYON_NUM_THREADS", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"  # before the core builds its pool and NumPy loads BLAS

import time  # noqa: E402
import warnings  # noqa: E402
from collections import defaultdict  # noqa: E402

import photomoments as pm  # noqa: E402
from photomoments.app.bench.run import bench_run  # noqa: E402

STARTS = tuple(range(0, 243, 40))
SCENES = ("texture", "hopper")
METHODS = ("wpm", "uwpm", "luminance", "hybrid")
PERTURBATIONS = ("none", "lighting:0.2")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 starts, one scene")
    args = parser.parse_args()
    starts, scenes = (STARTS[:2], SCENES[:1]) if args.quick else (STARTS, SCENES)
    print(f"photomoments {pm.__version__}, SIMD level {pm.simd_level()}, one thread")
    totals: dict[bool, float] = {True: 0.0, False: 0.0}
    by_method: dict[tuple[str, bool], float] = defaultdict(float)
    same, n = True, 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the border-leak warnings of the weights on photographs
        for scene in scenes:
            for method in METHODS:
                for perturbation in PERTURBATIONS:
                    for start in starts:
                        rows = {}
                        for fused in (True, False) if n % 2 == 0 else (False, True):
                            t0 = time.perf_counter()
                            rows[fused] = bench_run("v-c", scene, method, perturbation, start, fused=fused)
                            dt = time.perf_counter() - t0
                            totals[fused] += dt
                            by_method[method, fused] += dt
                        strip = [{k: v for k, v in rows[f].items() if k != "seconds"} for f in (True, False)]
                        same &= strip[0] == strip[1]
                        n += 1
    print(f"{n} runs on each path; rows equal on both paths: {same}")
    print(f"{'method':<12} {'fused (s)':>10} {'fused=False (s)':>16} {'speed-up':>9}")
    for method in METHODS:
        a, b = by_method[method, True], by_method[method, False]
        print(f"{method:<12} {a:>10.1f} {b:>16.1f} {b / a:>8.2f}x")
    a, b = totals[True], totals[False]
    print(f"{'all':<12} {a:>10.1f} {b:>16.1f} {b / a:>8.2f}x")
    print("target: at least 2x (issue 21)")


if __name__ == "__main__":
    main()
