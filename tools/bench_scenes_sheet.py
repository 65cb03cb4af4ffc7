"""The contact sheet of the benchmark's scenes: each as the default camera sees it from the
desired pose (fronto-parallel, 1.8 m away), exact renderer, no sensor.

    python -m pip install -e '.[bench]'     # scikit-image's samples; ViSP's: apt-get install visp-images-data
    python tools/bench_scenes_sheet.py [--out docs/bench_scenes.png] [--columns 4]

Titles: the name, the split's half and the licence (shortened); saved in grey. Prints each scene's plane
width and the standard deviation of its desired image (grey levels in [0, 1]), and lists the
scenes it left out (not installed here) with the reason.
"""

from __future__ import annotations

import argparse
import io
import sys
import textwrap

import cv2
import numpy as np

from photomoments import sim
from photomoments.app import bench
from photomoments.app.bench.scenes import DESIRED_DEPTH
from photomoments.camera import Camera


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/bench_scenes.png")
    ap.add_argument("--columns", type=int, default=4)
    args = ap.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cam = Camera.default()
    scenes = bench.available_scenes()
    rows = -(-len(scenes) // args.columns)
    fig, axes = plt.subplots(rows, args.columns, figsize=(2.4 * args.columns, 2.15 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, entry in zip(axes.flat, scenes, strict=False):
        img = entry.build().render(cam, sim.pose((0.0, 0.0, DESIRED_DEPTH)))
        half = "tuning" if entry.name in bench.TUNING else "held-out"
        print(f"{entry.name:<10} {half:<9} width {entry.width_m:5.2f} m  std {float(img.std()):.3f}")
        ax.imshow(img, cmap="gray", vmin=0.0, vmax=1.0, interpolation="bilinear")
        licence = textwrap.shorten(entry.licence.split(":")[0], 34, placeholder="…")
        ax.set_title(f"{entry.name} ({half})\n{licence}", fontsize=7)
    for name, reason in bench.unavailable_scenes().items():
        print(f"left out {name}: {reason}", file=sys.stderr)
    fig.suptitle(f"the benchmark's scenes from the desired pose ({DESIRED_DEPTH:g} m, default camera)", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=72)
    grey = cv2.imdecode(np.frombuffer(buf.getvalue(), np.uint8), cv2.IMREAD_GRAYSCALE)  # a third the size
    cv2.imwrite(args.out, grey, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    print(f"wrote {args.out} ({len(scenes)} scenes)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
