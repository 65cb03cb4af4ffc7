"""The simulated robot camera: poses and motions (se3), a textured plane rendered by
homography (planar), and the closed loop (loop).

    scene = pm.sim.PlanarScene(texture, width_m=1.6)
    traj = pm.sim.simulate(servo, scene, cMo_start, cMo_desired, iterations=300, dt=0.1)
    traj.plot()
"""

from .loop import Trajectory, simulate
from .planar import MAX_LEVEL, PlanarScene
from .se3 import exp_se3, move, pose, pose_error, rotation_xyz, skew

__all__ = [
    "MAX_LEVEL",
    "PlanarScene",
    "Trajectory",
    "exp_se3",
    "move",
    "pose",
    "pose_error",
    "rotation_xyz",
    "simulate",
    "skew",
]
