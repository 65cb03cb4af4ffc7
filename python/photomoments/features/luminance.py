"""The pure-luminance feature (Collewet & Marchand; the paper's eqs. 10-11), the baseline the
paper compares with: s is the image itself minus a border, one value per pixel, with
L_I = -∇Iᵀ L_x per pixel (gradients by a five-point central difference).

It is a `DenseFeature`: the law asks it for H = L̂ᵀL̂ and g = L̂ᵀ(I - I*), which the Rust core
sums in one pass over the pixels without an (N, 6) matrix for L̂ = L_I(I*) (ViSP's photometric
servoing example). The current and mean L̂ are built from L_I at the current image.

`photometric="affine"` is the zero-mean normalised form (ZN-SSD): s = (I - μ)/σ with μ, σ the
mean and standard deviation of the interior pixels, invariant to I -> g I + o, and its exact
L = L_Ĩ - 1 aᵀ - Ĩ bᵀ with a = mean(L_Ĩ), b = mean(Ĩ L_Ĩ) (d/dt of μ and σ), L_Ĩ = L_I / σ.
Since 1ᵀĨ = 0 and ĨᵀĨ = N, H = L_ĨᵀL_Ĩ - N (a aᵀ + b bᵀ) and g = L_Ĩᵀe - b Ĩᵀe: the same
one pass per step, with a and b summed once per measurement (docs/features.md).
`field=d` (with "affine") also removes an additive light field, a polynomial of degree d in the
image (moving lights; field.py has the feature and its exact L, materialised once per
measurement).

`robust="tukey"` or `"huber"` is M-estimation against occluders (rust/robust.rs): per-pixel
weights w from the residual with ViSP's MAD scale, H = L̂ᵀ W L̂ and g = L̂ᵀ W e recomputed at
every step (iteratively reweighted, also with L̂ at the desired image); `Step.error` is then
(Σ w e²)^½, the residual of the pixels kept.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .. import _core, checks
from ..camera import Camera
from ..checks import Plane
from ..image import as_image, describe_non_finite
from .base import Dof, Measurement, TargetLost, Term
from .dense import STENCIL, ImageFeature, Stencil, _guarded, check_border
from .field import FieldBasis
from .photometric import PHOTOMETRIC, Photometric
from .projection import LuminanceProjection
from .robust import ROBUST, Robust, robust_weights


class LuminanceMeasurement(Measurement):
    """An image measured by the luminance feature. `s` is the image as given (validated);
    the native L_I of the image is kept per plane once asked for."""

    def __init__(self, image: np.ndarray, source: np.ndarray | None = None) -> None:
        self.s = image
        self.source = image if source is None else source  # the image whose gradient gives L_I
        self._native: dict[Plane, _core.Luminance] = {}
        self._zn: dict[Plane, tuple[np.ndarray, np.ndarray]] = {}  # photometric="affine": (a, b)
        self._field: dict[Plane, tuple[np.ndarray, np.ndarray]] = {}  # field > 0: (L, H)


class LuminanceFeature(ImageFeature):
    """Every pixel's intensity, minus `border` pixels on each side (at least the gradient
    stencil's reach: 2 for "5-point", 3 for "visp-7-tap"; `stencil`: STENCILS). `dof` 6 or 4
    (vx, vy, vz, ωz); `depth` (m) sets the default plane
    (0, 0, 1/Z*). Asks the law for Levenberg-Marquardt with μ = 0.01 by default (`damping`),
    as ViSP's photometric example does. `Step.error` of a luminance servo is the
    one-element ‖I - I*‖ over the interior pixels, in the image's intensity units.
    `photometric="affine"`: the zero-mean normalised image (ZN-SSD), invariant to a change of
    light g I + o, with its exact L (the module's docstring); `Step.error` is then ‖Ĩ - Ĩ*‖.
    `field=d` (with photometric="affine"): also invariant to an additive light field, any
    polynomial of degree d in the image (field.py; 0, the default, is ZN-SSD).
    `robust="tukey"` or `"huber"`: M-estimation, the pixels weighted by their residual at every
    step (the module's docstring); not with photometric="affine" (not built).
    """

    names = ("|I - I*|",)
    damping = 0.01

    def __init__(
        self,
        camera: Camera,
        *,
        border: int = 10,
        dof: Dof = 6,
        depth: float = 1.0,
        stencil: Stencil = "5-point",
        photometric: Photometric = "raw",
        robust: Robust | None = None,
        field: int = 0,
    ) -> None:
        self._set_camera(camera, dof, depth)
        self.stencil: Stencil = STENCIL(stencil)
        self.border = check_border(camera, border, self.stencil)
        self.photometric: Photometric = PHOTOMETRIC(photometric)
        self.robust: Robust | None = None if robust is None else ROBUST(robust)
        if self.robust is not None and self.photometric == "affine":
            raise ValueError("robust= with photometric='affine' is not built: choose one")
        self.reweighted = self.robust is not None
        self.field = checks.integer("field", field, minimum=0)
        if self.field and self.photometric != "affine":
            raise ValueError(f"field={self.field} removes a light field with the gain: it needs photometric='affine'")
        self._basis: FieldBasis | None = None

    def __repr__(self) -> str:
        extra = f", stencil={self.stencil!r}" if self.stencil != "5-point" else ""
        extra += f", photometric={self.photometric!r}" if self.photometric != "raw" else ""
        extra += f", robust={self.robust!r}" if self.robust is not None else ""
        extra += f", field={self.field}" if self.field else ""
        return f"LuminanceFeature(border={self.border}, dof={len(self.dof)}, depth={self.depth:g}{extra})"

    def measure(self, image: np.ndarray, *, reference: Measurement | None = None) -> LuminanceMeasurement:
        """The image, validated. A desired image (no `reference`) is checked for NaN and
        infinite pixels everywhere; a current one where the feature reads it (the core
        checks the interior and the gradient stencil's reach as it sums)."""
        img = as_image(image, self.camera)
        if reference is None and (msg := describe_non_finite(img)):
            raise ValueError(msg)
        if self.photometric == "affine":
            b = self.border
            inner = np.asarray(img, np.float64)[b:-b, b:-b]
            # mu: the scale rounding's σ is measured against
            residual, sigma = self.basis.residual(img, b) if self.field else (img, float(inner.std()))
            mu = float(np.abs(inner).max()) if self.field else float(inner.mean())
            if not sigma > 1e-12 * abs(mu):  # rounding's σ of a flat image; NaN: a non-finite pixel
                less = f" less a polynomial of degree {self.field}" if self.field else ""
                msg = (
                    describe_non_finite(inner) or f"the image has no contrast inside the border{less} (σ = {sigma:.3g})"
                )
                raise (ValueError if reference is None or describe_non_finite(inner) else TargetLost)(msg)
            if self.field:
                return LuminanceMeasurement(residual / sigma, np.asarray(img, np.float64) / sigma)
            img = (np.asarray(img, np.float64) - mu) / sigma
        return LuminanceMeasurement(img)

    @property
    def fusable(self) -> bool:
        """Whether the fused pass (projection.py) serves this feature: raw and not robust."""
        return self.photometric == "raw" and self.robust is None

    @property
    def basis(self) -> FieldBasis:
        """The light field's polynomials on this camera's image (made once, when first asked)."""
        if self._basis is None:
            self._basis = FieldBasis(self.camera.width, self.camera.height, self.border, self.field)
        return self._basis

    def interaction(self, measurement: Measurement, plane: Plane | None = None) -> np.ndarray:
        if self.field:
            return self._field_terms(measurement, plane)[0]
        L = self._image_interaction(measurement, plane)
        if self.photometric == "affine":
            a, b = self._zn_terms(measurement, plane)
            b_ = self.border
            s = np.asarray(measurement.s, np.float64)[b_:-b_, b_:-b_].ravel()
            L = L - a[None, :] - s[:, None] * b[None, :]
        return L

    def normal_equations(
        self, current: Measurement, desired: Measurement, terms: Sequence[Term]
    ) -> tuple[np.ndarray, np.ndarray, float]:
        if isinstance(current, LuminanceProjection):  # the fused pass (projection.py): L̂ at I* only
            native = self._native(desired, terms[0][2]) if self.fusable and len(terms) == 1 else None
            return current.normal_equations(self, desired, terms, native)
        one = len(terms) == 1 and terms[0][0] == 1.0 and (terms[0][1] is current or terms[0][1] is desired)
        if self.robust is not None:
            return self._robust_normal_equations(current, desired, terms, one)
        if self.photometric == "raw" or not one:
            return super().normal_equations(current, desired, terms)
        if self.field:  # L (N, 6) and H kept on the measurement; one product a step
            _, at, plane = terms[0]
            L, H = self._field_terms(at, plane)
            e = self.error(current, desired)
            return H, L.T @ e, float(np.linalg.norm(e))
        _, at, plane = terms[0]
        other = desired if at is current else current
        native = self._native(at, plane)
        g, ssd = _guarded(lambda: native.project(other.s), other.s)
        if at is current:
            g = -g
        a, b = self._zn_terms(at, plane)
        n = len(native)
        bd = self.border
        s_at = np.asarray(at.s, np.float64)[bd:-bd, bd:-bd]
        s_other = np.asarray(other.s, np.float64)[bd:-bd, bd:-bd]
        cross = float(np.vdot(s_at, s_other))  # Ĩ_atᵀ Ĩ_other; Ĩ_atᵀ e = ±(cross - N)
        at_e = (cross - n) if at is desired else (n - cross)
        H = native.hessian() - n * (np.outer(a, a) + np.outer(b, b))
        return H, g - b * at_e, math.sqrt(ssd)

    def _robust_normal_equations(
        self, current: Measurement, desired: Measurement, terms: Sequence[Term], one: bool
    ) -> tuple[np.ndarray, np.ndarray, float]:
        """H = L̂ᵀ W L̂, g = L̂ᵀ W e, (Σ w e²)^½: one core pass for one L̂, else NumPy."""
        estimator = self.robust
        assert estimator is not None
        if one:
            _, at, plane = terms[0]
            other = desired if at is current else current
            native = self._native(at, plane)
            H, g, wssd, _, _ = _guarded(lambda: native.robust(other.s, estimator), other.s)
            return H, (-g if at is current else g), math.sqrt(wssd)
        e = self.error(current, desired)
        L = np.zeros((len(e), 6))
        for c, m, pl in terms:
            L += c * ImageFeature.interaction(self, m, pl)
        w = robust_weights(e, estimator)
        return (L * w[:, None]).T @ L, L.T @ (w * e), float(np.sqrt(np.sum(w * e * e)))

    def _zn_terms(self, m: Measurement, plane: Plane | None) -> tuple[np.ndarray, np.ndarray]:
        """a = mean(L_Ĩ) and b = mean(Ĩ L_Ĩ) at `m` (cached on it): two more passes, once."""
        m = _measured(m)
        pl = self.default_plane if plane is None else checks.plane(plane)
        if pl not in m._zn:
            native = self._native(m, pl)
            n, s = len(native), np.asarray(m.s, np.float64)
            m._zn[pl] = (native.project(s + 1.0)[0] / n, native.project(2.0 * s)[0] / n)
        return m._zn[pl]

    def _field_terms(self, m: Measurement, plane: Plane | None) -> tuple[np.ndarray, np.ndarray]:
        """L = P L_Ĩ - s bᵀ and H = LᵀL at `m` (field.py; cached on it)."""
        m = _measured(m)
        pl = self.default_plane if plane is None else checks.plane(plane)
        if pl not in m._field:
            bd = self.border
            L_tilde = ImageFeature.interaction(self, m, pl)
            s = np.asarray(m.s, np.float64)[bd:-bd, bd:-bd].ravel()
            b = L_tilde.T @ s / len(s)
            L = self.basis.project_out(L_tilde) - s[:, None] * b[None, :]
            m._field[pl] = (L, L.T @ L)
        return m._field[pl]

    def _image_interaction(self, m: Measurement, plane: Plane | None) -> np.ndarray:
        """L_I of the image of `m`: from its core feature if one was built, else straight from
        the image (no H summed; the same bits, ViSP's buildFrom + interaction)."""
        m = _measured(m)
        pl = self.default_plane if plane is None else checks.plane(plane)
        if pl in m._native:
            return m._native[pl].interaction()
        c = self.camera
        return _guarded(
            lambda: _core.luminance_interaction(
                c.width, c.height, c.px, c.py, c.u0, c.v0, m.source, pl, self.border, self.stencil
            ),
            m.source,
        )

    def _native(self, m: Measurement, plane: Plane | None) -> _core.Luminance:
        """The core's L_I and H of the image of `m` for `plane` (cached on `m`)."""
        m = _measured(m)
        pl = self.default_plane if plane is None else checks.plane(plane)
        if pl not in m._native:
            cam = self.camera
            m._native[pl] = _guarded(
                lambda: _core.Luminance(
                    cam.width, cam.height, cam.px, cam.py, cam.u0, cam.v0, m.source, pl, self.border, self.stencil
                ),
                m.source,
            )
        return m._native[pl]


def _measured(m: Measurement) -> LuminanceMeasurement:
    if not isinstance(m, LuminanceMeasurement):
        raise TypeError(f"measurement must be a LuminanceMeasurement, got {type(m).__name__}")
    return m
