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

A fused step is two halves, so that many runs can step together (sim/batch.py): `request`
says what the core must render and measure at a pose (a job of `_core.measure_planes`), and
`finish` steps the law from what it measured. One run sends one job a step; a batch sends
one job per run in one call, each job on its own thread: the same bits either way.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core, checks
from ..checks import Plane
from ..features import LuminanceFeature, MomentFeatures, PCAFeature, TargetLost
from ..features.mapping import MappingMeasurement
from ..features.projection import LuminanceProjection
from ..hybrid import HybridServo
from ..servo import Servo
from ..step import Step
from .planar import FusedSource
from .sensor import PixelOps

#: A job of `_core.measure_planes`: (kernel, squares' kernel, luminance feature, PCA-VS
#: feature, PCA's plane, texture, G, antialias, bias, ops), None where the pass does not need it.
Job = tuple[Any, Any, Any, Any, Any, Any, np.ndarray, bool, float, Any]
#: What a job measured: (moments, squares' moments, L_I*ᵀ (I − I*), SSD, PCA's s, PCA's L_s),
#: None where not asked.
Measured = tuple[Any, Any, Any, Any, Any, Any]


@dataclass(frozen=True)
class FusedStep:
    """A step at a pose that never makes the image: `request(cMo, plane, ops)` the job to
    measure (through the sensor's per-pixel operations, or none), then `finish(measured,
    plane)` the law's Step from what the job measured (with the same plane for the law, or
    None)."""

    request: Callable[[np.ndarray, Plane | None, PixelOps | None], Job]
    finish: Callable[[Measured, Plane | None], Step]


def measure(jobs: list[Job]) -> list[Measured]:
    """The core's fused passes of `jobs`, each on a thread of its pool (`_core.measure_planes`);
    a job whose pass raised raises its ValueError here."""
    out: list[Measured] = []
    for r in _core.measure_planes(jobs):
        if isinstance(r, str):
            raise ValueError(r)
        out.append(r)
    return out


def fused_step(servo: Any, scene: Any) -> FusedStep | None:
    """A step that never makes the image, or None when the law, its feature or the scene
    cannot take that path."""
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
    desired = servo.desired
    if isinstance(feature, PCAFeature):
        return _pca(servo, _source)
    if not getattr(feature, "fusable", False):
        return None

    if isinstance(feature, MomentFeatures):
        kernel = feature.engine._kernel
        squares = feature._squares._kernel if feature.photometric == "affine" else None  # the moments of I²

        def moments_job(cMo: np.ndarray, plane: Plane | None, ops: PixelOps | None) -> Job:
            return (kernel, squares, None, None, None, *_source(cMo), None if ops is None else ops.native())

        def moments(measured: Measured, plane: Plane | None) -> Step:
            m, n = measured[0], measured[1]
            try:
                current = feature.measure_moments(m, reference=desired, **({} if n is None else {"squares": n}))
            except TargetLost:
                current = None
            return step_measurement(current, plane)

        return FusedStep(moments_job, moments)
    if isinstance(feature, LuminanceFeature) and servo.interaction == "desired":
        native = feature._native(desired, servo.desired_plane)

        def luminance_job(cMo: np.ndarray, plane: Plane | None, ops: PixelOps | None) -> Job:
            return (None, None, native, None, None, *_source(cMo), None if ops is None else ops.native())

        def luminance(measured: Measured, plane: Plane | None) -> Step:
            return step_measurement(LuminanceProjection(measured[2], measured[3], native), plane)

        return FusedStep(luminance_job, luminance)
    return None


def _pca(servo: Servo, source: Callable[[np.ndarray], FusedSource]) -> FusedStep:
    """PCA-VS's fused step: the image rendered in the core and projected there, s (and L_s at
    the law's plane when L̂ is the current image's, as `measure_at` sums them), the images of
    a batch's runs that share the basis projected together (rust/python_batch.rs)."""
    feature = servo.feature
    assert isinstance(feature, PCAFeature)
    pca, at = feature._pca, servo.interaction != "desired"

    def job(cMo: np.ndarray, plane: Plane | None, ops: PixelOps | None) -> Job:
        pl = (feature.default_plane if plane is None else checks.plane(plane)) if at else None
        return (None, None, None, pca, pl, *source(cMo), None if ops is None else ops.native())

    def step(measured: Measured, plane: Plane | None) -> Step:
        s, L = measured[4], measured[5]
        pl = feature.default_plane if plane is None else checks.plane(plane)
        return servo.step_measurement(MappingMeasurement(s, None, (pl, L) if at else None), plane)

    return FusedStep(job, step)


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
    asked: list[Job] = []  # the last job: the moments' phase renders luminance only if it hands over

    def job(cMo: np.ndarray, plane: Plane | None, ops: PixelOps | None) -> Job:
        # luminance drives (phase 1): its sums and the moments from one render
        lum = native if servo.phase == 1 else None
        asked[:] = [(kernel, None, lum, None, None, *source(cMo), None if ops is None else ops.native())]
        return asked[0]

    def step(measured: Measured, plane: Plane | None) -> Step:
        m, _, gl, ssd, _, _ = measured
        if gl is not None:
            luminance = lambda: LuminanceProjection(gl, ssd, native)  # noqa: E731
        else:

            def luminance() -> LuminanceProjection:
                mip, g, antialias, bias, o = asked[0][5:]
                return LuminanceProjection(*native.plane_project(mip, g, antialias, bias, o), native)

        try:
            current = fm.measure_moments(m, reference=first.desired)
        except TargetLost:
            current = None
        return servo.step_measurement(current, luminance, plane)

    return FusedStep(job, step)
