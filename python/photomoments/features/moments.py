"""Photometric moment features (Section III), with their exact Jacobians ∂s/∂m.

* 4 dof, eq. (33): s = (x_n, y_n, a_n, α) for (vx, vy, vz, ωz), with x_n = x_g a_n,
  y_n = y_g a_n, a_n = Z* sqrt(m00* / m00), x_g = m10/m00, y_g = m01/m00 and
  α = ½ atan2(2 μ11, μ20 - μ02) from the centred moments of eq. (34).
* 6 dof, eq. (44): s = (x_n, y_n, a_n, r_P1, r_P2, α), where r = Φ1/Φ2 (eqs. 40-41),
  Φ1 = 3 μ̃30 μ̃12 + μ̃30² + 3 μ̃03 μ̃21 + μ̃03², Φ2 = -μ̃30 μ̃12 + μ̃21² - μ̃03 μ̃21 + μ̃12², of the
  moments shifted (eqs. 42, 46) to P1 = x_g + sqrt(m00) (cos α, sin α) and
  P2 = x_g + sqrt(m00) (cos(α + π/2), sin(α + π/2)) (eq. 43).

The Rust core computes them on dual numbers that carry the gradient with respect to the ten
moments m_pq (p + q <= 3), so ∂s/∂m is exact to rounding and Appendix A (which has typos,
docs/paper-notes.md) is never needed. L_s = (∂s/∂m) L_m (eq. 30).

sqrt(m00) in eq. (43) carries the intensity scale: with intensities on a 0-255 scale the
shift points sit about 16 times farther out than with intensities in [0, 1]. The default
shift="auto" divides m00 by the desired image's peak intensity (docs/features.md).

`photometric="affine"` reads the same features of the moments normalised to the desired
image's weighted mean and spread, invariant to a change of light g I + o (photometric.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core, checks
from ..camera import Camera
from ..checks import Plane
from ..image import as_image
from ..moments import MomentEngine, moment_indices
from ..weights import RadialWeight, Weight
from .base import ALL_DOF, DOF, SCARA_DOF, Dof, Measurement, TargetLost, VisualFeature
from .mask import MaskBand, check_mask
from .moment_formulas import (  # the options' types and checks live there, by the formulas
    ORIENTATION,
    SCARA_NAMES,
    SHIFT_MODE,
    SIX_DOF_NAMES,
    Orientation,
    ShiftMode,
    ShiftRule,
    check_desired,
    check_shift,
    wrap_alpha,
)
from .photometric import PHOTOMETRIC, Photometric, Reference, affine_measure

#: The moments the features read, in this order (the columns of ∂s/∂m, the rows of L_m).
FEATURE_MOMENTS = moment_indices(3)

#: Below this fraction of the desired m00 the target counts as lost.
LOST_FRACTION = 1e-12


def _signed(m: np.ndarray) -> str:
    """What a negative m00 means (a signed image: int16, int32 or float), for TargetLost."""
    return ": the negative pixels of a signed image outweigh the positive ones" if m[0, 0] < 0 else ""


@dataclass(frozen=True)
class MomentMeasurement(Measurement):
    """Moment features of one image: `s`, their Jacobian `ds_dm` (k, 10), the moments `m`
    (up to the order the interaction matrix reads), the desired m00* used for a_n and the
    shift length d the 6-dof features used (None: the paper's sqrt(m00)). With
    photometric="affine", `n` holds the moments of I² (to the order L of n_00 reads),
    `reference` the desired image's statistics, and `ds_dm` is (k, 11): the ten moments, n_00."""

    s: np.ndarray
    ds_dm: np.ndarray
    m: np.ndarray
    m00_star: float
    shift: float | None = None
    n: np.ndarray | None = None
    reference: Reference | None = None
    image: np.ndarray | None = None  # with a mask: the image (unmasked), for the mask's term of L

    @property
    def m00(self) -> float:
        """The (weighted) area moment of this image."""
        return float(self.m[0, 0])


class MomentFeatures(VisualFeature):
    """The paper's photometric moment features: eq. (44) for 6 dof, eq. (33) for 4 dof
    (vx, vy, vz, ωz), of moments weighted by `weight`.

    `weight`: RadialWeight(a) gives WPM (eq. 28; default RadialWeight.for_camera(camera), the
    paper's a = 650 on the default camera and the same border leak on any other), UniformWeight
    UWPM (eq. 23), any PolynomialWeight its own closed form. `depth` is Ẑ* (m), the desired
    depth that scales a_n, and also the default plane (0, 0, 1/Ẑ*) of `interaction`.
    A weight passed here warns (BorderLeakWarning) if it leaks on the image border; the
    default does not (its leak, 5.6e-3 of the peak at 640x480, is documented in the README);
    `warn_border` True or False decides either way.

    Beyond the paper: `orientation="full-turn"` measures α over (-π, π] (the paper's α is
    defined modulo π; the sign of the third central moment along the major axis picks the
    direction), so that a task of more than 90 degrees about the optical axis reads its true
    error. The 6-dof shift points P1, P2 (eq. 43) sit sqrt(m00) from the centroid in the paper
    (`shift="paper"`), a length that carries the intensity unit. The default, `shift="auto"`,
    puts them sqrt(m00 / I*_max) from it, I*_max the brightest pixel of the desired image: the
    paper's points for intensities that peak at 1, at any intensity scale. `shift=d` puts them
    d sqrt(m00/m00*) from the centroid, in normalized coordinates; with `shift_mode="fixed"`,
    d (or auto's length at the desired image) whatever m00, so that a change of lighting
    between frames does not move them either (docs/features.md).

    `photometric="affine"` makes the features invariant to a change of light I -> g I + o
    (g > 0) between the desired and the current images: the moments are those of the image
    normalised, under the weight, to the desired image's mean and spread, and a_n reads depth
    from their second-order spread (features/photometric.py; docs/features.md, "Under other
    light"). It costs a second moment pass, of I². `noise`, the sensor's noise s.d. (image
    units, 0: none), takes its variance out of the spread, which noise that does not scale with
    the light would bias (docs/features.md).

    `mask`, an image of the camera's shape in [0, 1] fixed in the image (0: hidden), multiplies
    every image before its moments, the desired one too, so that an occluder that moves with
    the camera cannot bias the equilibrium; L gains the mask's term (features/mask.py;
    `occluder_mask` builds one, `OccluderMaskServo` finds the occluder by itself).

    >>> feat = MomentFeatures(Camera.default(), dof=4, weight=RadialWeight(a=2500.0), depth=1.0)
    >>> feat.names
    ('xn', 'yn', 'an', 'alpha')
    """

    def __init__(
        self,
        camera: Camera,
        *,
        dof: Dof = 6,
        weight: Weight | None = None,
        depth: float = 1.0,
        orientation: Orientation = "paper",
        shift: float | ShiftRule = "auto",
        shift_mode: ShiftMode = "scaled",
        photometric: Photometric = "raw",
        noise: float = 0.0,
        mask: np.ndarray | None = None,
        warn_border: bool | None = None,
    ) -> None:
        if not isinstance(camera, Camera):
            raise TypeError(f"camera must be a photomoments.Camera, got {type(camera).__name__}")
        self.six_dof = DOF(dof) == 6
        if warn_border is None:  # warn of a weight the user chose, not of the default
            warn_border = weight is not None
        weight = RadialWeight.for_camera(camera) if weight is None else weight
        if not isinstance(weight, Weight):
            raise TypeError(f"weight must be a photomoments weight, got {weight!r}")
        self.camera = camera
        self.weight = weight
        self.depth = checks.depth("depth (Z*)", depth)
        self.orientation: Orientation = ORIENTATION(orientation)
        self.shift: float | ShiftRule = check_shift(shift, self.six_dof)
        self.shift_mode: ShiftMode = SHIFT_MODE(shift_mode)
        if shift_mode == "fixed" and self.shift == "paper":
            raise ValueError('shift_mode="fixed" needs a length: shift="auto" or a number d, not "paper"')
        self.dof = ALL_DOF if self.six_dof else SCARA_DOF
        self.names = SIX_DOF_NAMES if self.six_dof else SCARA_NAMES
        self.default_plane = (0.0, 0.0, 1.0 / self.depth)
        self._terms = weight.polynomial_terms()  # raises ClosedFormError for a WeightMap
        # Moments up to the order that L_m of the order-3 moments reads (4 for UWPM, 8 for WPM).
        self.engine = MomentEngine(camera, _core.required_order(3, self._terms), weight, warn_border=warn_border)
        self.photometric: Photometric = PHOTOMETRIC(photometric)
        self.noise = checks.real("noise", noise, non_negative=True)
        if self.noise and self.photometric != "affine":
            raise ValueError("noise is the affine features' (photometric='affine'): the raw ones have no spread")
        if self.photometric == "affine":  # the moments of I² (for n_00 and its L), of the weight alone
            self._squares = MomentEngine(camera, _core.required_order(0, self._terms), weight, warn_border=False)
            self._weight_moments = self.engine.moments(np.ones(camera.shape))
            k = _core.required_order(0, self._terms) + 1  # E[moments of (I + n)²] = theirs + noise² M
            self._noise_moments = self.noise**2 * self._weight_moments[:k, :k]
        self.mask = None if mask is None else check_mask(mask, camera)
        if self.mask is not None and self.photometric == "affine":
            raise ValueError("mask with photometric='affine' is not built: the moments of I² would need its term too")
        self._band = None if self.mask is None else MaskBand.of(self.mask, camera, weight)
        self._options: dict[str, Any] = dict(dof=dof, weight=weight, depth=depth, orientation=orientation, noise=noise)
        self._options.update(shift=shift, shift_mode=shift_mode, photometric=photometric, warn_border=False)

    def with_mask(self, mask: np.ndarray | None) -> MomentFeatures:
        """These features with `mask` in place of this one's (None: none)."""
        return MomentFeatures(self.camera, mask=mask, **self._options)

    def __repr__(self) -> str:
        extra = (
            (f", orientation={self.orientation!r}" if self.orientation != "paper" else "")
            + (f", shift={self.shift!r}" if self.shift != "auto" else "")
            + (f", shift_mode={self.shift_mode!r}" if self.shift_mode != "scaled" else "")
            + (f", photometric={self.photometric!r}" if self.photometric != "raw" else "")
            + (f", noise={self.noise:g}" if self.noise else "")
            + (f", mask=<{float(np.mean(self.mask == 0)):.1%} hidden>" if self.mask is not None else "")
        )
        return f"MomentFeatures(dof={6 if self.six_dof else 4}, weight={self.weight!r}, depth={self.depth:g}{extra})"

    def measure(self, image: np.ndarray, *, reference: Measurement | None = None) -> MomentMeasurement:
        if self.mask is not None:
            image = np.asarray(as_image(image, self.camera), dtype=np.float64)  # ValueError / TypeError
            seen = image * self.mask
        m = self.engine.moments(image if self.mask is None else seen)  # ValueError / TypeError on a bad image
        if reference is None:
            if not m[0, 0] > 0:
                raise TargetLost(f"the desired image has nothing in view (m00 = {m[0, 0]:.3g} <= 0{_signed(m)})")
            m00_star = float(m[0, 0])
            shift = self._shift_length(image, m00_star)
        else:
            if not isinstance(reference, MomentMeasurement):
                raise TypeError(f"reference must be a MomentMeasurement, got {type(reference).__name__}")
            m00_star = reference.m00_star
            # (affine: the offset may take m00 below 0; its test is the spread's, photometric.py)
            if self.photometric == "raw" and not m[0, 0] > LOST_FRACTION * m00_star:
                raise TargetLost(
                    f"nothing in view: m00 = {m[0, 0]:.3g}{_signed(m)}, the desired image has {m00_star:.3g}"
                )
            shift = reference.shift
        if self.photometric == "affine":
            squares = self._squares.moments(np.square(image, dtype=np.float64))
            return self._measure_affine(squares, m, m00_star, shift, reference)
        return self._measure_raw(m, m00_star, shift, reference is None, image)

    @property
    def fusable(self) -> bool:
        """Whether `measure_moments` applies: no mask (the fused pass has no image to mask)."""
        return self.mask is None

    def measure_moments(
        self, m: np.ndarray, *, reference: Measurement, squares: np.ndarray | None = None
    ) -> MomentMeasurement:
        """`measure(image, reference=)` from `m = self.engine.moments(image)` (photometric="affine":
        and `squares`, `self._squares`'s of image²), when `fusable`: sim.simulate's fused pass."""
        if not self.fusable:
            raise ValueError(f"measure_moments needs unmasked features, not {self!r}")
        if not isinstance(reference, MomentMeasurement):
            raise TypeError(f"reference must be a MomentMeasurement, got {type(reference).__name__}")
        if (squares is None) != (self.photometric == "raw"):
            raise ValueError("squares (the moments of I²) are the affine features', and they need them")
        if squares is not None:
            return self._measure_affine(squares, m, reference.m00_star, reference.shift, reference)
        if not m[0, 0] > LOST_FRACTION * reference.m00_star:
            raise TargetLost(f"nothing in view: m00 = {m[0, 0]:.3g}{_signed(m)}, m00* = {reference.m00_star:.3g}")
        return self._measure_raw(m, reference.m00_star, reference.shift, False)

    def _measure_raw(
        self, m: np.ndarray, m00_star: float, shift: float | None, desired: bool, image: np.ndarray | None = None
    ) -> MomentMeasurement:
        full_turn, fixed = self.orientation == "full-turn", self.shift_mode == "fixed"
        s, jac = _core.features(m, self.six_dof, m00_star, self.depth, full_turn, shift, fixed)
        if desired:
            check_desired(self.names, s, jac)
        return MomentMeasurement(s, jac, m, m00_star, shift, image=None if self.mask is None else image)

    def _measure_affine(
        self, squares: np.ndarray, m: np.ndarray, m00_star: float, shift: float | None, reference: Measurement | None
    ) -> MomentMeasurement:
        """photometric="affine": the features of the normalised moments (photometric.py), from
        the moments m of I and those of I² (`squares`)."""
        n = squares - self._noise_moments
        if reference is not None:
            assert isinstance(reference, MomentMeasurement)
            if reference.reference is None:
                raise TypeError("reference was measured with photometric='raw': measure it with this feature")
        ref = None if reference is None else reference.reference
        s, jac, ref = affine_measure(
            m, n, self._weight_moments, ref, self.six_dof, self.depth, self.orientation == "full-turn", shift
        )
        if reference is None:
            check_desired(self.names, s, jac)
        return MomentMeasurement(s, jac, m, m00_star, shift, n, ref)

    def _shift_length(self, desired_image: np.ndarray, m00_star: float) -> float | None:
        """The d of the shift points, fixed at the desired image (None: the paper's)."""
        if not self.six_dof or self.shift == "paper":
            return None
        if self.shift != "auto":
            return float(self.shift)
        # m00* > 0 and the weights are positive, so some pixel is: the peak is positive.
        return math.sqrt(m00_star / float(np.max(desired_image)))

    def error(self, current: Measurement, desired: Measurement) -> np.ndarray:
        e: np.ndarray = current.s - desired.s
        e[-1] = wrap_alpha(e[-1], 2 * math.pi if self.orientation == "full-turn" else math.pi)
        return e

    def interaction(self, measurement: Measurement, plane: Plane | None = None) -> np.ndarray:
        if not isinstance(measurement, MomentMeasurement):
            raise TypeError(f"measurement must be a MomentMeasurement, got {type(measurement).__name__}")
        pl = self.default_plane if plane is None else checks.plane(plane)
        L_m = _core.interaction_matrix(measurement.m, 3, pl, self._terms)
        if self._band is not None:  # the mask's term (mask.py)
            assert measurement.image is not None
            L_m = L_m + self._band.term(measurement.image, pl)
        if measurement.n is not None:  # photometric="affine": n_00's row too (photometric.py)
            L_m = np.vstack([L_m, _core.interaction_matrix(measurement.n, 0, pl, self._terms)])
        return measurement.ds_dm @ L_m  # eq. (30)
