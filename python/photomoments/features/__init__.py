"""Visual features: what `Servo` regulates to zero.

    base        the protocol: VisualFeature (measure, error, interaction), DenseFeature
    moments     MomentFeatures: eqs. (33) and (44) of WPM / UWPM moments, exact ∂s/∂m
    luminance   LuminanceFeature: the pure-luminance baseline (eqs. 10-11)

`from_name` builds the named feature sets of the `Servo` shortcut: "wpm6", "wpm4" (radial
weight, a = 650 unless given), "uwpm6", "uwpm4" (uniform weight) and "luminance".
"""

from __future__ import annotations

from typing import Literal

from ..camera import Camera
from ..weights import RadialWeight, UniformWeight, Weight
from .base import ALL_DOF, SCARA_DOF, DenseFeature, Measurement, TargetLost, Term, VisualFeature
from .luminance import LuminanceFeature, LuminanceMeasurement
from .moments import (
    FEATURE_MOMENTS,
    Features,
    MomentFeatures,
    MomentMeasurement,
    feature_interaction,
    scara_features,
    six_dof_features,
    wrap_alpha,
)

FeatureName = Literal["wpm6", "wpm4", "uwpm6", "uwpm4", "luminance"]
FEATURE_NAMES: tuple[str, ...] = ("wpm6", "wpm4", "uwpm6", "uwpm4", "luminance")


def from_name(
    name: str,
    camera: Camera,
    *,
    weight: Weight | None = None,
    depth: float = 1.0,
    dof: int | None = None,
    border: int | None = None,
    orientation: str = "paper",
    shift: float | Literal["auto", "paper"] = "auto",
    shift_mode: Literal["scaled", "fixed"] = "scaled",
    stencil: Literal["5-point", "visp-7-tap"] | None = None,
) -> VisualFeature:
    """The feature set `name` (one of FEATURE_NAMES) for `camera`, with the options that
    apply to it (`orientation`, `shift`, `shift_mode`: see MomentFeatures; `border`,
    `stencil`: see LuminanceFeature); an option that does not apply raises a ValueError."""
    if name not in FEATURE_NAMES:
        raise ValueError(f"unknown features {name!r}: choose one of {', '.join(FEATURE_NAMES)}")
    if dof not in (None, 4, 6):
        raise ValueError(f"dof must be 4 (vx, vy, vz, ωz) or 6, got {dof!r}")
    if name == "luminance":
        if weight is not None or orientation != "paper" or shift != "auto" or shift_mode != "scaled":
            raise ValueError("the luminance feature takes no weight, orientation or shift")
        return LuminanceFeature(
            camera,
            border=10 if border is None else border,
            dof=4 if dof == 4 else 6,
            depth=depth,
            stencil="5-point" if stencil is None else stencil,
        )
    if border is not None or stencil is not None:
        raise ValueError(f"border and stencil are options of the luminance feature, not of {name!r}")
    n = int(name[-1])
    if dof is not None and dof != n:
        raise ValueError(f"features {name!r} control {n} dof, not {dof}")
    if weight is None:
        weight = RadialWeight.for_camera(camera) if name.startswith("wpm") else UniformWeight()
    return MomentFeatures(
        camera,
        dof=4 if n == 4 else 6,
        weight=weight,
        depth=depth,
        orientation="full-turn" if orientation == "full-turn" else "paper",
        shift=shift,
        shift_mode=shift_mode,
    )


__all__ = [
    "ALL_DOF",
    "FEATURE_MOMENTS",
    "FEATURE_NAMES",
    "SCARA_DOF",
    "DenseFeature",
    "FeatureName",
    "Features",
    "LuminanceFeature",
    "LuminanceMeasurement",
    "Measurement",
    "MomentFeatures",
    "MomentMeasurement",
    "TargetLost",
    "Term",
    "VisualFeature",
    "feature_interaction",
    "from_name",
    "scara_features",
    "six_dof_features",
    "wrap_alpha",
]
