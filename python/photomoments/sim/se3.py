"""Rigid motions in ViSP's conventions: poses cMo (the object frame in the camera frame, 4x4)
and the SE(3) exponential of a camera-frame twist v = (vx, vy, vz, ωx, ωy, ωz)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

_EYE3 = np.eye(3)
_EYE3.setflags(write=False)


def skew(w: ArrayLike) -> np.ndarray:
    """The 3x3 matrix [w]x with [w]x u = w x u."""
    wx, wy, wz = np.asarray(w, dtype=np.float64).tolist()
    return np.array([[0.0, -wz, wy], [wz, 0.0, -wx], [-wy, wx, 0.0]])


def exp_se3(v: ArrayLike, dt: float = 1.0) -> np.ndarray:
    """The 4x4 displacement cMc' produced by the twist v = (vx, vy, vz, ωx, ωy, ωz), expressed
    in the camera frame, held for dt (ViSP's vpExponentialMap::direct)."""
    v = np.asarray(v, dtype=np.float64) * dt
    u, w = v[:3], v[3:]
    th = float(np.linalg.norm(w))
    W = skew(w)
    if th < 1e-8:
        WW = W @ W
        R = _EYE3 + W + WW / 2
        V = _EYE3 + W / 2 + WW / 6
    else:  # (b W) @ W, not b (W @ W): the operations of every earlier release, the same bits
        a, b = math.sin(th) / th, (1 - math.cos(th)) / th**2
        R = _EYE3 + a * W + b * W @ W
        V = _EYE3 + b * W + (th - math.sin(th)) / th**3 * W @ W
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
    R: np.ndarray = Rx @ Ry @ Rz
    return R


def pose(t: ArrayLike = (0.0, 0.0, 1.0), r_deg: ArrayLike = (0.0, 0.0, 0.0)) -> np.ndarray:
    """A 4x4 homogeneous transform from a translation (m) and Rxyz angles (degrees)."""
    T = np.eye(4)
    rx, ry, rz = (math.radians(float(a)) for a in np.asarray(r_deg, dtype=np.float64))
    T[:3, :3] = rotation_xyz(rx, ry, rz)
    T[:3, 3] = t
    return T


def move(cMo: np.ndarray, v: ArrayLike, dt: float) -> np.ndarray:
    """The pose of the object after the camera moved with twist v (camera frame) for dt:
    c'Mo = (cMc')⁻¹ cMo."""
    moved: np.ndarray = np.linalg.inv(exp_se3(v, dt)) @ cMo
    return moved


def pose_error(cMo: np.ndarray, cdMo: np.ndarray) -> tuple[float, float]:
    """(translation in m, rotation in degrees) of the camera displacement between the current
    pose and the desired one."""
    cdMc = cdMo @ np.linalg.inv(cMo)
    t = float(np.linalg.norm(cdMc[:3, 3]))
    R = cdMc[:3, :3]
    # The angle from both its cosine and its sine: acos alone loses half the digits near 0
    # (acos(1 - 1e-16) is 1.5e-8 rad).
    c = (np.trace(R) - 1) / 2
    s = 0.5 * float(np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]))
    return t, math.degrees(math.atan2(s, c))


def thetau(R: np.ndarray) -> np.ndarray:
    """The rotation vector θu (radians) of the rotation matrix R, for any angle in [0, π]."""
    c = (np.trace(R) - 1) / 2
    w = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = float(np.linalg.norm(w))
    angle = math.atan2(s, c)
    if s > 1e-6 or c > 0:  # away from π (near 0, w / s * angle -> w: no loss)
        return w * (angle / s) if s > 0 else np.zeros(3)
    # Near π the antisymmetric part vanishes: the axis from the symmetric part,
    # (R + Rᵀ)/2 + I = 2 u uᵀ + O(s²).
    B = ((R + R.T) / 2 + np.eye(3)) / 2
    k = int(np.argmax(np.diag(B)))
    u = B[:, k] / math.sqrt(B[k, k])
    if w @ u < 0:  # keep the sign the residual antisymmetric part gives
        u = -u
    out: np.ndarray = u * angle
    return out


def pose_thetau(t: ArrayLike, thetau_rad: ArrayLike) -> np.ndarray:
    """The 4x4 pose of translation t (m) and rotation vector θu (rad), as ViSP's
    vpHomogeneousMatrix::buildFrom(tx, ty, tz, θux, θuy, θuz)."""
    M = exp_se3(np.r_[0.0, 0.0, 0.0, np.asarray(thetau_rad, dtype=np.float64)])
    M[:3, 3] = t
    return M


#: ViSP's simulated camera (vpSimulatorCamera): no translation above 0.2 m/s, no rotation
#: above 0.7 rad/s.
VISP_VELOCITY_LIMITS = (0.2, 0.7)


def saturate(v: np.ndarray, max_translation: float, max_rotation: float) -> np.ndarray:
    """The twist scaled as a whole (so that its direction is kept) until no translation
    component exceeds `max_translation` (m/s) and no rotation component `max_rotation`
    (rad/s), as ViSP's vpRobot::saturateVelocities does."""
    v = np.asarray(v, dtype=np.float64)
    peak = max(float(np.abs(v[:3]).max()) / max_translation, float(np.abs(v[3:]).max()) / max_rotation)
    return v / peak if peak > 1.0 else v
