"""The loop's fused pass: where the law needs of an image only what the core can sum while it
renders it, render and measure in one Rust pass and step the law from the measurement, never
making the image (a PlanarScene with the exact renderer and no blur: `fused_source`).

* Unmasked moment features (WPM, UWPM, 6 dof): the moments, two rows at a time where the
  AVX-512 moment pass runs (`PlanarScene.moments`); with photometric="affine" also those of
  I², from the same render (rendered whole, then measured twice).
* Raw luminance, not robust, with L̂ at the desired image (interaction="desired", its default):
  g = L_I*ᵀ (I - I*) and Σ (I - I*)², row by row (features/projection.py).

* The hybrid law (moments, then luminance at L*): the moments of each image while the moments
  drive, the moments and the luminance sums of one render while luminance drives (rendered
  whole, then measured twice), and a second fused render for luminance at the step the law
  hands over.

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
from ..hybrid import HybridServo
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
    source = getattr(scene, "fused_source", None)
    if not (callable(source) and getattr(scene, "fusable", False)):
        return None
    camera = servo.camera

    def _source(cMo: np.ndarray) -> FusedSource:
        src: FusedSource | None = source(camera, cMo)
        assert src is not None  # the scene is fusable
        return src

    if isinstance(servo, HybridServo) and type(servo).step is HybridServo.step:
        return _hybrid(servo, _source)
    if not (isinstance(servo, Servo) and _plain(servo)):
        return None
    feature: Any = servo.feature
    step_measurement = servo.step_measurement
    if not getattr(feature, "fusable", False):
        return None
    desired = servo.desired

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


def _plain(servo: Any) -> bool:
    """A Servo, not a subclass that reads the images itself in `step` (OccluderMaskServo)."""
    return isinstance(servo, Servo) and type(servo).step is Servo.step


def _hybrid(servo: HybridServo, source: Callable[[np.ndarray], FusedSource]) -> FusedStep | None:
    """The hybrid's fused step: raw unmasked moments first, raw luminance at L* second."""
    first, second = servo.first, servo.second
    fm, fl = first.feature, second.feature
    if not (_plain(first) and isinstance(fm, MomentFeatures) and fm.fusable and fm.photometric == "raw"):
        return None
    if not (_plain(second) and isinstance(fl, LuminanceFeature) and fl.fusable and second.interaction == "desired"):
        return None
    kernel = fm.engine._kernel
    native = fl._native(second.desired, second.desired_plane)

    def step(cMo: np.ndarray, plane: Plane | None, ops: PixelOps | None) -> Step:
        mip, g, antialias, bias = source(cMo)
        o = None if ops is None else ops.native()
        if servo.phase == 1:  # luminance drives: its sums and the moments from one render
            m, gl, ssd = kernel.plane_moments_and_luminance(native, mip, g, antialias, bias, o)
            luminance = lambda: LuminanceProjection(gl, ssd, native)  # noqa: E731
        else:  # the moments drive: luminance is rendered only if the law hands over now
            m = kernel.plane_moments(mip, g, antialias, bias, o)

            def luminance() -> LuminanceProjection:
                return LuminanceProjection(*native.plane_project(mip, g, antialias, bias, o), native)

        try:
            current = fm.measure_moments(m, reference=first.desired)
        except TargetLost:
            current = None
        return servo.step_measurement(current, luminance, plane)

    return step
