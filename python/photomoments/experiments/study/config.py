"""The V-C convergence study's configuration: what to run, checked before any worker starts."""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterator
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ...scenes import SCENES
from ...sim import RENDERERS, SENSORS

#: The methods of the study: the feature each one servos on (study.run builds them).
METHODS: tuple[str, ...] = ("wpm", "uwpm", "luminance")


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
    """

    methods: tuple[str, ...] = METHODS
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

    def __post_init__(self) -> None:
        object.__setattr__(self, "methods", tuple(self.methods))
        object.__setattr__(self, "depths", tuple(float(z) for z in self.depths))
        for m in self.methods:
            if m not in METHODS:
                raise StudyConfigError("methods", f"has an unknown method {m!r}: choose among {', '.join(METHODS)}")
        if not self.methods:
            raise StudyConfigError("methods", "must name at least one method")
        if self.texture_path is None:
            if self.scene not in SCENES:
                raise StudyConfigError("scene", f"must be one of {', '.join(SCENES)}, got {self.scene!r}")
            if self.plane_width is not None:
                raise StudyConfigError("plane_width", "goes with a texture file (a bundled scene has its own width)")
        elif self.plane_width is None:
            raise StudyConfigError("plane_width", "is needed with a texture file (the width of its plane in metres)")
        if self.renderer not in RENDERERS:
            raise StudyConfigError("renderer", f"must be one of {', '.join(RENDERERS)}, got {self.renderer!r}")
        if self.sensor not in SENSORS:
            raise StudyConfigError("sensor", f"must be one of {', '.join(SENSORS)}, got {self.sensor!r}")
        if self.dof not in (4, 6):
            raise StudyConfigError("dof", f"must be 4 or 6, got {self.dof}")
        for name in ("grid", "iterations"):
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

    def starts(self) -> Iterator[tuple[float, float, float]]:
        """The start positions (x, y, depth) in metres, depth by depth, then y, then x."""
        xs = np.linspace(-self.span, self.span, self.grid) if self.grid > 1 else np.array([0.0])
        for z in self.depths:
            for y in xs:
                for x in xs:
                    yield (float(x), float(y), float(z))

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
