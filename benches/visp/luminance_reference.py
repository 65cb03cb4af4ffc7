"""A NumPy transcription of L_I = -∇Iᵀ L_x, the reference both ViSP's and photomoments' L_I
are compared with in benches/visp/peer.py."""

from __future__ import annotations

import numpy as np


def luminance_reference(img: np.ndarray, camera, plane, border: int, stencil: str) -> np.ndarray:
    """L_I = -∇Iᵀ L_x, one row per interior pixel, row by row, with ViSP's 7-tap derivative
    filter or photomoments' 5-point one."""
    a = img.astype(np.float64)
    h, w = a.shape
    r, c = slice(border, h - border), slice(border, w - border)

    def d(k: int, axis: int) -> np.ndarray:  # I[· + k] - I[· - k] along the axis, at the interior
        plus = np.roll(a, -k, axis=axis)[r, c]
        minus = np.roll(a, k, axis=axis)[r, c]
        return plus - minus

    if stencil == "7-tap":  # vpImageFilter::derivativeFilterX/Y
        gx = (2047.0 * d(1, 1) + 913.0 * d(2, 1) + 112.0 * d(3, 1)) / 8418.0
        gy = (2047.0 * d(1, 0) + 913.0 * d(2, 0) + 112.0 * d(3, 0)) / 8418.0
    else:  # (I[-2] - 8 I[-1] + 8 I[+1] - I[+2]) / 12
        gx = (8.0 * d(1, 1) - d(2, 1)) / 12.0
        gy = (8.0 * d(1, 0) - d(2, 0)) / 12.0
    ix, iy = camera.px * gx, camera.py * gy
    u, v = np.meshgrid(np.arange(border, w - border), np.arange(border, h - border))
    x, y = (u - camera.u0) / camera.px, (v - camera.v0) / camera.py
    A, B, C = plane
    zi = A * x + B * y + C
    L = np.stack(
        [
            ix * zi,
            iy * zi,
            -(x * ix + y * iy) * zi,
            -x * y * ix - (1 + y * y) * iy,
            (1 + x * x) * ix + x * y * iy,
            -y * ix + x * iy,
        ],
        axis=-1,
    )
    return L.reshape(-1, 6)
