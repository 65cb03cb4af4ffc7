"""A textured plane seen by a pinhole camera: the scene of the paper's planar experiments.

Frames (ViSP's): the camera looks along +z, x right, y down. The scene plane is z_o = 0 of the
object frame, the texture centred on its origin, texture columns along +x_o and rows along
+y_o, so the identity rotation with t = (0, 0, Z) sees it fronto-parallel and upright at Z.

Rendering is exact by default (`renderer="exact"`, the Rust renderer of rust/render.rs, whose
header states the pixel conventions): each pixel's texel coordinates from the homography in
float64, bilinear weights in float64, float64 output, and a trilinear mip-map whose level
follows each pixel's footprint, so the image is a continuous function of the pose down to
rounding. `renderer="opencv"` keeps the first renderer (cv2.warpPerspective, 1/32-pixel fixed
point, float32, one filter for the whole view) for comparison.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

from .. import _core, checks
from ..camera import Camera
from ..moments import MomentEngine
from .opencv_render import OpenCVRenderer

Renderer = Literal["exact", "opencv"]
RENDERER: checks.Choice[Renderer] = checks.Choice("renderer", Renderer)
RENDERERS: tuple[Renderer, ...] = RENDERER.choices

#: What the core's fused passes render from: (mip-map, G, antialias, lod_bias).
FusedSource = tuple[_core.MipTexture, np.ndarray, bool, float]

#: Mip-map level of detail bias, in octaves, of the exact renderer (chosen by measurement:
#: docs/simulator.md).
LOD_BIAS = 0.0


class PlanarScene:
    """A textured plane `width_m` metres wide and `height_m` high (None: from the texture's
    aspect; another height stretches the texture, as ViSP's vpImageSimulator does to fit a
    quad), on a uniform `background` intensity outside the texture.

    `blur` > 0 models the camera's optics: each image is smoothed by a Gaussian of that
    standard deviation, in image pixels. `antialias` filters the texture where the view
    minifies it (a pixel spans more than one texel), which bilinear sampling alone would
    alias; `lod_bias` shifts the exact renderer's mip level (octaves; more blurs more).
    `renderer`: "exact" (default) or "opencv" (see the module's docstring).
    """

    def __init__(
        self,
        texture: np.ndarray,
        width_m: float,
        *,
        height_m: float | None = None,
        background: float = 0.0,
        blur: float = 0.0,
        antialias: bool = True,
        renderer: Renderer = "exact",
        lod_bias: float = LOD_BIAS,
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
        self.pixel_m = self.width_m / tex.shape[1]  # a texel's width and height, in metres
        self.pixel_height_m = (
            self.pixel_m if height_m is None else checks.real("height_m", height_m, positive=True) / tex.shape[0]
        )
        self.height_m = self.pixel_height_m * tex.shape[0]
        self.background = checks.real("background", background)
        self.blur = checks.real("blur (image pixels)", blur, non_negative=True)
        self.antialias = bool(antialias)
        self.renderer: Renderer = RENDERER(renderer)
        self.lod_bias = checks.real("lod_bias", lod_bias)
        self._mip: _core.MipTexture | None = None  # built on the first exact render
        self._opencv = OpenCVRenderer(self.texture, self.background) if renderer == "opencv" else None

    def __repr__(self) -> str:
        h, w = self.texture.shape
        return f"PlanarScene({w}x{h} texture, width_m={self.width_m:g}, renderer={self.renderer!r}, blur={self.blur:g})"

    def plane(self, cMo: np.ndarray, camera: Camera | None = None) -> tuple[float, float, float]:
        """(A, B, C) with 1/Z = A x + B y + C for the plane seen from pose cMo (any camera).
        Raises ValueError if the camera is behind the plane."""
        n = cMo[:3, 2]
        d = float(n @ cMo[:3, 3])
        if d <= 0:
            raise ValueError("the camera is behind the scene plane")
        return (float(n[0] / d), float(n[1] / d), float(n[2] / d))

    def homography(self, camera: Camera, cMo: np.ndarray) -> np.ndarray:
        """Texel (column, row) -> image pixel homography H, with H (s, t, 1) = Z (u, v, 1)."""
        K = np.array([[camera.px, 0, camera.u0], [0, camera.py, camera.v0], [0, 0, 1.0]])
        h, w = self.texture.shape
        s, t = self.pixel_m, self.pixel_height_m
        S = np.array([[s, 0, -s * (w - 1) / 2], [0, t, -t * (h - 1) / 2], [0, 0, 1.0]])
        G = np.asarray(cMo, dtype=np.float64)[:3, (0, 1, 3)]  # the columns r1, r2, t
        H: np.ndarray = K @ G @ S
        if not np.isfinite(H).all():
            raise ValueError("cMo is not a finite pose, or puts the plane beyond float64's range")
        return H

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

    def _mipmap(self) -> _core.MipTexture:
        if self._mip is None:
            self._mip = _core.MipTexture(self.texture, self.background, False)
        return self._mip

    def render(self, camera: Camera, cMo: np.ndarray, *, dtype: type = np.float64) -> np.ndarray:
        """The image (the texture's intensity scale) seen by `camera` at pose cMo, as `dtype`
        (float64 by default, float32 on request). Raises ValueError if the camera is behind
        the plane."""
        self.plane(cMo)  # raises if behind
        H = self.homography(camera, cMo)
        if self._opencv is not None:
            scale = self.texels_per_pixel(camera, cMo) if self.antialias else 0.0
            img = self._opencv.render(camera, H, scale)
        else:
            g = self._inverse(H)
            img = _core.render_plane(self._mipmap(), g, camera.width, camera.height, self.antialias, self.lod_bias)
        return self._finish(img, dtype)

    @staticmethod
    def _inverse(H: np.ndarray) -> np.ndarray:
        g = np.linalg.inv(H)
        if not np.isfinite(g).all():
            raise ValueError("cMo puts the plane beyond float64's range (its homography has no finite inverse)")
        return g

    def moments(self, engine: MomentEngine, cMo: np.ndarray) -> np.ndarray:
        """`engine.moments(self.render(engine.camera, cMo))`, the same bits. With the exact
        renderer and no blur the image is never made: the Rust pass renders two rows at a time
        and measures them at once (where the moments' AVX-512 pass applies; elsewhere it renders
        the image in Rust, then measures it). Raises ValueError if the camera is behind the plane."""
        if not isinstance(engine, MomentEngine):
            raise TypeError(f"engine must be a photomoments.MomentEngine, got {type(engine).__name__}")
        source = self.fused_source(engine.camera, cMo)
        if source is None:
            return engine.moments(self.render(engine.camera, cMo))
        m: np.ndarray = engine._kernel.plane_moments(*source)
        return m

    @property
    def fusable(self) -> bool:
        """Whether this scene's image is the exact render alone (no blur, not the OpenCV
        renderer), which the core's fused passes can sum without making it (sim/fused.py)."""
        return self._opencv is None and self.blur == 0

    def fused_source(self, camera: Camera, cMo: np.ndarray) -> FusedSource | None:
        """What the core's fused passes render from (the mip-map, the homography G, antialias,
        lod_bias), or None when not `fusable`. Raises ValueError if the camera is behind the plane."""
        if not self.fusable:
            return None
        self.plane(cMo)  # raises if behind
        return (self._mipmap(), self._inverse(self.homography(camera, cMo)), self.antialias, self.lod_bias)

    def render_batch(self, camera: Camera, poses: Sequence[np.ndarray], *, dtype: type = np.float64) -> np.ndarray:
        """Images (N, height, width) at N poses, on all cores; each equal, bit for bit, to
        `render` at that pose."""
        poses = [np.asarray(p, dtype=np.float64) for p in poses]
        if not poses:
            raise ValueError("render_batch needs at least one pose")
        for p in poses:
            self.plane(p)
        if self._opencv is not None:
            return np.stack([self.render(camera, p, dtype=dtype) for p in poses])
        gs = np.stack([np.linalg.inv(self.homography(camera, p)) for p in poses])
        imgs = _core.render_plane_batch(self._mipmap(), gs, camera.width, camera.height, self.antialias, self.lod_bias)
        return np.stack([self._finish(img, dtype) for img in imgs]) if self.blur > 0 else imgs.astype(dtype, copy=False)

    def _finish(self, img: np.ndarray, dtype: type) -> np.ndarray:
        if self.blur > 0:
            import cv2

            # The image edge replicates (as a lens would see more of the scene), not reflects.
            img = cv2.GaussianBlur(img, (0, 0), self.blur, borderType=cv2.BORDER_REPLICATE)
        return img.astype(dtype, copy=False)
