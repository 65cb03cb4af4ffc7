"""3-D scenes of textured quads: a table, boxes, standing posters. Each pixel shows the nearest
quad its ray meets (occlusion), or the background; the renderer also gives each pixel's depth.

Frames: as for PlanarScene, the object frame's plane z_o = 0 is the table, seen from the
camera on its -z_o side, so "up" from the table is -z_o. A quad lies in the z = 0 plane of its
own frame `oMq` (its pose in the object frame), centred on that frame's origin, its texture's
columns along +x_q and rows along +y_q. Quads are seen from both sides.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .. import _core, checks
from ..camera import Camera
from .planar import LOD_BIAS


@dataclass(frozen=True)
class Quad:
    """A textured rectangle `width_m` wide (height from the texture's aspect) at pose `oMq`."""

    texture: np.ndarray
    width_m: float
    oMq: np.ndarray = field(default_factory=lambda: np.eye(4))

    def __post_init__(self) -> None:
        tex = np.asarray(self.texture)
        if tex.ndim != 2 or tex.size == 0:
            raise ValueError(f"a quad's texture must be a non-empty 2-D array, got shape {tex.shape}")
        if tex.dtype.kind not in "uif" or not np.isfinite(tex).all():
            raise ValueError("a quad's texture must hold finite real numbers")
        object.__setattr__(self, "texture", np.ascontiguousarray(tex, dtype=np.float32))
        object.__setattr__(self, "width_m", checks.real("width_m", self.width_m, positive=True))
        M = np.asarray(self.oMq, dtype=np.float64)
        if M.shape != (4, 4) or not np.isfinite(M).all():
            raise ValueError(f"oMq must be a finite 4x4 pose, got shape {M.shape}")
        object.__setattr__(self, "oMq", M)

    @property
    def height_m(self) -> float:
        h, w = self.texture.shape
        return float(self.width_m * h / w)

    def homography(self, camera: Camera, cMo: np.ndarray) -> np.ndarray:
        """Texel (column, row) -> image pixel homography H, with H (s, t, 1) = Z (u, v, 1)."""
        K = np.array([[camera.px, 0, camera.u0], [0, camera.py, camera.v0], [0, 0, 1.0]])
        h, w = self.texture.shape
        s = self.width_m / w
        S = np.array([[s, 0, -s * (w - 1) / 2], [0, s, -s * (h - 1) / 2], [0, 0, 1.0]])
        cMq = cMo @ self.oMq
        H: np.ndarray = K @ np.column_stack([cMq[:3, 0], cMq[:3, 1], cMq[:3, 3]]) @ S
        return H


def frame(origin: Sequence[float], x_axis: np.ndarray, y_axis: np.ndarray) -> np.ndarray:
    """The pose (4x4) of a frame at `origin` with the given x and y axes (unit, orthogonal)."""
    M = np.eye(4)
    M[:3, 0], M[:3, 1], M[:3, 2] = x_axis, y_axis, np.cross(x_axis, y_axis)
    M[:3, 3] = origin
    return M


def box(center: Sequence[float], size: Sequence[float], intensity: float, *, texels: int = 64) -> list[Quad]:
    """A box standing on the table: its top and four sides (five quads), `size` = (x, y, height)
    in metres, `center` = (x, y) of its footprint. The faces carry `intensity` with a mild
    shading pattern, so that the box has texture of its own."""
    cx, cy = float(center[0]), float(center[1])
    sx, sy, sz = (checks.real("size", v, positive=True) for v in size)
    yy, xx = np.mgrid[0:texels, 0:texels] / texels
    face = (intensity * (0.85 + 0.15 * np.cos(2 * np.pi * xx) * np.cos(2 * np.pi * yy))).astype(np.float32)

    def rect(w: float, h: float) -> np.ndarray:  # a face texture with the face's aspect ratio
        rows = max(2, round(texels * h / w))
        return np.ascontiguousarray(face[np.linspace(0, texels - 1, rows).astype(int)])

    x, y, z = np.eye(3)
    top = Quad(rect(sx, sy), sx, frame((cx, cy, -sz), x, y))
    # Sides: the quad's x along the edge, its y down the side (towards the table, +z_o).
    front = Quad(rect(sx, sz), sx, frame((cx, cy + sy / 2, -sz / 2), x, z))
    back = Quad(rect(sx, sz), sx, frame((cx, cy - sy / 2, -sz / 2), x, z))
    left = Quad(rect(sy, sz), sy, frame((cx - sx / 2, cy, -sz / 2), y, z))
    right = Quad(rect(sy, sz), sy, frame((cx + sx / 2, cy, -sz / 2), y, z))
    return [top, front, back, left, right]


class Scene3D:
    """Quads seen by a pinhole camera, on a uniform `background`. `blur`, `antialias` and
    `lod_bias` as for PlanarScene; textures are clamped at the quads' edges. A pixel that an
    occlusion edge or a quad's border crosses averages `edge_samples` x `edge_samples` samples
    over its footprint, as a camera integrates over its pixels (1: the centre only, and the
    image jumps by a pixel's contrast each time an edge crosses a pixel centre)."""

    def __init__(
        self,
        quads: Sequence[Quad],
        *,
        background: float = 0.0,
        blur: float = 0.0,
        antialias: bool = True,
        lod_bias: float = LOD_BIAS,
        edge_samples: int = 8,
    ) -> None:
        self.quads = list(quads)
        if not self.quads or not all(isinstance(q, Quad) for q in self.quads):
            raise TypeError("a Scene3D needs a non-empty list of Quad")
        self.background = checks.real("background", background)
        self.blur = checks.real("blur (image pixels)", blur, non_negative=True)
        self.antialias = bool(antialias)
        self.lod_bias = checks.real("lod_bias", lod_bias)
        if isinstance(edge_samples, bool) or not isinstance(edge_samples, int) or not 1 <= edge_samples <= 16:
            raise ValueError(f"edge_samples must be an integer in 1..16, got {edge_samples!r}")
        self.edge_samples = edge_samples
        self._mips = [_core.MipTexture(q.texture, self.background, True) for q in self.quads]

    def __repr__(self) -> str:
        return f"Scene3D({len(self.quads)} quads, background={self.background:g}, blur={self.blur:g})"

    def render_with_depth(self, camera: Camera, cMo: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(image, depth): float64 (height, width) arrays; depth Z in metres, inf where no quad
        is seen."""
        gs = np.stack([np.linalg.inv(q.homography(camera, cMo)) for q in self.quads])
        img, depth = _core.render_quads(
            self._mips,
            gs,
            camera.width,
            camera.height,
            self.background,
            self.antialias,
            self.lod_bias,
            self.edge_samples,
        )
        if self.blur > 0:
            import cv2

            return np.asarray(cv2.GaussianBlur(img, (0, 0), self.blur, borderType=cv2.BORDER_REPLICATE)), depth
        return img, depth

    def render(self, camera: Camera, cMo: np.ndarray, *, dtype: type = np.float64) -> np.ndarray:
        """The image seen by `camera` at pose cMo."""
        return self.render_with_depth(camera, cMo)[0].astype(dtype, copy=False)

    def plane(self, cMo: np.ndarray, camera: Camera | None = None) -> tuple[float, float, float]:
        """The plane (A, B, C), 1/Z = A x + B y + C, that fits the depth the camera sees (least
        squares over every 8th pixel): what a depth sensor would give a law that wants one.
        Raises ValueError when no quad is in view."""
        cam = Camera.default() if camera is None else camera
        _, depth = self.render_with_depth(cam, cMo)
        x, y = cam.grid()
        x, y, z = x[::8, ::8].ravel(), y[::8, ::8].ravel(), depth[::8, ::8].ravel()
        seen = np.isfinite(z)
        if seen.sum() < 3:
            raise ValueError("no quad of the scene is in view")
        A = np.column_stack([x[seen], y[seen], np.ones(int(seen.sum()))])
        a, b, c = np.linalg.lstsq(A, 1.0 / z[seen], rcond=None)[0]
        return float(a), float(b), float(c)
