"""Running one of the paper's experiments: every servo of its Setup from the same start, with
figures and a JSON summary."""

from __future__ import annotations

import contextlib
import json
import math
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from .. import sim
from ..camera import Camera
from ..features import from_name
from ..scenes import scene as bundled_scene
from ..servo import Servo
from ..weights import BorderLeakWarning
from .paper import EXPERIMENTS, Run, Setup


def ssd(image: np.ndarray, desired: np.ndarray) -> float:
    """Σ (I - I*)² / N_pix on the 0-255 scale (images in [0, 1])."""
    d = (np.asarray(image, np.float64) - np.asarray(desired, np.float64)) * 255.0
    return float(np.mean(d * d))


def number(v: float) -> float | None:
    """A float for JSON: None for NaN or infinity."""
    v = float(v)
    return v if math.isfinite(v) else None


def output_dir(out: Path | str) -> Path:
    """`out`, created and checked writable (an OSError that names it otherwise)."""
    path = Path(out)
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise OSError(f"cannot write to the output folder {path}: {e.strerror or e}") from None
    return path


def quiet_servo(camera: Camera, desired: np.ndarray, depth: float, run: Run) -> Servo:
    """The Servo of `run`, without the BorderLeakWarning of the paper's a = 650 (known)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BorderLeakWarning)
        options: dict[str, Any] = (
            dict(stencil=run.stencil)
            if run.features == "luminance"
            else dict(shift=run.shift, shift_mode=run.shift_mode, orientation=run.orientation)
        )
        feature = from_name(run.features, camera, weight=run.weight, depth=depth, **options)
        return Servo(feature, desired, interaction=run.interaction, gain=run.gain, mu=run.mu)


def run_experiment(
    name: str,
    out: Path | str,
    iterations: int | None = None,
    figures: bool = True,
    *,
    renderer: str = "exact",
    sensor: str | None = None,
    velocity_limits: bool = False,
    recording: Path | str | None = None,
    arm: bool = False,
) -> dict[str, Any]:
    """Run experiment `name` (a key of EXPERIMENTS); write summary.json and the figures into
    `out`; return the summary. `renderer` ("exact", "opencv") renders the scene, `sensor`
    (a name of sim.SENSORS; None: the experiment's own) captures every image the servos see,
    `velocity_limits` applies ViSP's simulated camera's. The final SSD compares exact images.
    `recording`: an .rrd file to record every run into, each under its label (photomoments.record; the
    extra photomoments[rerun]); the runs' times then include the recording's. `arm` puts the
    camera on the simulated Viper 850 (sim.viper850(), the extra photomoments[robot]) and adds
    joints.png."""
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}: choose one of {', '.join(EXPERIMENTS)}")
    setup = EXPERIMENTS[name]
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
    results, trajs = [], {}
    with contextlib.ExitStack() as stack:
        rec = None
        if recording is not None:
            from ..record import Recording

            rec = stack.enter_context(Recording(recording, scene=scene, name=setup.title))
        for run in setup.runs:
            sensed = camera_sensor.capture(desired, frame=0)
            servo = quiet_servo(cam, sensed, setup.depth, run)
            t0 = time.perf_counter()
            tr = _simulate(
                robot,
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
            )
            final = scene.render(cam, tr.poses[-1]) if tr.status != "left-scene" else None
            results.append(_result(run, tr, final, desired, time.perf_counter() - t0, cdMo, setup.stop_below))
            trajs[run.label] = tr
            if isinstance(tr, sim.ArmTrajectory) and robot is not None:
                results[-1]["arm"] = _arm_result(tr, robot)
    summary: dict[str, Any] = dict(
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
        from .. import figures as fig

        summary["figures"] = fig.experiment_figures(folder, setup.title, trajs, cdMo, initial, desired)
        if robot is not None:
            on_arm = {k: t for k, t in trajs.items() if isinstance(t, sim.ArmTrajectory)}
            summary["figures"].append(fig.joints_png(folder, setup.title, on_arm, robot))
    (folder / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def _result(
    run: Run,
    tr: sim.Trajectory,
    final: np.ndarray | None,
    desired: np.ndarray,
    seconds: float,
    cdMo: np.ndarray,
    stop_below: float | None = None,
) -> dict:
    # The residual: the final camera in the desired camera's frame, as the paper reports it.
    offset = cdMo @ np.linalg.inv(tr.poses[-1])
    return dict(
        method=run.label,
        features=run.features,
        orientation=run.orientation,
        shift=run.shift,
        shift_mode=run.shift_mode,
        interaction=run.interaction,
        gain=run.gain,
        iterations=tr.iterations,
        converged=bool(tr.converged),
        status=str(tr.status or "none"),
        final_error_norm=number(tr.error_norms[-1]) if len(tr.error_norms) else None,
        final_translation_error_m=number(tr.final_translation_error),
        final_rotation_error_deg=number(tr.final_rotation_error_deg),
        final_offset_mm=[round(1e3 * float(v), 6) for v in offset[:3, 3]],
        final_thetau_deg=[round(float(v), 6) for v in np.degrees(sim.thetau(offset[:3, :3]))],
        final_ssd=number(ssd(final, desired)) if final is not None else None,
        seconds=round(seconds, 3),
        ms_per_step=round(1e3 * seconds / max(tr.iterations, 1), 3),
        # A stop test on ‖I - I*‖ means something for luminance only.
        **(
            dict(first_below=_first_below(tr, stop_below, cdMo))
            if stop_below is not None and run.features == "luminance"
            else {}
        ),
    )


def _simulate(
    robot: sim.Arm | None, servo: Servo, scene: Any, start: np.ndarray, goal: np.ndarray, **options: Any
) -> sim.Trajectory:
    """sim.simulate, or sim.simulate_arm with the camera on `robot`."""
    if robot is None:
        return sim.simulate(servo, scene, start, goal, **options)
    return sim.simulate_arm(servo, scene, robot, start, goal, **options)


def _arm_result(tr: sim.ArmTrajectory, arm: sim.Arm) -> dict[str, Any]:
    """What the arm did in a run: the joints at the start and the end (deg), how many steps the
    joint speed limits slowed, the closest a joint came to a limit, the smallest singular
    value of the camera Jacobian, and why the arm stopped the run ("" if it did not)."""
    margins = np.degrees([arm.margins(q) for q in tr.joints])
    j = int(np.argmin(margins.min(axis=0)))
    return dict(
        joints_start_deg=[round(float(v), 4) for v in np.degrees(tr.joints[0])],
        joints_final_deg=[round(float(v), 4) for v in np.degrees(tr.joints[-1])],
        velocity_limited_steps=tr.velocity_limited_steps,
        closest_to_a_limit=dict(joint=j + 1, margin_deg=round(float(margins[:, j].min()), 4)),
        smallest_jacobian_sv=number(tr.jacobian_sv_min.min()) if len(tr.jacobian_sv_min) else None,
        stop_reason=tr.stop_reason,
        object_in_base_frame=np.round(tr.bMo, 6).tolist(),
    )


def _first_below(tr: sim.Trajectory, bound: float, cdMo: np.ndarray) -> dict | None:
    """The first iteration (from 1) whose error norm is below `bound`, and the pose error
    after its step, or None: where a stop test (ViSP's example: after the move) would stop."""
    below = np.flatnonzero(np.asarray(tr.error_norms) < bound)
    if not len(below):
        return None
    k = int(below[0])
    t, r = sim.pose_error(tr.poses[k + 1], cdMo)
    return dict(iteration=k + 1, translation_error_m=number(t), rotation_error_deg=number(r))


def format_table(summary: dict[str, Any]) -> str:
    """The runs of an experiment summary as a text table."""
    w = max([12] + [len(r["method"]) for r in summary["runs"]])
    rows = [
        f"{'method':<{w}} {'iterations':>10} {'t error (m)':>12} {'R error (deg)':>14} {'SSD':>10}  converged  status"
    ]
    for r in summary["runs"]:
        t = "-" if r["final_translation_error_m"] is None else f"{r['final_translation_error_m']:.2e}"
        a = "-" if r["final_rotation_error_deg"] is None else f"{r['final_rotation_error_deg']:.2e}"
        s = "-" if r["final_ssd"] is None else f"{r['final_ssd']:.3g}"
        conv = "yes" if r["converged"] else "no"
        rows.append(f"{r['method']:<{w}} {r['iterations']:>10} {t:>12} {a:>14} {s:>10}  {conv:<9}  {r['status']}")
    return "\n".join(rows)


__all__ = ["EXPERIMENTS", "Run", "Setup", "format_table", "output_dir", "run_experiment", "ssd"]
