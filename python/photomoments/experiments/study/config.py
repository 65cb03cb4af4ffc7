"""The V-C convergence study's configuration: what to run, checked before any worker starts."""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ...scenes import SCENES
from ...sim import RENDERERS, SENSORS, pose

Start = tuple[float, float, float, float, float, float]

#: The methods of the study: the feature each one servos on (study.run builds them); hybrid is
#: WPM, then luminance near the goal (HybridServo).
METHODS: tuple[str, ...] = ("wpm", "uwpm", "luminance", "hybrid")
DEFAULT_METHODS: tuple[str, ...] = ("wpm", "uwpm", "luminance")
#: How a run counts as converged: the paper's (‖e‖ below the threshold too) or the pose alone
#: (SSD and pose error: what a noisy sensor allows).
CRITERIA: tuple[str, ...] = ("paper", "pose")
STARTS: tuple[str, ...] = ("grid", "random")


class StudyConfigError(ValueError):
    """A study option out of range; `option` names the StudyConfig field."""

    def __init__(self, option: str, reason: str) -> None:
        super().__init__(f"{option} {reason}")
        self.option = option
        self.reason = reason


@dataclass(frozen=True)
class StudyConfig:
    """Section V-C: the desired pose fronto-parallel at `desired_depth` (m); starts at each of
    `depths` on a `grid` x `grid` lattice of x, y in [-span, span] m, turned by `rotation_deg`
    about the optical axis; L̂ = L_s(s*, Ẑ*); `iterations` of `dt` s at `gain`. A run
    converges when ‖e‖ < `threshold` (moment features), the final SSD (0-255 scale) is below
    `ssd_max` and the pose is within `t_max_m` and `r_max_deg`.

    The scene is the bundled `scene`, or an image file `texture_path` on a plane
    `plane_width` m wide; `blur` (image pixels) models the optics; `surround` lets a plane
    that does not fill the view show its black surround. `a` is the radial weight of WPM.
    `renderer` ("exact" or "opencv") renders the scene, `sensor` (a name of sim.SENSORS)
    captures each image; `velocity_limits` applies ViSP's simulated camera's (0.2 m/s,
    0.7 rad/s) to every velocity.

    Beyond V-C: `starts="random"` draws `random_starts` starts (seeded by `seed`), each
    displaced from the desired pose by up to `max_offset_m` per axis, `max_tilt_deg` about x
    and y and `max_turn_deg` about z (what a 6-dof study needs). `orientation`, `shift` and
    `shift_mode` are
    the moment features' options; `intensity_scale` multiplies the scene's intensities (the
    paper's 6-dof features depend on it). `criterion="pose"` judges by SSD and pose alone.
    Robustness: `lighting_gain` and `lighting_offset` change the current images only (not the
    desired one); `occlusion` hides that fraction of each current image under a grey patch,
    placed at random for each run. `hybrid_switch` is the moment error below which the hybrid
    hands over to luminance (1e-3: on V-C's photograph at 1.8 m, 1e-2 is crossed while the
    camera is still 0.3 m away, as the moment error dips; docs/features.md).
    """

    methods: tuple[str, ...] = DEFAULT_METHODS
    scene: str = "blocks"
    texture_path: str | None = None
    plane_width: float | None = None
    dof: int = 4
    gain: float = 1.0
    a: float = 650.0
    grid: int = 9
    depths: tuple[float, ...] = (1.8, 1.9, 2.0)
    desired_depth: float = 1.8
    span: float = 0.2
    rotation_deg: float = 25.0
    iterations: int = 300
    dt: float = 0.1
    threshold: float = 1e-10
    ssd_max: float = 1.0
    t_max_m: float = 1e-3
    r_max_deg: float = 1.0
    blur: float = 0.0
    surround: bool = False
    renderer: str = "exact"
    sensor: str = "exact"
    velocity_limits: bool = False
    starts: str = "grid"
    random_starts: int = 20
    seed: int = 0
    max_offset_m: float = 0.05
    max_tilt_deg: float = 4.0
    max_turn_deg: float = 10.0
    orientation: str = "paper"
    shift: float | str = "auto"
    shift_mode: str = "scaled"
    intensity_scale: float = 1.0
    criterion: str = "paper"
    lighting_gain: float = 1.0
    lighting_offset: float = 0.0
    occlusion: float = 0.0
    hybrid_switch: float = 1e-3

    def __post_init__(self) -> None:
        object.__setattr__(self, "methods", tuple(self.methods))
        object.__setattr__(self, "depths", tuple(float(z) for z in self.depths))
        for m in self.methods:
            if m not in METHODS:
                raise StudyConfigError("methods", f"has an unknown method {m!r}: choose among {', '.join(METHODS)}")
        if not self.methods:
            raise StudyConfigError("methods", "must name at least one method")
        if self.texture_path is None:
            planar = [k for k, v in SCENES.items() if v.builder is None]
            if self.scene not in planar:
                raise StudyConfigError("scene", f"must be one of {', '.join(planar)}, got {self.scene!r}")
            if self.plane_width is not None:
                raise StudyConfigError("plane_width", "goes with a texture file (a bundled scene has its own width)")
        elif self.plane_width is None:
            raise StudyConfigError("plane_width", "is needed with a texture file (the width of its plane in metres)")
        if self.renderer not in RENDERERS:
            raise StudyConfigError("renderer", f"must be one of {', '.join(RENDERERS)}, got {self.renderer!r}")
        if self.sensor not in SENSORS:
            raise StudyConfigError("sensor", f"must be one of {', '.join(SENSORS)}, got {self.sensor!r}")
        for name, choices in (
            ("starts", STARTS),
            ("criterion", CRITERIA),
            ("orientation", ("paper", "full-turn")),
            ("shift_mode", ("scaled", "fixed")),
        ):
            if getattr(self, name) not in choices:
                raise StudyConfigError(name, f"must be one of {', '.join(choices)}, got {getattr(self, name)!r}")
        if isinstance(self.shift, str):
            if self.shift not in ("auto", "paper"):
                raise StudyConfigError("shift", f"must be auto, paper or a length, got {self.shift!r}")
            if self.shift == "paper" and self.shift_mode == "fixed":
                raise StudyConfigError("shift_mode", "fixed needs a length (--shift auto or a number), not paper")
        else:
            _check("shift", self.shift, positive=True)
        for name in ("intensity_scale", "lighting_gain", "hybrid_switch"):
            _check(name, getattr(self, name), positive=True)
        for name in ("max_offset_m", "max_tilt_deg", "max_turn_deg", "seed"):
            _check(name, getattr(self, name), positive=False)
        _check("lighting_offset", abs(self.lighting_offset), positive=False)
        if not (0 <= self.occlusion < 1):
            raise StudyConfigError("occlusion", f"must be a fraction in [0, 1), got {self.occlusion}")
        if self.dof not in (4, 6):
            raise StudyConfigError("dof", f"must be 4 or 6, got {self.dof}")
        for name in ("grid", "iterations", "random_starts"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < 1:
                raise StudyConfigError(name, f"must be an integer >= 1, got {v!r}")
        positive = ("gain", "dt", "desired_depth", "ssd_max", "t_max_m", "r_max_deg")
        for name in positive + (("plane_width",) if self.plane_width is not None else ()):
            _check(name, getattr(self, name), positive=True)
        for name in ("a", "blur", "threshold", "span"):
            _check(name, getattr(self, name), positive=False)
        _check("rotation_deg", abs(self.rotation_deg), positive=False)
        if not self.depths or not all(math.isfinite(z) and z > 0 for z in self.depths):
            raise StudyConfigError("depths", f"must be finite and > 0, got {self.depths}")

    def start_poses(self) -> Iterator[Start]:
        """The starts: for the grid, (x, y, depth) of the object in the camera frame and the
        turn (0, 0, rotation_deg), depth by depth, then y, then x; for random starts, the start
        camera in the desired camera's frame, (t in m, Rxyz in degrees)."""
        if self.starts == "random":
            rng = np.random.default_rng(self.seed)
            for _ in range(self.random_starts):
                t = rng.uniform(-self.max_offset_m, self.max_offset_m, 3)
                tilt = rng.uniform(-self.max_tilt_deg, self.max_tilt_deg, 2)
                turn = rng.uniform(-self.max_turn_deg, self.max_turn_deg)
                yield (float(t[0]), float(t[1]), float(t[2]), float(tilt[0]), float(tilt[1]), float(turn))
            return
        xs = np.linspace(-self.span, self.span, self.grid) if self.grid > 1 else np.array([0.0])
        for z in self.depths:
            for y in xs:
                for x in xs:
                    yield (float(x), float(y), float(z), 0.0, 0.0, self.rotation_deg)

    def start_pose(self, start: Start) -> np.ndarray:
        """cMo of a start (see start_poses)."""
        x, y, z, rx, ry, rz = start
        if self.starts == "random":
            return np.linalg.inv(pose((x, y, z), (rx, ry, rz))) @ pose((0, 0, self.desired_depth))
        return pose((x, y, z), (rx, ry, rz))

    def as_dict(self) -> dict[str, Any]:
        """The configuration as JSON-ready values (config.json)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


def _check(name: str, value: float, *, positive: bool) -> None:
    if not (
        isinstance(value, numbers.Real)
        and not isinstance(value, bool)
        and math.isfinite(value)
        and (value > 0 if positive else value >= 0)
    ):
        raise StudyConfigError(name, f"must be finite and {'>' if positive else '>='} 0, got {value}")
