"""The GIL is released during the moment pass and the luminance projection: two Python
threads sharing one engine finish a batch in about half the time of one thread, on a
machine with two free cores.

    RAYON_NUM_THREADS=1 python benches/threads.py

Prints the wall time of N calls in one thread and split over 2 and 4 threads, and the
speed-up. (The renderer's rows run on rayon's pool; RAYON_NUM_THREADS=1 keeps each call on
one core, so that the threads are what runs in parallel.)
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import photomoments as pm


def wall(fn, items, threads: int) -> float:
    t0 = time.perf_counter()
    if threads == 1:
        for x in items:
            fn(x)
    else:
        with ThreadPoolExecutor(threads) as pool:
            list(pool.map(fn, items))
    return time.perf_counter() - t0


def main() -> int:
    cam = pm.Camera.default()
    rng = np.random.default_rng(0)
    images = [(rng.random(cam.shape) * 255).astype(np.uint8) for _ in range(16)] * 25  # 400 calls
    engine = pm.MomentEngine(cam, 8, pm.RadialWeight(a=2500.0))
    lum = pm.LuminanceFeature(cam, dof=6)
    desired = lum.measure(images[0])
    lum.normal_equations(desired, desired, [(1.0, desired, None)])  # L_I of the desired image, once

    def project(img):
        return lum.normal_equations(lum.measure(img, reference=desired), desired, [(1.0, desired, None)])

    print(f"{'call':<40} {'threads':>7} {'wall (ms)':>10} {'speed-up':>9}")
    for name, fn in (("MomentEngine.moments, order 8", engine.moments), ("luminance normal equations", project)):
        wall(fn, images[:8], 1)
        base = wall(fn, images, 1)
        for t in (1, 2, 4):
            w = base if t == 1 else wall(fn, images, t)
            print(f"{name:<40} {t:>7} {1e3 * w:>10.1f} {base / w:>8.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
