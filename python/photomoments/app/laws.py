"""The law of a method (app/methods.py's grammar) on a camera and a desired image: what the
study and the benchmark both build, so that a method means one law whichever runs it.

Each family's defaults are its measured best (docs/methods.md): WPM a = 650 (the paper's);
luminance Levenberg-Marquardt μ = 0.01; the hybrid's switch at ‖e_m‖ = 1e-3, Gauss-Newton
luminance after it; DCT k = 32 and PGM λ_g = 4 px with L̂ at the desired image; PCA (learnt
by the caller: `pca`) with L̂ at the current image; MI coarse to fine over 8 to 128 bins.
The moments mask nothing unless asked (`occluders=static`: what moves with the camera).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..camera import Camera
from ..features import DCTFeature, Dof, LuminanceFeature, MomentFeatures, PCAFeature, PGMFeature
from ..features.moment_formulas import Orientation, ShiftMode, ShiftRule
from ..hybrid import HybridServo
from ..occluders import OccluderMaskServo
from ..servo import Servo
from ..staged import StagedServo
from ..weights import RadialWeight, UniformWeight
from .methods import parse_method

#: The MI method's coarse-to-fine bins (features/mi.py: measured on the photograph).
MI_BINS = (8, 16, 32, 64, 128)

Law = Servo | HybridServo | StagedServo


@dataclass(frozen=True)
class LawOptions:
    """What a run gives every method: dof, the depth Ẑ* of the law, the gain λ, and the
    defaults of the options a method may leave unwritten (WPM's `a`, the hybrid's `switch`;
    the moment features' orientation, shift and shift mode)."""

    dof: int = 4
    depth: float = 1.8
    gain: float = 1.0
    a: float = 650.0
    hybrid_switch: float = 1e-3
    orientation: Orientation = "paper"
    shift: float | ShiftRule = "auto"
    shift_mode: ShiftMode = "scaled"


def moment_feature(method: str, camera: Camera, o: LawOptions) -> MomentFeatures:
    """WPM (radial weight a: the method's, else `o.a`) or UWPM features. The weights leak on
    the border as docs/study.md says: no BorderLeakWarning from the workers."""
    spec = parse_method(method)
    return MomentFeatures(
        camera,
        dof=4 if o.dof == 4 else 6,
        weight=RadialWeight(spec.get("a", o.a)) if spec.name in ("wpm", "hybrid") else UniformWeight(),
        depth=o.depth,
        orientation=o.orientation,
        shift=o.shift,
        shift_mode=o.shift_mode,
        photometric=spec.get("photometric", "raw"),
        noise=spec.get("noise", 0.0),
        warn_border=False,
    )


def build_law(method: str, camera: Camera, desired: np.ndarray, o: LawOptions, *, pca: PCAFeature | None = None) -> Law:
    """The law of `method` on `desired`; `pca` the learnt feature a pca method needs."""
    spec = parse_method(method)
    name, depth, gain = spec.name, o.depth, o.gain
    dof: Dof = 4 if o.dof == 4 else 6
    border = {"border": spec.get("border", None)} if spec.get("border", None) is not None else {}
    if name == "dct":
        dct = DCTFeature(camera, components=spec.get("components", 32), dof=dof, depth=depth, **border)
        return Servo(dct, desired, gain=gain)
    if name == "pca":
        if pca is None:
            raise ValueError(f"method {method!r} needs its basis: learn it first (PCAFeature.learn)")
        return Servo(pca, desired, gain=gain)
    if name == "pgm":
        pgm = PGMFeature(camera, spread=spec.get("spread", 4.0), dof=dof, depth=depth, **border)
        return Servo(pgm, desired, gain=gain)
    if name == "mi":  # Newton on −MI, H at the desired image
        bins = spec.get("bins", MI_BINS)
        return StagedServo.coarse_to_fine(
            "mi", camera, desired, stages={"bins": bins}, dof=dof, depth=depth, gain=gain, **border
        )
    stencil = spec.get("stencil", "5-point")
    luminance = LuminanceFeature(
        camera,
        dof=dof,
        depth=depth,
        stencil=stencil,
        photometric=spec.get("photometric", "raw"),
        robust=spec.get("robust", None),
        field=spec.get("field", 0),
        **(border if name == "luminance" else {}),
    )
    if name == "luminance":
        return Servo(luminance, desired, interaction="desired", gain=gain, mu=spec.get("mu", None))
    # occluders=static: what stays still while the camera moves is masked out (occluders.py)
    law = OccluderMaskServo if spec.get("occluders", "none") == "static" else Servo
    moments = law(moment_feature(method, camera, o), desired, interaction="desired", gain=gain)
    if name == "hybrid":  # Gauss-Newton near the goal: no damping to slow the last steps
        switch = spec.get("switch", o.hybrid_switch)
        second = Servo(luminance, desired, gain=gain, mu=0.0)
        return HybridServo(moments, second, switch_below=switch, hand_back=spec.get("hand_back", "moments"))
    return moments
