"""A planar simulator of the robot camera: a textured plane seen at pose cMo, rendered by
homography (`cv2.warpPerspective`, bilinear), poses moved by the SE(3) exponential of the
camera-frame twist.

Frames (ViSP's): the camera looks along +z, x right, y down. The scene plane is z_o = 0 of the
object frame, the texture centred on its origin, texture columns along +x_o and rows along
+y_o, so the identity rotation with t = (0, 0, Z) sees it fronto-parallel and upright at Z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .camera import Camera


def skew(w) -> np.ndarray:
    wx, wy, wz = w
    return np.array([[0.0, -wz, wy], [wz, 0.0, -wx], [-wy, wx, 0.0]])


def exp_se3(v, dt: float = 1.0) -> np.ndarray:
    """The 4x4 displacement cMc' produced by the twist v = (vx, vy, vz, ωx, ωy, ωz), expressed
    in the camera frame, held for dt (ViSP's vpExponentialMap::direct)."""
    v = np.asarray(v, dtype=np.float64) * dt
    u, w = v[:3], v[3:]
    th = float(np.linalg.norm(w))
    W = skew(w)
    if th < 1e-8:
        R = np.eye(3) + W + W @ W / 2
        V = np.eye(3) + W / 2 + W @ W / 6
    else:
        a, b = math.sin(th) / th, (1 - math.cos(th)) / th**2
        R = np.eye(3) + a * W + b * W @ W
        V = np.eye(3) + b * W + (th - math.sin(th)) / th**3 * W @ W
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = V @ u
    return T


def rotation_xyz(rx: float, ry: float, rz: float) -> np.ndarray:
    """R = Rx(rx) Ry(ry) Rz(rz), angles in radians (ViSP's vpRxyzVector)."""
    cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rx @ Ry @ Rz


def pose(t=(0.0, 0.0, 1.0), r_deg=(0.0, 0.0, 0.0)) -> np.ndarray:
    """A 4x4 homogeneous transform from a translation (m) and Rxyz angles (degrees)."""
    T = np.eye(4)
    T[:3, :3] = rotation_xyz(*(math.radians(a) for a in r_deg))
    T[:3, 3] = t
    return T


def move(cMo: np.ndarray, v, dt: float) -> np.ndarray:
    """The pose of the object after the camera moved with twist v (camera frame) for dt:
    c'Mo = (cMc')⁻¹ cMo."""
    return np.linalg.inv(exp_se3(v, dt)) @ cMo


def pose_error(cMo: np.ndarray, cdMo: np.ndarray) -> tuple[float, float]:
    """(translation in m, rotation in degrees) of the camera displacement between the current
    pose and the desired one."""
    cdMc = cdMo @ np.linalg.inv(cMo)
    t = float(np.linalg.norm(cdMc[:3, 3]))
    c = (np.trace(cdMc[:3, :3]) - 1) / 2
    return t, math.degrees(math.acos(min(1.0, max(-1.0, c))))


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

    def __init__(self, texture, width_m: float, background: float = 0.0, blur: float = 0.0,
                 antialias: bool = True):
        tex = np.asarray(texture)
        if tex.ndim != 2 or tex.size == 0:
            raise ValueError(f"texture must be a non-empty 2-D grayscale array, got shape {tex.shape}")
        if not (math.isfinite(width_m) and width_m > 0):
            raise ValueError(f"width_m must be finite and > 0, got {width_m!r}")
        self.texture = np.ascontiguousarray(tex, dtype=np.float32)
        self.width_m = float(width_m)
        self.pixel_m = self.width_m / tex.shape[1]
        self.height_m = self.pixel_m * tex.shape[0]
        self.background = float(background)
        if not (math.isfinite(blur) and blur >= 0):
            raise ValueError(f"blur must be finite and >= 0 (image pixels), got {blur!r}")
        self.blur = float(blur)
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
            pad = int(math.ceil(3 * sigma)) + 1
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
            lo = self._warp(*(self._level(k) if k else (self.texture, 0)), H, camera)
            img = cv2.addWeighted(lo, 1.0 - t, self._warp(*self._level(k + 1), H, camera), t, 0.0)  # one pass
        if self.blur > 0:
            # The image edge replicates (as a lens would see more of the scene), not reflects.
            img = cv2.GaussianBlur(img, (0, 0), self.blur, borderType=cv2.BORDER_REPLICATE)
        return img


@dataclass
class Trajectory:
    """What `simulate` returns: per-iteration poses (N+1, 4, 4), velocities (N, 6), feature
    errors (N, k) and their norms, statuses; whether it converged and the final pose error."""

    poses: np.ndarray
    velocities: np.ndarray
    errors: np.ndarray
    error_norms: np.ndarray
    statuses: list[str] = field(default_factory=list)
    converged: bool = False
    iterations: int = 0
    final_translation_error: float = math.nan
    final_rotation_error_deg: float = math.nan


def simulate(servo, scene: PlanarScene, cMo_start, cMo_desired, iterations: int = 200, dt: float = 1.0,
             threshold: float = 1e-10, true_depth: bool = True) -> Trajectory:
    """Close the loop: render, step the servo (with the true plane when `true_depth`), move
    the camera by the velocity for dt; stop when the error norm falls below `threshold`, the
    servo reports a status other than "ok", or the camera passes behind the plane
    (status "left-scene")."""
    cMo = np.array(cMo_start, dtype=np.float64)
    poses, vels, errs, norms, statuses = [cMo.copy()], [], [], [], []
    converged = False
    for _ in range(int(iterations)):
        try:
            plane = scene.plane(cMo)
        except ValueError:  # the camera went behind the plane: nothing to servo on
            statuses.append("left-scene")
            break
        img = scene.render(servo.camera, cMo)
        step = servo.step(img, plane=plane if true_depth else None)
        statuses.append(step.status)
        errs.append(step.error)
        norms.append(step.error_norm)
        vels.append(step.velocity)
        if step.status != "ok":
            break
        if step.error_norm < threshold:
            converged = True
            break
        cMo = move(cMo, step.velocity, dt)
        poses.append(cMo.copy())
    t_err, r_err = pose_error(cMo, np.asarray(cMo_desired, dtype=np.float64))
    k = len(errs[0]) if errs else 0
    return Trajectory(
        poses=np.array(poses),
        velocities=np.array(vels).reshape(-1, 6),
        errors=np.array(errs).reshape(-1, k),
        error_norms=np.array(norms),
        statuses=statuses,
        converged=converged,
        iterations=len(norms),
        final_translation_error=t_err,
        final_rotation_error_deg=r_err,
    )
