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


class PlanarScene:
    """A textured plane `width_m` metres wide (height from the texture's aspect), on a uniform
    `background` intensity outside the texture. `blur` > 0 models the camera's optics: each
    rendered image is smoothed by a Gaussian of that standard deviation, in image pixels."""

    def __init__(self, texture, width_m: float, background: float = 0.0, blur: float = 0.0):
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

    def render(self, camera: Camera, cMo: np.ndarray) -> np.ndarray:
        """The float32 image (0-255 scale if the texture is) seen by `camera` at pose cMo."""
        import cv2

        self.plane(cMo)  # raises if behind
        H = self.homography(camera, cMo)
        img = cv2.warpPerspective(
            self.texture,
            H,
            (camera.width, camera.height),
            flags=cv2.INTER_LINEAR,
            borderMode=cv2.BORDER_CONSTANT,
            borderValue=self.background,
        )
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
