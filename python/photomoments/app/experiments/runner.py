"""Running one of the paper's experiments: every servo of its Setup from the same start, with
figures and a JSON summary."""

from __future__ import annotations

import contextlib
import json
import time
from pathlib import Path

import numpy as np

from ... import checks, sim
from ...camera import Camera
from ...features import from_name
from ...servo import Servo
from ..output import output_dir
from ..scenes import scene as bundled_scene
from .paper import EXPERIMENTS
from .results import ExperimentSummary, RunResult, arm_result, format_table, run_result
from .setup import Run


def run_servo(camera: Camera, desired: np.ndarray, depth: float, run: Run) -> Servo:
    """The Servo of `run`. Its weight is the experiment's (the paper's a = 650 leaks on the
    border, as the Setup's notes say), not the user's: no BorderLeakWarning."""
    if run.features == "luminance":
        feature = from_name(run.features, camera, depth=depth, stencil=run.stencil)
    else:
        feature = from_name(
            run.features,
            camera,
            weight=run.weight,
            depth=depth,
            shift=run.shift,
            shift_mode=run.shift_mode,
            orientation=run.orientation,
            warn_border=False,
        )
    return Servo(feature, desired, interaction=run.interaction, gain=run.gain, mu=run.mu)


def run_experiment(
    name: str,
    out: Path | str,
    iterations: int | None = None,
    figures: bool = True,
    *,
    renderer: sim.Renderer = "exact",
    sensor: str | None = None,
    velocity_limits: bool = False,
    recording: Path | str | None = None,
    arm: bool = False,
) -> ExperimentSummary:
    """Run experiment `name` (a key of EXPERIMENTS); write summary.json and the figures into
    `out`; return the summary. `renderer` ("exact", "opencv") renders the scene, `sensor`
    (a name of sim.SENSORS; None: the experiment's own) captures every image the servos see,
    `velocity_limits` applies ViSP's simulated camera's. The final SSD compares exact images.
    `recording`: an .rrd file to record every run into, each under its label (app.record; the
    extra photomoments[rerun]); the runs' times then include the recording's. `arm` puts the
    camera on the simulated Viper 850 (sim.viper850(), the extra photomoments[robot]) and adds
    joints.png."""
    setup = checks.key("experiment", name, EXPERIMENTS)
    robot = sim.viper850() if arm else None
    sensor = setup.sensor if sensor is None else sensor
    camera_sensor = sim.sensor(sensor)
    folder = output_dir(out)
    cam = Camera.default() if setup.camera is None else Camera(*setup.camera)
    scene = bundled_scene(setup.scene, width_m=setup.plane_width, renderer=renderer)
    cdMo = sim.pose((0, 0, setup.depth))
    start = setup.start_pose(cdMo)
    desired = scene.render(cam, cdMo)
    initial = scene.render(cam, start)
    limits = sim.VISP_VELOCITY_LIMITS if velocity_limits or setup.velocity_limits else None
    n_iter = setup.iterations if iterations is None else int(iterations)
    results: list[RunResult] = []
    trajs: dict[str, sim.Trajectory] = {}
    with contextlib.ExitStack() as stack:
        rec = None
        if recording is not None:
            from ..record import Recording

            rec = stack.enter_context(Recording(recording, scene=scene, name=setup.title))
        for run in setup.runs:
            sensed = camera_sensor.capture(desired, frame=0)
            servo = run_servo(cam, sensed, setup.depth, run)
            t0 = time.perf_counter()
            tr = sim.simulate(
                servo,
                scene,
                start,
                cdMo,
                iterations=n_iter,
                dt=setup.dt,
                true_depth=run.true_depth,
                sensor=None if camera_sensor.exact else camera_sensor,
                velocity_limits=limits,
                observer=None if rec is None else rec.run(run.label, servo, sensed, cdMo),
                platform=None if robot is None else sim.ArmPlatform(robot),
            )
            final = scene.render(cam, tr.poses[-1]) if tr.status != "left-scene" else None
            results.append(run_result(run, tr, final, desired, time.perf_counter() - t0, cdMo, setup.stop_below))
            trajs[run.label] = tr
            if isinstance(tr, sim.ArmTrajectory) and robot is not None:
                results[-1]["arm"] = arm_result(tr, robot)
    summary = ExperimentSummary(
        experiment=setup.name,
        title=setup.title,
        scene=setup.scene,
        plane_width_m=getattr(scene, "width_m", None),
        renderer=renderer,
        sensor=sensor,
        velocity_limits=list(limits) if limits else None,
        arm=robot.describe() if robot is not None else None,
        desired_depth_m=setup.depth,
        start=dict(t_m=list(setup.start[0]), r_deg=list(setup.start[1])),
        dt=setup.dt,
        paper=setup.paper,
        notes=list(setup.notes),
        runs=results,
        figures=[],
    )
    if figures:
        from . import figures as fig

        summary["figures"] = fig.experiment_figures(folder, setup.title, trajs, cdMo, initial, desired)
        if robot is not None:
            on_arm = {k: t for k, t in trajs.items() if isinstance(t, sim.ArmTrajectory)}
            summary["figures"].append(fig.joints_png(folder, setup.title, on_arm, robot))
    (folder / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


__all__ = ["EXPERIMENTS", "ExperimentSummary", "RunResult", "format_table", "run_experiment", "run_servo"]
