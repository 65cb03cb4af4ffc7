"""photomoments: direct dense visual servoing with (weighted) photometric moments.

Implements Bakthavatchalam, Tahri & Chaumette, "A Direct Dense Visual Servoing Approach using
Photometric Moments", IEEE T-RO 2018. Conventions are ViSP's: camera frame x right, y down,
z forward; v = (vx, vy, vz, ωx, ωy, ωz); intrinsics (px, py, u0, v0).

The pipeline, one module or package per step:
    camera        Camera: size, intrinsics, pixel <-> normalized coordinates
    calibration   Calibration: a real camera (OpenCV/ROS files, grey, undistorted frames)
    image         images in: validation, files, bundled images
    weights       UniformWeight (UWPM), RadialWeight (WPM), PolynomialWeight, WeightMap
    moments       MomentEngine: all moments up to an order in one pass (Rust, SIMD)
    interaction   interaction_matrix: eqs. (23) and (28), assembled in Rust
    features/     VisualFeature; MomentFeatures (eqs. 33, 44), LuminanceFeature (eqs. 10-11)
    servo         Servo: the control law of eq. (31), Step, Status
    hybrid        HybridServo: moments far from the goal, luminance near it
    sim/          SE(3), the planar scene renderer, the closed loop (simulate)
    scenes        the bundled scenes and their plane widths
    experiments/  the paper's experiments (IV-A to V-E, ViSP's example) and the studies
    figures, cli  plots, and the photomoments command (cli_study, cli_servo)
    record        Rerun recordings of runs (the extra photomoments[rerun])
"""

from importlib.metadata import PackageNotFoundError, version

from . import _core, features, record, sim
from .calibration import Calibration
from .camera import Camera
from .features import (
    DenseFeature,
    LuminanceFeature,
    Measurement,
    MomentFeatures,
    TargetLost,
    VisualFeature,
    feature_interaction,
    scara_features,
    six_dof_features,
)
from .hybrid import HybridServo
from .image import bundled_image, load_image
from .interaction import interaction_matrix
from .moments import MomentEngine, moment_indices
from .servo import Servo, Status, Step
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

try:
    __version__ = version("photomoments")
except PackageNotFoundError:  # pragma: no cover - run from a source tree that is not installed
    __version__ = "unknown"


def simd_level() -> str:
    """The SIMD instruction set the moment kernel dispatches to on this CPU."""
    return _core.simd_level()


__all__ = [
    "BORDER_LEAK_TOLERANCE",
    "BorderLeakWarning",
    "Calibration",
    "Camera",
    "ClosedFormError",
    "DenseFeature",
    "HybridServo",
    "LuminanceFeature",
    "Measurement",
    "MomentEngine",
    "MomentFeatures",
    "PolynomialWeight",
    "RadialWeight",
    "Servo",
    "Status",
    "Step",
    "TargetLost",
    "UniformWeight",
    "VisualFeature",
    "Weight",
    "WeightMap",
    "bundled_image",
    "feature_interaction",
    "features",
    "interaction_matrix",
    "load_image",
    "moment_indices",
    "record",
    "scara_features",
    "sim",
    "simd_level",
    "six_dof_features",
]
