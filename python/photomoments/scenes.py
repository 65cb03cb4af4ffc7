"""Procedural, seeded scene textures (nothing is downloaded at run time).

`dense_texture` is a smooth random texture (sums of Gaussian blobs at several scales): a
stand-in for the paper's dense photograph of Fig. 11, and the image bundled as
`data/texture.png` (regenerate with `python -m photomoments.scenes`).
"""

from __future__ import annotations

import numpy as np


def dense_texture(width: int = 640, height: int = 480, seed: int = 7) -> np.ndarray:
    """A smooth grayscale texture, uint8, with structure at several scales."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float64)
    img = np.zeros((height, width))
    scale = max(width, height)
    for n, sigma, amp in ((12, 0.12, 1.0), (60, 0.04, 0.6), (200, 0.015, 0.35)):
        cx = rng.uniform(0, width, n)
        cy = rng.uniform(0, height, n)
        a = rng.uniform(-1, 1, n) * amp
        s = sigma * scale * rng.uniform(0.6, 1.4, n)
        for i in range(n):
            img += a[i] * np.exp(-((xx - cx[i]) ** 2 + (yy - cy[i]) ** 2) / (2 * s[i] ** 2))
    img -= img.min()
    img /= img.max()
    return np.round(20 + 215 * img).astype(np.uint8)


if __name__ == "__main__":  # pragma: no cover - regenerates the bundled image
    import sys
    from pathlib import Path

    import cv2

    out = Path(__file__).parent / "data" / "texture.png"
    cv2.imwrite(str(out), dense_texture())
    print(f"wrote {out}", file=sys.stderr)
