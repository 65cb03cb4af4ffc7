"""Coarse-to-fine servoing: a sequence of servos on one desired image, each with a wider
basin and a less accurate optimum than the next, handing over one way.

    servo = pm.StagedServo.coarse_to_fine("mi", camera, desired, stages={"bins": (8, 16, 32, 64, 128)})

The rule: the stage in charge steps until its error norm falls below `switch_below` (for a
cost feature, its Newton decrement: it is near its own optimum), then the next stage takes
over, at the same image, and so on to the last, which stays. There is no hand-back: a coarse
stage's optimum is not the goal (mutual information on 8 Parzen bins peaks about 1.6 cm from
it on the bundled photograph, docs/methods.md), so a rule that could return to it would undo
the fine stages' work. PGM-VS's shrinking spread is the same pattern
(`coarse_to_fine("pgm", ..., stages={"spread": (8, 4, 2)})`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from . import checks
from .camera import Camera
from .features import FeatureName
from .servo import Servo
from .step import Status, Step


class StagedServo:
    """Servos `stages` (the same camera and desired image), coarse to fine; `switch_below`
    one threshold for every stage's error norm, or one per stage but the last. `stage` is
    the index of the one in charge; `stages_used` records it at each step."""

    def __init__(self, stages: Sequence[Servo], *, switch_below: float | Sequence[float]) -> None:
        self.stages = list(stages)
        if not self.stages or not all(isinstance(s, Servo) for s in self.stages):
            raise TypeError("StagedServo needs a non-empty sequence of Servo objects")
        if any(s.camera != self.stages[0].camera for s in self.stages):
            raise ValueError("the stages must use the same camera")
        n = len(self.stages) - 1
        if isinstance(switch_below, (int, float)):
            self.switch_below = [checks.real("switch_below", switch_below, positive=True)] * n
        else:
            self.switch_below = [checks.real("switch_below", v, positive=True) for v in switch_below]
            if len(self.switch_below) != n:
                raise ValueError(
                    f"switch_below needs one threshold per stage but the last ({n}), got {len(self.switch_below)}"
                )
        self.camera: Camera = self.stages[0].camera
        self.stage = 0
        self.stages_used: list[int] = []

    @property
    def feature(self) -> Any:
        """The feature of the stage in charge."""
        return self.stages[self.stage].feature

    @classmethod
    def coarse_to_fine(
        cls,
        name: FeatureName,
        camera: Camera,
        desired_image: np.ndarray,
        *,
        stages: Mapping[str, Sequence[Any]],
        switch_below: float | Sequence[float] = 0.01,
        **options: Any,
    ) -> StagedServo:
        """Stages `Servo.from_name(name, camera, desired_image, **options)`, one per value of
        the one option in `stages` (e.g. stages={"bins": (8, 16, 32, 64, 128)}); the other
        options, the law's too (gain, mu, interaction, ...), apply to every stage. The default
        `switch_below`, 0.01, is for MI's Newton decrement (measured: docs/methods.md)."""
        if len(stages) != 1:
            raise ValueError(f"stages must name exactly one option and its values, got {sorted(stages) or 'none'}")
        ((key, values),) = stages.items()
        if key in options:
            raise ValueError(f"{key} is given both in stages and as an option")
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) or len(values) < 1:
            raise ValueError(f"stages[{key!r}] must be a sequence of the stages' values, got {values!r}")
        return cls(
            [Servo.from_name(name, camera, desired_image, **options, **{key: v}) for v in values],
            switch_below=switch_below,
        )

    def step(self, image: np.ndarray, plane: tuple[float, float, float] | None = None) -> Step:
        """One step of the stage in charge, after handing over as long as the rule says."""
        while True:
            step = self.stages[self.stage].step(image, plane)
            last = self.stage + 1 == len(self.stages)
            if last or step.status != Status.OK or not step.error_norm < self.switch_below[self.stage]:
                self.stages_used.append(self.stage)
                return step
            self.stage += 1
