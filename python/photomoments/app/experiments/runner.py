"""Running one of the paper's experiments: every servo of its Setup from the same start, with
figures and a JSON summary."""

from __future__ import annotations

import contextlib
import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ... import checks, sim
from ...camera import Camera
from ...features import PCAFeature, VisualFeature, from_name
from ...servo import Servo
from ...sim.loop import Observer
from ...step import Step
from ..output import output_dir
from ..scenes import scene as bundled_scene
from .paper import EXPERIMENTS
from .results import ExperimentSummary, RunResult, arm_result, format_table, run_result
from .setup import Run
from .visp_views import example_views


def run_servo(
    camera: Camera, desired: np.ndarray, depth: float, run: Run, views: Callable[[int], np.ndarray] | None = None
) -> Servo:
    """The Servo of `run`. Its weight is the experiment's (the paper's a = 650 leaks on the
    border, as the Setup's notes say), not the user's: no BorderLeakWarning. A "pca" run
    learns its basis from `views(run.views)`."""
    feature: VisualFeature
    if run.features == "luminance":
        feature = from_name(run.features, camera, depth=depth, stencil=run.stencil)
    elif run.features == "dct":
        feature = from_name("dct", camera, depth=depth, stencil=run.stencil, components=run.components)
    elif run.features == "pca":
        if views is None:
            raise ValueError("a pca run needs its learning views")
        k = 32 if run.components is None else run.components
        feature = PCAFeature.learn(camera, views(run.views), components=k, depth=depth, stencil=run.stencil)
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


def _damping_schedule(servo: Servo, run: Run, then: Observer | None) -> Observer | None:
    """An observer that sets the servo's μ to run.mu_from[1] after iteration mu_from[0] − 1
    (so that iteration mu_from[0] uses it), then calls `then`."""
    if run.mu_from is None:
        return then
    start, mu = run.mu_from

    def observe(iteration: int, image: np.ndarray, step: Step, cMo: np.ndarray, velocity: np.ndarray) -> None:
        if iteration == start - 1:
            servo.mu = mu
        if then is not None:
            then(iteration, image, step, cMo, velocity)

    return observe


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
    scene = bundled_scene(setup.scene, width_m=setup.plane_width, height_m=setup.plane_height, renderer=renderer)
    cdMo = sim.pose((0, 0, setup.depth))
    start = setup.start_pose(cdMo)
    desired = scene.render(cam, cdMo)
    initial = scene.render(cam, start)
    limits = setup.velocity_limits if isinstance(setup.velocity_limits, tuple) else None
    if limits is None and (velocity_limits or setup.velocity_limits):
        limits = sim.VISP_VELOCITY_LIMITS

    def views(count: int) -> np.ndarray:  # the learning views of ViSP's mapping example
        w, h = scene.width_m, scene.height_m  # type: ignore[union-attr]
        return example_views(scene, cam, count, w, h, setup.depth)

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
            servo = run_servo(cam, sensed, setup.depth, run, views)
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
                observer=_damping_schedule(
                    servo, run, None if rec is None else rec.run(run.label, servo, sensed, cdMo)
                ),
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
