"""Views of a scene around a desired pose, seeded: what a learnt feature (PCA-VS) is learnt
from, as ViSP's `photometricMappingVisualServoing` example renders its database (2000 views
with the camera moved by up to 1/16 of the scene laterally, 1/16 of the depth backwards, a
look-at point moved as much, and a turn of up to 10° about the optical axis).

Ours draws each view's camera displacement in the desired camera's frame, as the study's
random starts are drawn (`app/study/config.py`): a translation uniform in ±`max_offset_m` on
each axis, tilts uniform in ±`max_tilt_deg` about x and y, a turn uniform in ±`max_turn_deg`
about z, cMo = (cdMc)⁻¹ cdMo. Draw the views with their own seed, never the test starts'.

`learning_views`'s defaults are twice the study's random starts (5 cm, 4° and 10°): measured
on the photograph at 1.8 m (docs/methods.md), PCA-VS with 32 components learnt from 200 views
reaches the pose from 12 of 12 such starts with views over twice their range, 9 of 12 over
their range alone; 400 and 800 views over twice the range give 11 of 12 (one start of twelve
is within the noise of that count).
"""

from __future__ import annotations

import numpy as np

from .. import checks
from ..camera import Camera
from .loop import Scene
from .se3 import pose


def view_poses(
    cdMo: np.ndarray,
    count: int,
    *,
    seed: int,
    max_offset_m: float = 0.05,
    max_tilt_deg: float = 4.0,
    max_turn_deg: float = 10.0,
) -> list[np.ndarray]:
    """`count` poses cMo around the desired `cdMo` (see the module docstring), seeded."""
    n = checks.integer("count", count, minimum=1)
    s = checks.integer("seed", seed, minimum=0)
    off = checks.real("max_offset_m", max_offset_m, non_negative=True)
    tilt = checks.real("max_tilt_deg", max_tilt_deg, non_negative=True)
    turn = checks.real("max_turn_deg", max_turn_deg, non_negative=True)
    desired = np.asarray(cdMo, dtype=np.float64)
    if desired.shape != (4, 4) or not np.isfinite(desired).all():
        raise ValueError(f"cdMo must be a finite 4x4 pose, got shape {desired.shape}")
    rng = np.random.default_rng(s)
    poses = []
    for _ in range(n):
        t = rng.uniform(-off, off, 3)
        rx, ry = rng.uniform(-tilt, tilt, 2)
        rz = rng.uniform(-turn, turn)
        poses.append(np.linalg.inv(pose(t, (rx, ry, rz))) @ desired)
    return poses


def learning_views(
    scene: Scene,
    camera: Camera,
    cdMo: np.ndarray,
    count: int = 200,
    *,
    seed: int,
    max_offset_m: float = 0.1,
    max_tilt_deg: float = 8.0,
    max_turn_deg: float = 20.0,
    dtype: type = np.float64,
) -> np.ndarray:
    """A stack (count, H, W) of the scene's images from `view_poses` (same arguments), for
    `PCAFeature.learn`; 200 views and twice the study's random starts' range by default
    (see the module docstring)."""
    poses = view_poses(
        cdMo, count, seed=seed, max_offset_m=max_offset_m, max_tilt_deg=max_tilt_deg, max_turn_deg=max_turn_deg
    )
    out: np.ndarray = np.empty((len(poses), camera.height, camera.width), dtype=dtype)
    for i, cMo in enumerate(poses):
        out[i] = scene.render(camera, cMo, dtype=dtype)
    return out
