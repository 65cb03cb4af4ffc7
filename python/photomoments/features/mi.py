"""Mutual-information visual servoing (A. Dame, E. Marchand, "Mutual information-based visual
servoing", IEEE T-RO 2011): the law maximises the mutual information between the desired
image I* and the current image I, estimated with B-spline Parzen histograms as ViSP's MI
template tracker estimates it (`vpTemplateTrackerMI`: quadratic B-spline φ, intensities
mapped to ε = (Nc − 1)(I − lo)/(hi − lo) on Nc bins),

    p(r, t) = (1/N) Σ_x φ(ε*(x) + 1 − r) φ(ε(x) + 1 − t),   MI = Σ_rt p log(p / (p_r p_t)),

with its gradient and Hessian in the camera velocity through L_I = −∇Iᵀ L_x of the current
image (rust/mi.rs holds the formulas). MI has no error vector and its optimum is not zero:
this is a `CostFeature`, c = −MI, which `Servo` minimises by Newton steps with the Hessian at
the desired image (Dame & Marchand's choice, the default `interaction="desired"`).

Measured (docs/methods.md): the Parzen estimate's optimum is not exactly at the desired pose
(its bins are fixed, so MI is not invariant to a small change of intensities): on the bundled
photograph at 320x240 the Newton step at I = I* is 2.1 cm with ViSP's 8 bins, 6.1 mm with 16,
1.8 mm with 32 and 0.41 mm with 64: a factor 3.5 to 4.3 per doubling, while the basin shrinks
(from 12 seeded starts of up to 5 cm, 4 deg and 10 deg, 300 iterations: 8 and 16 bins bring
all 12 to their own optimum, 1.6 cm and 5.5 mm from the pose; 32 bins 6 of 12 within 2 mm; 64
bins 1 of 12). The default, 16 bins, is the best single level measured; `StagedServo`
(staged.py) runs 8, 16, 32 then 64 bins and brings all 12 within 0.4 mm.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .. import _core, checks
from ..camera import Camera
from ..checks import Plane
from ..image import as_image, describe_non_finite
from .base import Cost, CostFeature, Dof, Measurement
from .dense import STENCIL, Stencil, _guarded, check_border

#: Which terms of MI's Hessian the law uses: "full", the exact Hessian with ∂²I/∂v²
#: neglected; "second-order", the φ'' term alone (ViSP's tracker's default, HESSIAN_NEW).
HessianTerms = Literal["full", "second-order"]
HESSIAN_TERMS: checks.Choice[HessianTerms] = checks.Choice("hessian", HessianTerms)


class MIMeasurement(Measurement):
    """An image measured by the MI feature: `s` the image (validated), `reference` the desired
    measurement it was measured against (None for a desired one), and for a desired one its
    native histograms (`native`) and the intensity range its bins cover (`value_range`)."""

    def __init__(self, image: np.ndarray, reference: MIMeasurement | None) -> None:
        self.s = image
        self.reference = reference
        self.native: _core.MutualInformation | None = None
        self.value_range: tuple[float, float] = (0.0, 0.0)


class MutualInformationFeature(CostFeature):
    """Mutual information between the current and desired images on `bins` Parzen bins over
    the pixels `border` or more from the edge (at least the gradient `stencil`'s reach).
    `value_range` (low, high): the intensities the bins cover (None: the desired image's
    interior minimum and maximum; values outside are clipped and carry no gradient).
    `hessian`: HESSIAN_TERMS. `dof` 6 or 4 (vx, vy, vz, ωz); `depth` (m) sets the default
    plane (0, 0, 1/Z*). `Step.error` of an MI servo is the Newton decrement δ (δ²/2 is the
    cost decrease left to the quadratic model), and `Step.features` the cost −MI (nats).

    >>> cam = Camera(width=160, height=120, px=200.0, py=200.0, u0=80.0, v0=60.0)
    >>> f = MutualInformationFeature(cam)
    >>> f
    MutualInformationFeature(bins=16, border=10, dof=6, depth=1)
    >>> yy, xx = np.mgrid[0:120, 0:160]
    >>> img = 128 + 100 * np.sin(xx / 9.0) * np.cos(yy / 7.0)
    >>> m = f.measure(img)
    >>> c = f.cost(m, m)  # at the goal image: MI is the Parzen entropy of I* there
    >>> bool(c.value < 0), c.gradient.shape, c.hessian.shape
    (True, (6,), (6, 6))
    """

    names = ("Newton decrement",)

    def __init__(
        self,
        camera: Camera,
        *,
        bins: int = 16,
        border: int = 10,
        dof: Dof = 6,
        depth: float = 1.0,
        value_range: tuple[float, float] | None = None,
        hessian: HessianTerms = "full",
        stencil: Stencil = "5-point",
    ) -> None:
        self._set_camera(camera, dof, depth)
        self.bins = checks.integer("bins", bins, minimum=2)
        if self.bins > 256:
            raise ValueError(f"bins must be at most 256, got {self.bins}")
        self.stencil: Stencil = STENCIL(stencil)
        self.border = check_border(camera, border, self.stencil)
        self.hessian: HessianTerms = HESSIAN_TERMS(hessian)
        self.value_range = None if value_range is None else _range(value_range)

    def __repr__(self) -> str:
        extra = "" if self.value_range is None else f", value_range={self.value_range}"
        extra += "" if self.hessian == "full" else f", hessian={self.hessian!r}"
        extra += "" if self.stencil == "5-point" else f", stencil={self.stencil!r}"
        head = f"bins={self.bins}, border={self.border}, dof={len(self.dof)}, depth={self.depth:g}"
        return f"MutualInformationFeature({head}{extra})"

    def measure(self, image: np.ndarray, *, reference: Measurement | None = None) -> MIMeasurement:
        """The image, validated; a desired one (no `reference`) also gets its histograms."""
        img = as_image(image, self.camera)
        if reference is not None:
            return MIMeasurement(img, _desired(reference))
        if msg := describe_non_finite(img):
            raise ValueError(msg)
        m = MIMeasurement(img, None)
        b = self.border
        inner = np.asarray(img[b:-b, b:-b], np.float64)
        lo, hi = (float(inner.min()), float(inner.max())) if self.value_range is None else self.value_range
        if not hi > lo:
            raise ValueError(
                f"the desired image is flat ({lo:g} everywhere inside the border): MI has nothing to measure"
            )
        c = self.camera
        m.native = _core.MutualInformation(
            c.width, c.height, c.px, c.py, c.u0, c.v0, img, b, self.bins, lo, hi, self.stencil
        )
        m.value_range = (lo, hi)
        return m

    def cost(
        self, current: Measurement, desired: Measurement, plane: Plane | None = None, *, hessian: bool = True
    ) -> Cost:
        """c = −MI(current, desired), ∇c and, with `hessian`, ∇²c (HESSIAN_TERMS `self.hessian`)."""
        if not isinstance(current, MIMeasurement):
            raise TypeError(f"current must be an MIMeasurement, got {type(current).__name__}")
        native = _desired(desired).native
        assert native is not None
        pl = self.default_plane if plane is None else checks.plane(plane)
        mi, grad, parts = _guarded(lambda: native.evaluate(current.s, pl, True, hessian), current.s)
        assert grad is not None
        H = None
        if parts is not None:
            second, rest = parts
            H = -(second + rest) if self.hessian == "full" else -second
        return Cost(value=-mi, gradient=-grad, hessian=H)

    def joint_histogram(self, current: Measurement, desired: Measurement) -> np.ndarray:
        """p(r, t) ((bins + 2)², rows the desired image's bins), for figures and checks."""
        native = _desired(desired).native
        assert native is not None
        return native.joint(current.s)


def _desired(m: Measurement) -> MIMeasurement:
    if not isinstance(m, MIMeasurement) or m.native is None:
        raise TypeError(f"desired must be a desired MIMeasurement (measured without reference), got {type(m).__name__}")
    return m


def _range(value_range: tuple[float, float]) -> tuple[float, float]:
    lo, hi = (checks.real("value_range", v) for v in value_range)
    if not hi > lo:
        raise ValueError(f"value_range must be (low, high) with low < high, got ({lo:g}, {hi:g})")
    return lo, hi
