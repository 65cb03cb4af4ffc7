"""The loop's fused pass: where the law needs of an image only what the core can sum while it
renders it, render and measure in one Rust pass and step the law from the measurement, never
making the image (a PlanarScene with the exact renderer and no blur: `fused_source`).

* Unmasked moment features (WPM, UWPM, 6 dof): the moments, two rows at a time where the
  AVX-512 moment pass runs (`PlanarScene.moments`); with photometric="affine" also those of
  I², from the same render (rendered whole, then measured twice).
* Raw luminance, not robust, with L̂ at the desired image (interaction="desired", its default):
  g = L_I*ᵀ (I - I*) and Σ (I - I*)², row by row (features/projection.py).

A sensor that draws no noise (gain, offset, flicker, an occluder, quantization: its
`pixel_ops`) is applied to each row in the same pass (rust/pixel_ops.rs), with NumPy's
operations in NumPy's order.

The same bits as rendering then measuring (the same rows go through the same passes in the
same order: tests/test_fused.py), so a run's trajectory does not depend on the path. A sensor
that draws noise, an observer, a law that reads the images itself or a feature that needs the
pixels themselves keeps the image path.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..checks import Plane
from ..features import LuminanceFeature, MomentFeatures, TargetLost
from ..features.projection import LuminanceProjection
from ..servo import Servo
from ..step import Step
from .planar import FusedSource
from .sensor import PixelOps

#: A fused step: (cMo, the plane for the law or None, the sensor's PixelOps or None) -> Step.
FusedStep = Callable[[np.ndarray, "Plane | None", "PixelOps | None"], Step]


def fused_step(servo: Any, scene: Any) -> FusedStep | None:
    """A step at a pose cMo (with the scene's plane, or None; through a sensor's per-pixel
    operations, or none) that never makes the image, or None when the law, its feature or the
    scene cannot take that path."""
    # A Servo, not a subclass that reads the images itself in `step` (OccluderMaskServo).
    if not (isinstance(servo, Servo) and type(servo).step is Servo.step):
        return None
    feature: Any = servo.feature
    step_measurement = servo.step_measurement
    source = getattr(scene, "fused_source", None)
    if not (callable(source) and getattr(scene, "fusable", False)):
        return None
    if not getattr(feature, "fusable", False):
        return None
    camera, desired = servo.camera, servo.desired  # a Servo's camera is its feature's

    def _source(cMo: np.ndarray) -> FusedSource:
        src: FusedSource | None = source(camera, cMo)
        assert src is not None  # the scene is fusable
        return src

    if isinstance(feature, MomentFeatures):
        kernel = feature.engine._kernel
        squares = feature._squares._kernel if feature.photometric == "affine" else None

        def moments(cMo: np.ndarray, plane: Plane | None, ops: PixelOps | None) -> Step:
            mip, g, antialias, bias = _source(cMo)
            native = None if ops is None else ops.native()
            try:
                if squares is None:
                    m = kernel.plane_moments(mip, g, antialias, bias, native)
                    current = feature.measure_moments(m, reference=desired)
                else:  # photometric="affine": the moments of I² too, from the same render
                    m, n = kernel.plane_moments_and_squares(squares, mip, g, antialias, bias, native)
                    current = feature.measure_moments(m, reference=desired, squares=n)
            except TargetLost:
                current = None
            return step_measurement(current, plane)

        return moments
    if isinstance(feature, LuminanceFeature) and servo.interaction == "desired":
        native = feature._native(desired, servo.desired_plane)

        def luminance(cMo: np.ndarray, plane: Plane | None, ops: PixelOps | None) -> Step:
            mip, G, antialias, bias = _source(cMo)
            g, ssd = native.plane_project(mip, G, antialias, bias, None if ops is None else ops.native())
            return step_measurement(LuminanceProjection(g, ssd, native), plane)

        return luminance
    return None
