"""The benchmark protocols' starts (protocols.py): each generator takes the desired pose cdMo,
a count and a seed, and returns seeded start poses cMo with their labels and displacements.

>>> starts = random_6dof_starts(pose((0, 0, 1.8)), 4, seed=0)
>>> [s.label for s in starts]
['0-2 cm', '2-5 cm', '5-10 cm', '10-20 cm']
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...sim import pose
from ...sim.se3 import pose_error, pose_thetau, thetau
from ..study.config import StudyConfig


@dataclass(frozen=True, eq=False)
class Start:
    """A start pose `cMo` with its `label` (the bin, the factor, the grid point) and its
    displacement from the desired pose: `translation_m` (m) and `rotation_deg` (degrees), as
    `sim.se3.pose_error` measures them, for plotting rate against distance."""

    cMo: np.ndarray
    label: str
    translation_m: float
    rotation_deg: float


def start(cMo: np.ndarray, cdMo: np.ndarray, label: str) -> Start:
    """The Start at `cMo`, its displacement measured from `cdMo`."""
    t, r = pose_error(cMo, cdMo)
    return Start(cMo, label, t, r)


# --- v-c: the study's grid ---------------------------------------------------------------


def vc_starts(cdMo: np.ndarray, count: int, seed: int) -> list[Start]:
    """StudyConfig()'s grid, in its order (`count` must be its size, 243; `seed` is unused).


    Parameters
    ----------
    cdMo : ndarray
        The desired pose (4x4), from which each start's displacement is measured.
    count : int
        How many starts.
    seed : int
        The seed.

    Returns
    -------
    list of Start

    Examples
    --------
    >>> vc_starts(pose((0, 0, 1.8)), 243, 0)[0].label
    'x=-0.2 y=-0.2 depth=1.8'
    """
    cfg = StudyConfig()
    grid = [(s, cfg.start_pose(s)) for s in cfg.start_poses()]
    if count != len(grid):
        raise ValueError(f"count must be {len(grid)} for v-c (its fixed grid: StudyConfig's), got {count}")
    return [start(M, cdMo, "x={:g} y={:g} depth={:g}".format(*s[:3])) for s, M in grid]


# --- look-at: Felton et al., as dlvs has them ----------------------------------------------

#: dlvs: desired camera at (0, 0, -0.6) in the scene frame, ranges of the uniform draws about
#: it, the aim point (no noise) and the up hint (PoseLookingAtSamePointGenerator.get_default).
LOOK_AT_DESIRED = (0.0, 0.0, -0.6)
LOOK_AT_RANGES = (0.6, 0.6, 0.15)
LOOK_AT_POINT = (0.0, 0.0, 0.0)
LOOK_AT_UP = (0.0, -1.0, 0.0)


def look_at_oTc(position: np.ndarray, point: tuple[float, float, float] = LOOK_AT_POINT) -> np.ndarray:
    """dlvs's camera pose in the scene frame (oTc) at `position`, looking at `point`
    (fill_rotation_matrix: its columns right, up, forward; up hint (0, -1, 0)).

    Parameters
    ----------
    position : ndarray
        The camera's position in the scene frame (m).
    point : tuple of float
        The point it looks at (dlvs's look_at: the origin, no noise).

    Returns
    -------
    ndarray
        oTc (4x4); cMo is its inverse.

    Examples
    --------
    At dlvs's desired position, the identity rotation:

    >>> bool(np.allclose(look_at_oTc(np.array([0.0, 0.0, -0.6]))[:3, :3], np.eye(3)))
    True
    """
    forward = np.asarray(point, float) - np.asarray(position, float)
    right = np.cross(forward, LOOK_AT_UP)
    if not np.linalg.norm(right) > 1e-12 * np.linalg.norm(forward):
        raise ValueError(f"position {position} must not see {point} along the up hint (0, -1, 0)")
    forward /= np.linalg.norm(forward)
    right /= np.linalg.norm(right)
    up = np.cross(forward, right)
    up /= np.linalg.norm(up)
    oTc = np.eye(4)
    oTc[:3, :3] = np.column_stack([right, up, forward])
    oTc[:3, 3] = position
    return oTc


def look_at_starts(cdMo: np.ndarray, count: int, seed: int) -> list[Start]:
    """dlvs's look_at starts: x, y ~ U(-0.6, 0.6), z ~ -0.6 + U(-0.15, 0.15) in its scene
    frame, drawn column by column from numpy's legacy MT19937 (seed 41 is dlvs's
    np.random.seed), each camera looking at the origin; cMo = oTc⁻¹.


    Parameters
    ----------
    cdMo : ndarray
        The desired pose (4x4), from which each start's displacement is measured.
    count : int
        How many starts.
    seed : int
        The seed.

    Returns
    -------
    list of Start

    Examples
    --------
    >>> cMo = look_at_starts(pose((0, 0, 0.6)), 1, 41)[0].cMo  # the origin on its optical axis
    >>> bool(np.allclose(cMo[:2, 3], 0.0, atol=1e-15))
    True
    """
    rng = np.random.RandomState(seed)
    xyz = np.column_stack([rng.uniform(-r, r, size=count) for r in LOOK_AT_RANGES]) + LOOK_AT_DESIRED
    return [start(np.linalg.inv(look_at_oTc(q)), cdMo, f"{np.linalg.norm(q[:2]):.3f} m off axis") for q in xyz]


# --- visp: ViSP's photometric example, its displacement scaled -----------------------------

#: The example's start cMo: (0, 0, 1.2 m), θu = (15, -5, 20) degrees (experiment visp-photometric).
VISP_START = pose_thetau((0.0, 0.0, 1.2), np.radians((15.0, -5.0, 20.0)))
#: The factors that scale its displacement: log-uniform in [0.5, 2] (1 is the median).
VISP_FACTORS = (0.5, 2.0)


def scaled_start(cdMo: np.ndarray, cMo: np.ndarray, factor: float) -> np.ndarray:
    """The start whose displacement from `cdMo` is `cMo`'s scaled by `factor`: c*Mc's
    translation and θu both times `factor`.

    Parameters
    ----------
    cdMo, cMo : ndarray
        The desired pose and the start to scale (4x4).
    factor : float
        The scale of the displacement.

    Returns
    -------
    ndarray
        The scaled start cMo.

    Examples
    --------

    >>> M = scaled_start(pose((0, 0, 1)), pose((0, 0, 1.2), (0, 0, 10)), 2.0)
    >>> [round(v, 6) for v in pose_error(M, pose((0, 0, 1)))]
    [0.4, 20.0]
    """
    cdMc = cdMo @ np.linalg.inv(cMo)
    moved: np.ndarray = np.linalg.inv(pose_thetau(factor * cdMc[:3, 3], factor * thetau(cdMc[:3, :3]))) @ cdMo
    return moved


def visp_starts(cdMo: np.ndarray, count: int, seed: int) -> list[Start]:
    """ViSP's start with its displacement scaled by seeded log-uniform factors in [0.5, 2].


    Parameters
    ----------
    cdMo : ndarray
        The desired pose (4x4), from which each start's displacement is measured.
    count : int
        How many starts.
    seed : int
        The seed.

    Returns
    -------
    list of Start

    Examples
    --------
    >>> [s.label for s in visp_starts(pose((0, 0, 1)), 2, 0)]
    ['x1.209', 'x0.727']
    """
    rng = np.random.default_rng(seed)
    factors = np.exp(rng.uniform(math.log(VISP_FACTORS[0]), math.log(VISP_FACTORS[1]), size=count))
    return [start(scaled_start(cdMo, VISP_START, float(f)), cdMo, f"x{f:.3f}") for f in factors]


# --- random-6dof: displacement bins --------------------------------------------------------

#: The bins of the start's translation (m); its rotation angle lies in the same numbers of
#: degrees as centimetres (the 5-10 cm bin turns by 5° to 10°).
RANDOM_BINS = ((0.0, 0.02), (0.02, 0.05), (0.05, 0.10), (0.10, 0.20))


def random_6dof_starts(cdMo: np.ndarray, count: int, seed: int) -> list[Start]:
    """`count` / 4 starts per bin, bin after bin: the camera displaced (in the desired camera's
    frame) along a uniform direction by a length uniform in the bin, turned about a uniform
    axis by an angle uniform in the bin's degrees.


    Parameters
    ----------
    cdMo : ndarray
        The desired pose (4x4), from which each start's displacement is measured.
    count : int
        How many starts.
    seed : int
        The seed.

    Returns
    -------
    list of Start

    Examples
    --------
    >>> round(random_6dof_starts(pose((0, 0, 1.8)), 4, 0)[3].translation_m, 3)
    0.169
    """
    if count % len(RANDOM_BINS):
        raise ValueError(f"count must be a multiple of {len(RANDOM_BINS)} for random-6dof (its bins), got {count}")
    rng = np.random.default_rng(seed)
    out = []
    for lo, hi in RANDOM_BINS:
        for _ in range(count // len(RANDOM_BINS)):
            t_dir, r_dir = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 3)))
            t, angle = rng.uniform(lo, hi), math.radians(rng.uniform(lo * 100, hi * 100))
            cMo = np.linalg.inv(pose_thetau(t * t_dir, angle * r_dir)) @ cdMo
            out.append(start(cMo, cdMo, f"{lo * 100:g}-{hi * 100:g} cm"))
    return out


# --- v-d: the boxes on a table -------------------------------------------------------------

#: The paper's V-D start, c*Mc: (15, 10, 80) mm and -10° about the optical axis.
VD_START = ((0.015, 0.01, 0.08), -10.0)


def vd_starts(cdMo: np.ndarray, count: int, seed: int) -> list[Start]:
    """4-dof starts: x, y, z (m) and rz (degrees) of c*Mc each uniform within ± the paper's
    start's magnitude (that start is a corner of the box).


    Parameters
    ----------
    cdMo : ndarray
        The desired pose (4x4), from which each start's displacement is measured.
    count : int
        How many starts.
    seed : int
        The seed.

    Returns
    -------
    list of Start

    Examples
    --------
    >>> [s.label for s in vd_starts(pose((0, 0, 0.5)), 1, 0)]
    ['73.7 mm, rz -9.7 deg']
    """
    rng = np.random.default_rng(seed)
    bound = np.abs(np.array([*VD_START[0], VD_START[1]]))
    out = []
    for x, y, z, rz in rng.uniform(-bound, bound, size=(count, 4)):
        cMo = np.linalg.inv(pose((x, y, z), (0.0, 0.0, rz))) @ cdMo
        out.append(start(cMo, cdMo, f"{math.hypot(x, y, z) * 1000:.1f} mm, rz {rz:.1f} deg"))
    return out
