"""The simulator's first renderer, kept for comparison (`PlanarScene(renderer="opencv")`):
`cv2.warpPerspective` (bilinear, source coordinates in 1/32-pixel fixed point, float32) with a
mip-map chosen once per image.

Where one image pixel spans more than one texture pixel, bilinear sampling alone aliases, so
for s texture pixels per image pixel (the median over the image's corners and centre) the
texture is low-passed by a Gaussian of 1.2·sqrt(s² − 1) texture pixels, blended between levels
a quarter octave apart. Its limits, measured: the image is not a smooth function of the pose
below about 1e-7 m (the fixed-point coordinates), and one filter serves the whole view.
"""

from __future__ import annotations

import math

import numpy as np

from ..camera import Camera

#: The coarsest level, 2^(MAX_LEVEL/4) = 32 texture pixels per image pixel.
MAX_LEVEL = 20


class OpenCVRenderer:
    """Renders a float32 texture through texel -> image homographies with OpenCV."""

    def __init__(self, texture: np.ndarray, background: float) -> None:
        self.texture = texture
        self.background = background
        self._levels: dict[int, tuple[np.ndarray, int]] = {}  # level -> (filtered padded texture, pad)

    def _level(self, k: int) -> tuple[np.ndarray, int]:
        """Level k: the texture low-passed for s = 2^(k/4) texture pixels per image pixel,
        padded with the background (so that the plane's edge is filtered too), and the pad."""
        import cv2

        if k not in self._levels:
            sigma = 1.2 * math.sqrt(2.0 ** (k / 2) - 1)
            pad = math.ceil(3 * sigma) + 1
            padded = cv2.copyMakeBorder(self.texture, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=self.background)
            if len(self._levels) >= 32:
                self._levels.clear()
            self._levels[k] = (cv2.GaussianBlur(padded, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE), pad)
        return self._levels[k]

    def _warp(self, texture: np.ndarray, pad: int, H: np.ndarray, camera: Camera) -> np.ndarray:
        import cv2

        if pad:
            H = H @ np.array([[1.0, 0, -pad], [0, 1.0, -pad], [0, 0, 1.0]])  # padded -> texture pixels
        return cv2.warpPerspective(
            texture,
            H,
            (camera.width, camera.height),
            flags=cv2.INTER_LINEAR,
            borderMode=cv2.BORDER_CONSTANT,
            borderValue=self.background,
        )

    def render(self, camera: Camera, H: np.ndarray, scale: float) -> np.ndarray:
        """The float32 image through the texel -> image homography H; `scale` is the texels per
        pixel of the view (0: no anti-aliasing)."""
        import cv2

        if scale <= 1.0:
            return self._warp(self.texture, 0, H, camera)
        pos = min(4 * math.log2(scale), MAX_LEVEL)  # level, fractional
        k = math.floor(pos)
        t = pos - k
        tex_lo, pad_lo = self._level(k) if k else (self.texture, 0)
        tex_hi, pad_hi = self._level(k + 1)
        lo, hi = self._warp(tex_lo, pad_lo, H, camera), self._warp(tex_hi, pad_hi, H, camera)
        return cv2.addWeighted(lo, 1.0 - t, hi, t, 0.0)  # one pass
