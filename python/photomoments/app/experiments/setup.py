"""What an experiment is: a scene, a desired and a start pose, and the servos (`Run`) to run
from it (`Setup`); each option checked when it is built. `paper.EXPERIMENTS` holds them."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ... import sim
from ...checks import Choice
from ...features import (
    FEATURE_NAME,
    INTERACTION,
    ORIENTATION,
    SHIFT_MODE,
    STENCIL,
    FeatureName,
    Interaction,
    Orientation,
    ShiftMode,
    ShiftRule,
    Stencil,
    check_shift,
)
from ...sim import pose
from ...sim.se3 import pose_thetau
from ...weights import Weight

StartFrame = Literal["cdMc", "cMo"]
#: A Run's features: a named set, or "pca", learnt from the example's views (visp_views).
RunFeatures = FeatureName | Literal["pca"]
START_FRAME: Choice[StartFrame] = Choice("start_frame", StartFrame)


@dataclass(frozen=True)
class Run:
    """One servo of an experiment: a label, the feature set (`features.from_name`'s names,
    with `weight`, `orientation`, `shift`, `shift_mode`; "dct" and "pca" with `components`,
    "pca" learnt from `views` of ViSP's mapping example, visp_views) and the law's options;
    `true_depth` passes the true plane to the law at each step; `mu_from` = (n, μ): from
    iteration n on, the damping is μ (ViSP's mapping example: 0.01, then 1e-4 from pass 50)."""

    label: str
    features: RunFeatures
    interaction: Interaction = "desired"
    gain: float = 1.0
    weight: Weight | None = None
    mu: float | None = None
    true_depth: bool = True
    orientation: Orientation = "paper"
    shift: float | ShiftRule = "paper"  # the paper's experiments use its features
    shift_mode: ShiftMode = "scaled"
    stencil: Stencil = "5-point"  # luminance, dct and pca
    components: int | None = None  # dct and pca
    views: int = 0  # pca: the learning views
    mu_from: tuple[int, float] | None = None

    def __post_init__(self) -> None:
        """Each option checked by the library's own check, before anything runs."""
        if self.features != "pca":
            FEATURE_NAME(self.features)
        elif self.views <= (self.components or 32):
            raise ValueError(f"a pca run needs more views than components, got {self.views}")
        INTERACTION(self.interaction)
        ORIENTATION(self.orientation)
        check_shift(self.shift)
        SHIFT_MODE(self.shift_mode)
        STENCIL(self.stencil)


@dataclass(frozen=True)
class Setup:
    """An experiment: the bundled `scene` (plane width from scenes.SCENES unless
    `plane_width`), the desired pose fronto-parallel at `depth` (m), the start (t in m, Rxyz
    in degrees; see start_pose), the runs, the sensor, and what the paper reports. `camera`
    (width, height, px, py, u0, v0; None: Camera.default()), `velocity_limits` (ViSP's
    simulated camera's) and `stop_below` (report the first iteration whose error norm is
    below it, as a stop test would stop there) serve ViSP's example."""

    name: str
    title: str
    scene: str
    depth: float
    start: tuple[tuple[float, float, float], tuple[float, float, float]]
    runs: tuple[Run, ...]
    iterations: int = 300
    dt: float = 0.1
    paper: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)
    plane_width: float | None = None
    sensor: str = "exact"
    start_frame: StartFrame = "cdMc"
    camera: tuple[int, int, float, float, float, float] | None = None
    velocity_limits: bool | tuple[float, float] = False
    stop_below: float | None = None
    plane_height: float | None = None

    def __post_init__(self) -> None:
        sim.sensor(self.sensor)  # a ValueError naming the sensor and the choices
        START_FRAME(self.start_frame)

    def start_pose(self, cdMo: np.ndarray) -> np.ndarray:
        """cMo at the start: `start` is the start camera in the desired frame (c*Mc, rotation
        Rxyz in degrees), or, with start_frame "cMo", cMo itself with the rotation as θu in
        degrees (ViSP's vpHomogeneousMatrix::buildFrom(tx, ty, tz, θux, θuy, θuz))."""
        if self.start_frame == "cMo":
            return pose_thetau(self.start[0], np.radians(self.start[1]))
        cMo: np.ndarray = np.linalg.inv(pose(*self.start)) @ cdMo
        return cMo
