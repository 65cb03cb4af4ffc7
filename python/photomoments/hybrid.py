"""The strategy the paper proposes at the end of V-E: photometric moments while the error is
large (their convergence domain), pure luminance near the goal (its accuracy).

    moments = pm.Servo(pm.MomentFeatures(cam, dof=6, depth=Z), desired)
    luminance = pm.Servo(pm.LuminanceFeature(cam, depth=Z), desired, mu=0.0)
    servo = pm.HybridServo(moments, luminance, switch_below=1e-3)

The switch rule, on the moment features' error norm ‖e_m‖ (measured at every step, whichever
law drives): start on the moments; hand over to luminance when ‖e_m‖ < `switch_below`; hand
back to the moments only if ‖e_m‖ rises above `switch_back_above` (10x by default) or the
luminance law fails. The gap between the two bounds is the hysteresis that keeps noise from
switching the law back and forth.

`hand_back="residual"` guards the hand-back with the luminance law's own residual instead:
once luminance drives, only its failure, or its residual rising above `residual_factor` (2)
times the smallest it has been since the hand-over, gives the moments back the law. An
occluder or a change of light biases the moments (they settle away from the pose, at a small
‖e_m‖, and their error grows again as luminance moves on to the pose): with the moments'
rule the law would hand back there; with the residual's it does not (docs/features.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Literal

import numpy as np

from . import checks
from .features import Measurement
from .servo import Servo
from .step import Status, Step

#: What hands the law back from luminance to the moments (HybridServo).
HandBack = Literal["moments", "residual"]
HAND_BACK: checks.Choice[HandBack] = checks.Choice("hand_back", HandBack)


class HybridServo:
    """Two servos on the same desired image, `first` (moments) then `second` (luminance).
    `step` returns the first law's error (so a run's errors stay comparable) and the
    velocity of the law in charge; `phases` records which one it was at each step (0 or 1)."""

    def __init__(
        self,
        first: Servo,
        second: Servo,
        *,
        switch_below: float,
        switch_back_above: float | None = None,
        hand_back: HandBack = "moments",
        residual_factor: float = 2.0,
    ):
        if not (isinstance(first, Servo) and isinstance(second, Servo)):
            raise TypeError("HybridServo needs two Servo objects")
        if first.camera != second.camera:
            raise ValueError("the two servos must use the same camera")
        self.first, self.second = first, second
        self.switch_below = checks.real("switch_below", switch_below, positive=True)
        back = 10.0 * self.switch_below if switch_back_above is None else switch_back_above
        self.switch_back_above = checks.real("switch_back_above", back, positive=True)
        if not self.switch_back_above > self.switch_below:
            raise ValueError(
                f"switch_back_above ({self.switch_back_above:g}) must exceed switch_below ({self.switch_below:g}): "
                "the gap keeps the law from switching back and forth"
            )
        self.hand_back: HandBack = HAND_BACK(hand_back)
        self.residual_factor = checks.real("residual_factor", residual_factor, positive=True)
        if not self.residual_factor > 1:
            raise ValueError(
                f"residual_factor must exceed 1 (the residual's growth that hands back), got {residual_factor}"
            )
        self.camera = first.camera
        self.feature = first.feature
        self.phase = 0
        self.phases: list[int] = []
        self._best_residual = math.inf  # the luminance residual's least since the hand-over

    def step(self, image: np.ndarray, plane: tuple[float, float, float] | None = None) -> Step:
        """One step of the law in charge, after the switch rule has read ‖e_m‖."""
        return self._step(lambda: self.first.step(image, plane), lambda: self.second.step(image, plane))

    def step_measurement(
        self,
        moments: Measurement | None,
        luminance: Callable[[], Measurement],
        plane: tuple[float, float, float] | None = None,
    ) -> Step:
        """`step` from the measurements of the current image: the first law's (None: nothing
        measured, status "lost"), and a callable that gives the second law's, called only when
        that law steps (sim.simulate's fused pass measures it then)."""
        return self._step(
            lambda: self.first.step_measurement(moments, plane),
            lambda: self.second.step_measurement(luminance(), plane),
        )

    def _step(self, first: Callable[[], Step], second: Callable[[], Step]) -> Step:
        m = first()
        norm = m.error_norm if m.status == Status.OK else math.inf
        if self.phase == 0 and norm < self.switch_below:
            self.phase, self._best_residual = 1, math.inf
        elif self.phase == 1 and self.hand_back == "moments" and not norm <= self.switch_back_above:
            self.phase = 0
        if self.phase == 1:
            lum = second()
            grown = self.hand_back == "residual" and not lum.error_norm <= self.residual_factor * self._best_residual
            if lum.status == Status.OK and not grown:
                self._best_residual = min(self._best_residual, lum.error_norm)
                self.phases.append(1)
                return Step(lum.velocity, m.error, m.error_norm, lum.status, m.features)
            self.phase = 0  # the luminance law failed or its residual grew: the moments take over again
        self.phases.append(0)
        return m
