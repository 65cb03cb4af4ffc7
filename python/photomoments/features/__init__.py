"""Visual features: what `Servo` regulates to zero.

    base        the protocol: VisualFeature (measure, error, interaction), DenseFeature
    moments     MomentFeatures: eqs. (33) and (44) of WPM / UWPM moments, exact ∂s/∂m
    luminance   LuminanceFeature: the pure-luminance baseline (eqs. 10-11)
    mapping     LuminanceMapping: s = M x of the image x, L_s = M L_I (what dct and pca share)
    dct         DCTFeature: DCT-VS, low-frequency DCT coefficients (Marchand 2020)
    pca         PCAFeature: PCA-VS, projections on principal directions of views (Marchand 2019)
    pgm         PGMFeature: PGM-VS, the image as a mixture of Gaussians (Crombez et al. 2019)
    mi          MutualInformationFeature: MI-VS, a cost the law minimises (Dame & Marchand 2011)
    points      PointMomentFeatures: the moment features of a point set (Tahri & Chaumette 2005)

`from_name` builds the named feature sets of the `Servo` shortcut: "wpm6", "wpm4" (radial
weight, a = 650 unless given), "uwpm6", "uwpm4" (uniform weight), "luminance", "dct", "pgm" and "mi". PCA
has no name: its basis is learnt from views (`PCAFeature.learn`, `sim.learning_views`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

from .. import checks
from ..camera import Camera
from ..weights import RadialWeight, UniformWeight, Weight
from .base import (
    ALL_DOF,
    DOF,
    INTERACTION,
    SCARA_DOF,
    Cost,
    CostFeature,
    DenseFeature,
    Dof,
    Interaction,
    Measurement,
    TargetLost,
    Term,
    VisualFeature,
)
from .dct import DCTFeature
from .dense import STENCIL, Stencil
from .luminance import LuminanceFeature, LuminanceMeasurement
from .mapping import LuminanceMapping, MappingMeasurement
from .mi import HESSIAN_TERMS, HessianTerms, MIMeasurement, MutualInformationFeature
from .moment_formulas import (
    ORIENTATION,
    SHIFT_MODE,
    Features,
    Orientation,
    ShiftMode,
    ShiftRule,
    check_shift,
    feature_interaction,
    scara_features,
    six_dof_features,
    wrap_alpha,
)
from .moments import FEATURE_MOMENTS, MomentFeatures, MomentMeasurement
from .pca import PCAFeature
from .pgm import PGMFeature, PGMMeasurement
from .points import PointMeasurement, PointMomentFeatures

FeatureName = Literal["wpm6", "wpm4", "uwpm6", "uwpm4", "luminance", "dct", "pgm", "mi"]
FEATURE_NAME: checks.Choice[FeatureName] = checks.Choice("features", FeatureName)
FEATURE_NAMES: tuple[FeatureName, ...] = FEATURE_NAME.choices


#: The dense and image-mapping families by name, and the options of theirs that from_name takes.
_DENSE: dict[str, tuple[Callable[..., VisualFeature], tuple[str, ...]]] = {
    "luminance": (LuminanceFeature, ("border", "stencil")),
    "dct": (DCTFeature, ("components", "border", "stencil")),
    "pgm": (PGMFeature, ("spread", "border")),
    "mi": (MutualInformationFeature, ("bins", "border", "stencil", "value_range", "hessian")),
}


def _listed(names: list[str]) -> str:
    """'the x feature', 'the x and y features', 'the x, y and z features' (without 'the')."""
    if len(names) == 1:
        return f"{names[0]} feature"
    return f"{', '.join(names[:-1])} and {names[-1]} features"


def from_name(
    name: FeatureName,
    camera: Camera,
    *,
    weight: Weight | None = None,
    depth: float = 1.0,
    dof: Dof | None = None,
    border: int | None = None,
    orientation: Orientation | None = None,
    shift: float | ShiftRule | None = None,
    shift_mode: ShiftMode | None = None,
    stencil: Stencil | None = None,
    warn_border: bool | None = None,
    components: int | None = None,
    spread: float | None = None,
    bins: int | None = None,
    value_range: tuple[float, float] | None = None,
    hessian: HessianTerms | None = None,
) -> VisualFeature:
    """The feature set `name` (one of FEATURE_NAMES) for `camera`, with the options that
    apply to it (`orientation`, `shift`, `shift_mode`, `warn_border`: see MomentFeatures;
    `border`, `stencil`: see LuminanceFeature; `components`, `border`, `stencil`: see
    DCTFeature; `spread`, `border`: see PGMFeature; `bins`, `border`, `stencil`,
    `value_range`, `hessian`: see MutualInformationFeature); an option that does not apply, or a value
    that is not one of its choices, raises a ValueError naming it. A named set does not warn
    about its default weight's border leak (the README documents it); a `weight` you pass does.

    >>> cam = Camera.default()
    >>> from_name("wpm4", cam, depth=1.8)
    MomentFeatures(dof=4, weight=RadialWeight(a=650, k=1), depth=1.8)
    >>> from_name("wpm6", cam, orientation="fullturn")
    Traceback (most recent call last):
    ...
    ValueError: orientation must be one of paper, full-turn, got 'fullturn'
    """
    if str(name) == "pca":
        raise ValueError(
            "features 'pca' is learnt from views, not built by name: "
            "pm.Servo(pm.PCAFeature.learn(camera, views), desired) (sim.learning_views renders views)"
        )
    name = FEATURE_NAME(name)
    if dof is not None:
        dof = DOF(dof)
    moment_options = dict(orientation=orientation, shift=shift, shift_mode=shift_mode, warn_border=warn_border)
    dense_options = dict(
        border=border,
        stencil=stencil,
        components=components,
        spread=spread,
        bins=bins,
        value_range=value_range,
        hessian=hessian,
    )
    if name in _DENSE:
        given = [k for k, v in dict(weight=weight, **moment_options).items() if v is not None]
        if given:
            raise ValueError(f"{', '.join(given)}: options of the moment features, not of the {name} feature")
        family, allowed = _DENSE[name]
        if foreign := [k for k, v in dense_options.items() if v is not None and k not in allowed]:
            owners = {k: [n for n, (_, a) in _DENSE.items() if k in a] for k in foreign}
            raise ValueError(
                "; ".join(f"{k}: an option of the {_listed(owners[k])}, not of the {name} feature" for k in foreign)
            )
        chosen = {k: v for k, v in dense_options.items() if v is not None}
        return family(camera, dof=6 if dof is None else dof, depth=depth, **chosen)
    if given := [k for k, v in dense_options.items() if v is not None]:
        raise ValueError(f"{', '.join(given)}: options of the dense features, not of {name!r}")
    n: Dof = 4 if name.endswith("4") else 6
    if dof is not None and dof != n:
        raise ValueError(f"features {name!r} control {n} dof, not {dof}")
    if weight is None:
        weight = RadialWeight.for_camera(camera) if name.startswith("wpm") else UniformWeight()
        warn_border = False if warn_border is None else warn_border
    return MomentFeatures(
        camera,
        dof=n,
        weight=weight,
        depth=depth,
        orientation="paper" if orientation is None else orientation,
        shift="auto" if shift is None else shift,
        shift_mode="scaled" if shift_mode is None else shift_mode,
        warn_border=warn_border,
    )


__all__ = [
    "ALL_DOF",
    "DOF",
    "FEATURE_MOMENTS",
    "FEATURE_NAME",
    "FEATURE_NAMES",
    "HESSIAN_TERMS",
    "INTERACTION",
    "ORIENTATION",
    "SCARA_DOF",
    "SHIFT_MODE",
    "STENCIL",
    "Cost",
    "CostFeature",
    "DCTFeature",
    "DenseFeature",
    "Dof",
    "FeatureName",
    "Features",
    "HessianTerms",
    "Interaction",
    "LuminanceFeature",
    "LuminanceMapping",
    "LuminanceMeasurement",
    "MIMeasurement",
    "MappingMeasurement",
    "Measurement",
    "MomentFeatures",
    "MomentMeasurement",
    "MutualInformationFeature",
    "Orientation",
    "PCAFeature",
    "PGMFeature",
    "PGMMeasurement",
    "PointMeasurement",
    "PointMomentFeatures",
    "ShiftMode",
    "ShiftRule",
    "Stencil",
    "TargetLost",
    "Term",
    "VisualFeature",
    "check_shift",
    "feature_interaction",
    "from_name",
    "scara_features",
    "six_dof_features",
    "wrap_alpha",
]
