"""How much the V-C rates depend on the scene: the study on public sample photographs.

    python -m pip install scikit-image        # only for this survey; not a dependency
    python tools/scene_survey.py [--method wpm uwpm] [--out survey] [NAME ...]

Saves each scikit-image sample image (and matplotlib's `grace_hopper.jpg`) in grey as PNG,
runs `photomoments study --texture IMAGE --plane-width W` on it (W = 3.2 m across the
image's shorter side, so the plane fills the view at every start), and prints the rates.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

NAMES = [
    "grace_hopper",
    "camera",
    "astronaut",
    "coffee",
    "chelsea",
    "rocket",
    "moon",
    "coins",
    "brick",
    "grass",
    "gravel",
]


def save_grey(name: str, path: Path) -> tuple[int, int]:
    import cv2
    import numpy as np

    if name == "grace_hopper":
        from matplotlib import cbook

        img = cv2.imread(str(cbook.get_sample_data("grace_hopper.jpg", asfileobj=False)), cv2.IMREAD_GRAYSCALE)
    else:
        import skimage.color
        import skimage.data

        img = np.asarray(getattr(skimage.data, name)())
        if img.ndim == 3:
            img = np.round(skimage.color.rgb2gray(img[..., :3]) * 255).astype(np.uint8)
    cv2.imwrite(str(path), img)
    return img.shape


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", default=NAMES)
    ap.add_argument("--method", nargs="+", default=["wpm", "uwpm"])
    ap.add_argument("--out", default="survey")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table = {}
    for name in args.names:
        img = out / f"{name}.png"
        h, w = save_grey(name, img)
        width = round(3.2 * max(1.0, w / h), 2)
        run = out / name
        cmd = [
            "photomoments",
            "study",
            "--texture",
            str(img),
            "--plane-width",
            str(width),
            "--method",
            *args.method,
            "--out",
            str(run),
        ]
        print(" ".join(cmd), file=sys.stderr)
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        summary = json.loads((run / "summary.json").read_text())
        table[name] = {m: s["rate"] for m, s in summary.items()}
        print(f"{name:<14} " + "  ".join(f"{m} {100 * r:5.1f} %" for m, r in table[name].items()), flush=True)
    (out / "survey.json").write_text(json.dumps(table, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
