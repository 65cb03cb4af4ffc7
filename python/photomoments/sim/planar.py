"""A textured plane seen by a pinhole camera, rendered by homography (`cv2.warpPerspective`,
bilinear), with a mip-map where the view minifies the texture.

Frames (ViSP's): the camera looks along +z, x right, y down. The scene plane is z_o = 0 of the
object frame, the texture centred on its origin, texture columns along +x_o and rows along
+y_o, so the identity rotation with t = (0, 0, Z) sees it fronto-parallel and upright at Z.
"""

from __future__ import annotations

import math

import numpy as np

from .. import checks
from ..camera import Camera

#: The coarsest anti-aliasing level, 2^(MAX_LEVEL/4) = 32 texture pixels per image pixel (a
#: camera that far away sees a few blurred texture pixels anyway).
MAX_LEVEL = 20


class PlanarScene:
    """A textured plane `width_m` metres wide (height from the texture's aspect), on a uniform
    `background` intensity outside the texture. `blur` > 0 models the camera's optics: each
    rendered image is smoothed by a Gaussian of that standard deviation, in image pixels.

    Where one image pixel spans more than one texture pixel (the plane seen from afar),
    bilinear sampling alone aliases: the image then changes non-rigidly under sub-pixel motion,
    and so do its moments (on a photograph minified 1.44x, the orientation α of eq. (33) moved
    between −0.06 and 2.9 times as fast as the plane turned, for turns of ±0.1° and 1°).
    With `antialias` (the default) the texture is low-passed first, like a mip-map: for s
    texture pixels per image pixel (the median over the image's corners and centre), a
    Gaussian of 1.2·sqrt(s² − 1) texture pixels, blended between levels a quarter octave apart
    so that the image stays a continuous function of the pose. A texture seen at or above its
    resolution (s <= 1) is only bilinearly sampled."""

    def __init__(
        self,
        texture: np.ndarray,
        width_m: float,
        *,
        background: float = 0.0,
        blur: float = 0.0,
        antialias: bool = True,
    ) -> None:
        tex = np.asarray(texture)
        if tex.ndim != 2 or tex.size == 0:
            raise ValueError(f"texture must be a non-empty 2-D grayscale array, got shape {tex.shape}")
        if tex.dtype.kind not in "uif":
            raise TypeError(f"texture must hold real numbers, got dtype {tex.dtype}")
        self.texture = np.ascontiguousarray(tex, dtype=np.float32)
        if not np.isfinite(self.texture).all():
            raise ValueError("texture must be finite everywhere (it holds NaN or inf)")
        self.width_m = checks.real("width_m", width_m, positive=True)
        self.pixel_m = self.width_m / tex.shape[1]
        self.height_m = self.pixel_m * tex.shape[0]
        self.background = checks.real("background", background)
        self.blur = checks.real("blur (image pixels)", blur, non_negative=True)
        self.antialias = bool(antialias)
        self._levels: dict[int, tuple[np.ndarray, int]] = {}  # level -> (filtered padded texture, pad)

    def plane(self, cMo: np.ndarray) -> tuple[float, float, float]:
        """(A, B, C) with 1/Z = A x + B y + C for the plane seen from pose cMo."""
        n = cMo[:3, 2]
        d = float(n @ cMo[:3, 3])
        if d <= 0:
            raise ValueError("the camera is behind the scene plane")
        return (float(n[0] / d), float(n[1] / d), float(n[2] / d))

    def homography(self, camera: Camera, cMo: np.ndarray) -> np.ndarray:
        """Texture pixel (column, row) -> image pixel homography."""
        K = np.array([[camera.px, 0, camera.u0], [0, camera.py, camera.v0], [0, 0, 1.0]])
        h, w = self.texture.shape
        s = self.pixel_m
        S = np.array([[s, 0, -s * (w - 1) / 2], [0, s, -s * (h - 1) / 2], [0, 0, 1.0]])
        G = np.column_stack([cMo[:3, 0], cMo[:3, 1], cMo[:3, 3]])
        return K @ G @ S

    def texels_per_pixel(self, camera: Camera, cMo: np.ndarray) -> float:
        """How many texture pixels one image pixel spans, in its most minified direction (the
        largest singular value of the image-to-texture Jacobian): the median over the image's
        corners and centre that see the plane (a corner near the horizon would say "all"),
        0 if none does. Above 1 the texture is minified."""
        G = np.linalg.inv(self.homography(camera, cMo))
        w, h = camera.width - 1, camera.height - 1
        scales = []
        for u, v in ((0, 0), (w, 0), (0, h), (w, h), (camera.u0, camera.v0)):
            t = G @ np.array([u, v, 1.0])
            if t[2] <= 0:
                continue  # this ray misses the plane (beyond its horizon)
            J = (G[:2, :2] * t[2] - np.outer(t[:2], G[2, :2])) / t[2] ** 2
            scales.append(float(np.linalg.svd(J, compute_uv=False)[0]))
        return float(np.median(scales)) if scales else 0.0

    def _level(self, k: int) -> tuple[np.ndarray, int]:
        """Level k of the mip-map: the texture low-passed for s = 2^(k/4) texture pixels per
        image pixel, padded with the background (so that the plane's edge is filtered too),
        and the padding."""
        import cv2

        if k not in self._levels:
            sigma = 1.2 * math.sqrt(2.0 ** (k / 2) - 1)
            pad = math.ceil(3 * sigma) + 1
            padded = cv2.copyMakeBorder(self.texture, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=self.background)
            if len(self._levels) >= 32:
                self._levels.clear()
            self._levels[k] = (cv2.GaussianBlur(padded, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE), pad)
        return self._levels[k]

    def _warp(self, texture, pad: int, H, camera: Camera) -> np.ndarray:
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

    def render(self, camera: Camera, cMo: np.ndarray) -> np.ndarray:
        """The float32 image (0-255 scale if the texture is) seen by `camera` at pose cMo."""
        import cv2

        self.plane(cMo)  # raises if behind
        H = self.homography(camera, cMo)
        scale = self.texels_per_pixel(camera, cMo) if self.antialias else 0.0
        if scale <= 1.0:
            img = self._warp(self.texture, 0, H, camera)
        else:
            pos = min(4 * math.log2(scale), MAX_LEVEL)  # level, fractional
            k = math.floor(pos)
            t = pos - k
            tex_lo, pad_lo = self._level(k) if k else (self.texture, 0)
            tex_hi, pad_hi = self._level(k + 1)
            lo, hi = self._warp(tex_lo, pad_lo, H, camera), self._warp(tex_hi, pad_hi, H, camera)
            img = cv2.addWeighted(lo, 1.0 - t, hi, t, 0.0)  # one pass
        if self.blur > 0:
            # The image edge replicates (as a lens would see more of the scene), not reflects.
            img = cv2.GaussianBlur(img, (0, 0), self.blur, borderType=cv2.BORDER_REPLICATE)
        return img
