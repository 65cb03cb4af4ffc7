"""photomoments: direct dense visual servoing with (weighted) photometric moments.

Implements Bakthavatchalam, Tahri & Chaumette, "A Direct Dense Visual Servoing Approach using
Photometric Moments", IEEE T-RO 2018. Conventions are ViSP's: camera frame x right, y down,
z forward; v = (vx, vy, vz, ωx, ωy, ωz); intrinsics (px, py, u0, v0).

Pipeline, one module per step:
    camera       Camera: size, intrinsics, pixel <-> normalized coordinates
    image        input validation, image files, bundled images
    weights      UniformWeight (UWPM), RadialWeight (WPM), PolynomialWeight, WeightMap
    moments      MomentEngine: all moments up to an order in one pass (Rust, SIMD)
    interaction  interaction_matrix: eqs. (23) and (28), assembled in Rust
    features     SCARA (eq. 33) and 6-dof (eq. 44) features with exact Jacobians
    control      Servo: the control law of eq. (31)
    sim          the planar homography simulator of the robot camera
"""

from . import _core, sim
from .camera import Camera
from .control import Servo, Step
from .image import bundled_image, load_image
from .interaction import interaction_matrix
from .moments import MomentEngine, moment_indices
from .weights import (
    BORDER_LEAK_TOLERANCE,
    BorderLeakWarning,
    ClosedFormError,
    PolynomialWeight,
    RadialWeight,
    UniformWeight,
    Weight,
    WeightMap,
)

__version__ = "0.1.0"


def simd_level() -> str:
    """The SIMD instruction set the moment kernel dispatches to on this CPU."""
    return _core.simd_level()


__all__ = [
    "BORDER_LEAK_TOLERANCE",
    "BorderLeakWarning",
    "Camera",
    "ClosedFormError",
    "MomentEngine",
    "Servo",
    "Step",
    "PolynomialWeight",
    "RadialWeight",
    "UniformWeight",
    "Weight",
    "WeightMap",
    "bundled_image",
    "interaction_matrix",
    "load_image",
    "moment_indices",
    "sim",
    "simd_level",
]
