"""The simulated robot camera: poses and motions (se3), a textured plane (planar) or a 3-D
scene of textured quads (scene3d) rendered exactly, the camera's sensor (sensor), the closed
loop (loop) on a platform (the free camera, or an eye-in-hand arm: arm, arm_loop, the extra
photomoments[robot]), many runs stepping together (batch), why a run stopped (status), a
figure of one run (plot), and seeded views around a pose to learn from (views).

    scene = pm.sim.PlanarScene(texture, width_m=1.6)
    traj = pm.sim.simulate(servo, scene, cMo_start, cMo_desired, iterations=300, dt=0.1)
    traj.plot()
    trajs = pm.sim.simulate_many(servo, scene, starts, cMo_desired)  # the same, on all cores
"""

from .arm import Arm, ArmMove, JointStep, viper850
from .arm_loop import ArmPlatform, ArmTrajectory, simulate_arm
from .batch import simulate_many
from .loop import FreeCamera, Law, Motion, Observer, Platform, PlatformRun, Scene, Trajectory, simulate
from .planar import RENDERER, RENDERERS, PlanarScene, Renderer
from .scene3d import Quad, Scene3D, box, frame
from .se3 import (
    VISP_VELOCITY_LIMITS,
    exp_se3,
    move,
    pose,
    pose_error,
    pose_thetau,
    rotation_xyz,
    saturate,
    skew,
    thetau,
)
from .sensor import SENSORS, Capture, PixelOps, Sensor, sensor
from .status import RunStatus, StopReason
from .views import learning_views, view_poses

__all__ = [
    "RENDERER",
    "RENDERERS",
    "SENSORS",
    "VISP_VELOCITY_LIMITS",
    "Arm",
    "ArmMove",
    "ArmPlatform",
    "ArmTrajectory",
    "Capture",
    "FreeCamera",
    "JointStep",
    "Law",
    "Motion",
    "Observer",
    "PixelOps",
    "PlanarScene",
    "Platform",
    "PlatformRun",
    "Quad",
    "Renderer",
    "RunStatus",
    "Scene",
    "Scene3D",
    "Sensor",
    "StopReason",
    "Trajectory",
    "box",
    "exp_se3",
    "frame",
    "learning_views",
    "move",
    "pose",
    "pose_error",
    "pose_thetau",
    "rotation_xyz",
    "saturate",
    "sensor",
    "simulate",
    "simulate_arm",
    "simulate_many",
    "skew",
    "thetau",
    "view_poses",
    "viper850",
]
