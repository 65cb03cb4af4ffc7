"""The benchmark's protocols (issue 19): where the starts come from and what counts as success,
each after its source, so that our rates sit beside the published ones (docs/benchmark.md,
"Protocols").

* ``v-c``: the paper's Section V-C, today's study (`StudyConfig()`'s grid and thresholds).
* ``look-at``: Felton et al.'s generator and success rule as SamFlt/dlvs has them
  (`inference/pose_generators.py`, `inference/post_run_operations.py`, commit 1d21e8e8);
  ``look-at-strict`` is the same with r < 1° where dlvs writes ``eer < 1.0`` on radians.
* ``visp``: ViSP's photometric servoing example (photometricVisualServoing.cpp), its start's
  displacement scaled by seeded factors in [0.5, 2].
* ``random-6dof``: seeded 6-dof starts by displacement bins, to draw rate against distance.
* ``v-d``: the paper's Section V-D, five boxes on a table (`experiment v-d`), seeded starts.

Poses are cMo (the object frame in the camera frame, ViSP's convention: z forward).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from ... import checks
from ...camera import Camera
from ...sim import pose
from ...sim.se3 import pose_error
from ..study.config import StudyConfig
from .protocol_starts import Start, look_at_starts, random_6dof_starts, vc_starts, vd_starts, visp_starts

ProtocolName = Literal["v-c", "look-at", "look-at-strict", "visp", "random-6dof", "v-d"]
PROTOCOL: checks.Choice[ProtocolName] = checks.Choice("protocol", ProtocolName)


@dataclass(frozen=True, eq=False)
class Protocol:
    """A protocol: the `camera`, the desired pose `cdMo` (4x4), the law's depth `depth` (Z*,
    m), `dof`, `gain`, `dt` (s), `iterations`, the `scene` it is defined on (None: any of the
    benchmark's planar scenes) and the `plane_width` (m) its numbers imply (None: the
    scene's own), `velocity_limits` (m/s, rad/s; None: none), its `source` and `notes`.
    `starts(count, seed)` draws the starts, `success(...)` is its rule.

    >>> p = PROTOCOLS["look-at"]
    >>> p.depth, p.dof, p.gain, p.iterations
    (0.6, 6, 0.5, 1500)
    >>> [round(s.translation_m, 3) for s in p.starts(2, seed=41)]
    [0.384, 0.773]
    >>> p.success(p.starts(1)[0].cMo, p.cdMo)
    True
    """

    name: ProtocolName
    source: str
    camera: Camera
    cdMo: np.ndarray
    depth: float
    dof: Literal[4, 6]
    gain: float
    dt: float
    iterations: int
    default_count: int
    draw: Callable[[np.ndarray, int, int], list[Start]] = field(repr=False)
    rule: Callable[[Protocol, np.ndarray, np.ndarray, float | None], bool] = field(repr=False)
    scene: str | None = None
    plane_width: float | None = None
    velocity_limits: tuple[float, float] | None = None
    notes: tuple[str, ...] = ()

    def starts(self, count: int | None = None, seed: int = 0) -> list[Start]:
        """The protocol's seeded starts.

        Parameters
        ----------
        count : int or None
            How many (None: `default_count`; v-c takes only its grid's size, random-6dof a
            multiple of its 4 bins).
        seed : int
            The seed (>= 0): the same seed gives the same starts. v-c's grid has none.

        Returns
        -------
        list of Start
            The start poses cMo, each with its label and displacement from `cdMo`.

        Raises
        ------
        TypeError, ValueError
            A count or seed that is not an integer, or out of range (the message names it).

        Examples
        --------
        >>> [s.label for s in PROTOCOLS["random-6dof"].starts(4, seed=1)]
        ['0-2 cm', '2-5 cm', '5-10 cm', '10-20 cm']
        """
        n = self.default_count if count is None else checks.integer("count", count, minimum=1)
        return self.draw(self.cdMo, n, checks.integer("seed", seed, minimum=0))

    def success(self, cMo_start: np.ndarray, cMo_end: np.ndarray, final_ssd: float | None = None) -> bool:
        """Whether a run succeeded by this protocol's rule (docs/benchmark.md, "Protocols").

        Parameters
        ----------
        cMo_start, cMo_end : ndarray
            The 4x4 poses at the start and at the end of the run.
        final_ssd : float or None
            The final SSD (app.output.ssd: mean per pixel, 0-255 scale) for the protocols
            whose rule has an image term (v-c: < 1; visp: ViSP's stop test); None leaves it
            out, and the other protocols ignore it.

        Returns
        -------
        bool

        Examples
        --------
        >>> p = PROTOCOLS["v-c"]
        >>> p.success(p.starts()[0].cMo, pose((0.0, 0.0, 1.8005)), final_ssd=0.2)
        True
        >>> p.success(p.starts()[0].cMo, pose((0.0, 0.0, 1.8015)))
        False
        """
        for name, M in (("cMo_start", cMo_start), ("cMo_end", cMo_end)):
            if np.shape(M) != (4, 4) or not np.all(np.isfinite(M)):
                raise ValueError(f"{name} must be a finite 4x4 pose, got shape {np.shape(M)}")
        if final_ssd is not None:
            checks.real("final_ssd", final_ssd, non_negative=True)
        return self.rule(self, np.asarray(cMo_start, float), np.asarray(cMo_end, float), final_ssd)


def protocol(name: str) -> Protocol:
    """The protocol called `name`.

    Parameters
    ----------
    name : str
        One of PROTOCOLS' names.

    Returns
    -------
    Protocol

    Raises
    ------
    ValueError
        An unknown name (the message lists the choices).

    Examples
    --------
    >>> protocol("visp").camera.px
    870.0
    """
    return PROTOCOLS[PROTOCOL(name)]


# --- v-c: the paper's Section V-C, today's study ----------------------------------------

_VC = StudyConfig()


def _vc_rule(p: Protocol, start: np.ndarray, end: np.ndarray, final_ssd: float | None) -> bool:
    t, r = pose_error(end, p.cdMo)
    return t < _VC.t_max_m and r < _VC.r_max_deg and (final_ssd is None or final_ssd < _VC.ssd_max)


# --- look-at: Felton et al., as dlvs has them ----------------------------------------------


def _look_at_rule(p: Protocol, start: np.ndarray, end: np.ndarray, final_ssd: float | None) -> bool:
    """GeneratePoseErrorStats.has_converged, with r in radians as dlvs computes it; the strict
    variant reads its 1.0 as 1°."""
    ts, rs = pose_error(start, p.cdMo)
    te, re = pose_error(end, p.cdMo)
    rs, re = math.radians(rs), math.radians(re)
    r_max = math.radians(1.0) if p.name == "look-at-strict" else 1.0
    return (te / max(ts, 1e-4) < 0.1 and re / max(rs, 1e-4) < 0.1) or (te < 0.01 and re < r_max)


# --- visp: ViSP's photometric example, its displacement scaled -----------------------------

#: ViSP's stop test, ‖e‖² = sumSquare() <= 1e4 on 0-255 over its 66 000 interior pixels (border
#: 10 of 320x240), as a mean per pixel, app.output.ssd's scale.
VISP_STOP_SSD = 1e4 / 66000


def _pose_rule(p: Protocol, start: np.ndarray, end: np.ndarray, final_ssd: float | None) -> bool:
    """t < 1 mm and r < 1°, and for visp the example's stop test when final_ssd is given."""
    t, r = pose_error(end, p.cdMo)
    return t < 1e-3 and r < 1.0 and (p.name != "visp" or final_ssd is None or final_ssd <= VISP_STOP_SSD)


# --- the registry --------------------------------------------------------------------------

_LOOK_AT = Protocol(
    "look-at",
    "SamFlt/dlvs 1d21e8e8: inference/pose_generators.py (look_at), post_run_operations.py (has_converged)",
    Camera(234, 234, 300.0, 300.0, 124.0, 114.0),
    pose((0.0, 0.0, 0.6)),
    0.6,
    6,
    0.5,
    1.0,
    1500,
    500,
    look_at_starts,
    _look_at_rule,
    plane_width=0.8,
    notes=(
        "dlvs's plane: 0.8 m x 0.6 m (half-widths 0.4, 0.3) at z = 0; seeds: numpy 41 (the starts), generator 8191",
        "px = 300 renders in dlvs; its interaction matrices use px = 570 (default_parameters.yaml)",
        "dt = 1: dlvs's generator integrates gain * v per iteration (its C++ is not public)",
    ),
)
PROTOCOLS: dict[str, Protocol] = {
    "v-c": Protocol(
        "v-c",
        "the paper's Section V-C, app.study.StudyConfig() (docs/study.md)",
        Camera.default(),
        pose((0.0, 0.0, _VC.desired_depth)),
        _VC.desired_depth,
        _VC.dof,
        _VC.gain,
        _VC.dt,
        _VC.iterations,
        _VC.grid**2 * len(_VC.depths),
        vc_starts,
        _vc_rule,
        notes=("final_ssd: app.output.ssd (mean per pixel, 0-255), below 1; seeds: none (a grid)",),
    ),
    "look-at": _LOOK_AT,
    "look-at-strict": replace(_LOOK_AT, name="look-at-strict"),
    "visp": Protocol(
        "visp",
        "ViSP 3.5 example/direct-visual-servoing/photometricVisualServoing.cpp (docs/visp.md)",
        Camera(320, 240, 870.0, 870.0, 160.0, 120.0),
        pose((0.0, 0.0, 1.0)),
        1.0,
        6,
        30.0,
        0.04,
        400,
        20,
        visp_starts,
        _pose_rule,
        scene="klimt",
        plane_width=0.6,
        velocity_limits=(0.2, 0.7),
        notes=("8-bit images; L at the current image; final_ssd: mean per pixel (0-255) <= 1e4 / 66000",),
    ),
    "random-6dof": Protocol(
        "random-6dof",
        "ours: the bench's photographs at the study's 1.8 m, starts in bins of displacement",
        Camera.default(),
        pose((0.0, 0.0, 1.8)),
        1.8,
        6,
        1.0,
        0.1,
        300,
        100,
        random_6dof_starts,
        _pose_rule,
    ),
    "v-d": Protocol(
        "v-d",
        "the paper's Section V-D, experiment v-d (app.experiments.paper)",
        Camera.default(),
        pose((0.0, 0.0, 0.5)),
        0.5,
        4,
        0.4,
        0.25,
        300,
        20,
        vd_starts,
        _pose_rule,
        scene="table",
        notes=("mean L, no depth estimation: Z* = 0.5 m everywhere",),
    ),
}
