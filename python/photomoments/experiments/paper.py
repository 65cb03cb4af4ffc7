"""The paper's simulated experiments as data: a scene, a desired and a start pose, and the
servos to run from it. `runner.run_experiment` runs them."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..servo import Interaction
from ..weights import RadialWeight, Weight


@dataclass(frozen=True)
class Run:
    """One servo of an experiment: a label, the feature set (`features.from_name`'s names,
    with `weight`, `orientation`, `shift`) and the law's options; `true_depth` passes the true
    plane to the law at each step."""

    label: str
    features: str
    interaction: Interaction = "desired"
    gain: float = 1.0
    weight: Weight | None = None
    mu: float | None = None
    true_depth: bool = True
    orientation: str = "paper"
    shift: float | None = None


@dataclass(frozen=True)
class Setup:
    """An experiment: the bundled `scene` (plane width from scenes.SCENES unless
    `plane_width`), the desired pose fronto-parallel at `depth` (m), the start camera in the
    desired frame (t in m, Rxyz in degrees), the runs, and what the paper reports."""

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


EXPERIMENTS: dict[str, Setup] = {
    "iv-a": Setup(
        "iv-a",
        "IV-A: UWPM, 6 dof, target on a black surround, large displacement",
        "target",
        1.5,
        ((-1.0, 1.0, -1.0), (25.0, 10.0, 55.0)),
        (
            Run("UWPM", "uwpm6", interaction="current"),
            Run("luminance", "luminance", mu=0.01),
        ),
        iterations=300,
        paper="UWPM: exponential decrease, straight camera path; pure luminance diverges (final error ~1e9)",
        notes=(
            "the paper gives |t| = (1, 1, 1) m and R = (25, 10, 55) deg without signs; "
            "t = (-1, 1, -1) keeps the target in view",
        ),
    ),
    "v-a": Setup(
        "v-a",
        "V-A: WPM, 6 dof, content entering and leaving the view",
        "photo",
        1.0,
        ((0.01, -0.01, 0.02), (1.0, -1.0, 3.0)),
        (
            Run("WPM", "wpm6", interaction="current", gain=1.5, weight=RadialWeight(650.0)),
            Run("UWPM", "uwpm6", interaction="current", gain=1.5),
            Run("luminance", "luminance", gain=1.5, mu=0.01),
        ),
        iterations=200,
        paper="WPM converges; UWPM diverges after about 25 iterations; pure luminance diverges",
        notes=(
            "the paper does not give the V-A displacement; this small one makes content enter and leave the view",
            "the scene is matplotlib's sample photograph on a 1.6 m plane; WPM uses the paper's a = 650",
            "on the procedural texture (scenes.bundled_texture) WPM needs a = 1200: a = 650 leaves the scene there",
        ),
        plane_width=1.6,
    ),
    "v-b": Setup(
        "v-b",
        "V-B: WPM, 4 dof, 100 deg about the optical axis",
        "texture",
        1.0,
        ((0.05, 0.04, 0.25), (0.0, 0.0, 100.0)),
        (
            Run("WPM, the paper's alpha (mod pi)", "wpm4", interaction="mean", gain=2.0, true_depth=False),
            Run(
                "WPM, alpha over a full turn",
                "wpm4",
                interaction="mean",
                gain=2.0,
                true_depth=False,
                orientation="full-turn",
            ),
        ),
        iterations=800,
        dt=0.05,
        paper="converges to 0.29 deg and (-0.07, -0.48, 0.61) mm (mean L, Z* = 1, lambda = 2)",
        notes=(
            "both runs: the paper's configuration, a = 650, mean L, Z* = 1, lambda = 2",
            "alpha (eq. 33) is defined modulo pi: at the start its error reads +81.9 deg, not -98.1; the "
            "first velocity is then (2.7, -3.5, 23.6 m/s, 0, 0, 4.0 rad/s) and the camera leaves the scene",
            "alpha over a full turn (the third moment along the major axis picks the direction) reads "
            "-98.1 deg, the first velocity is (0.3, -0.4, -1.4, 0, 0, -3.1) and the camera reaches the pose",
        ),
    ),
}
