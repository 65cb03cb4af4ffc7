"""The loop's fused pass: where the law needs only an image's moments and the scene can
give them without the image (a PlanarScene with the exact renderer and no blur), render and
measure in one Rust pass, two rows at a time, and step the law from the measurement.

The same bits as rendering then measuring (the same rows go through the same moment pass in
the same order: tests/test_fused.py), so a run's trajectory does not depend on the path. It
skips the image's 2.5 MB write and read and its NumPy allocation; a sensor, an observer or a
feature that needs the pixels themselves (luminance, a mask, photometric="affine") keeps the
image path.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..checks import Plane
from ..features import MomentFeatures, TargetLost
from ..step import Step

FusedStep = Callable[[np.ndarray, "Plane | None"], Step]


def fused_step(servo: Any, scene: Any) -> FusedStep | None:
    """A step at a pose cMo (with the scene's plane, or None) that never makes the image, or
    None when the law, its feature or the scene cannot take that path."""
    feature = getattr(servo, "feature", None)
    step_measurement = getattr(servo, "step_measurement", None)
    moments = getattr(scene, "moments", None)
    if not (
        isinstance(feature, MomentFeatures) and feature.fusable and callable(step_measurement) and callable(moments)
    ):
        return None
    if feature.camera is not servo.camera and feature.camera != servo.camera:
        return None
    engine, desired = feature.engine, servo.desired

    def step(cMo: np.ndarray, plane: Plane | None) -> Step:
        try:
            current = feature.measure_moments(moments(engine, cMo), reference=desired)
        except TargetLost:
            current = None
        result: Step = step_measurement(current, plane)
        return result

    return step
