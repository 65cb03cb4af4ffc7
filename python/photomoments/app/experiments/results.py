"""What an experiment reports, typed: one `RunResult` per servo of its Setup and the
`ExperimentSummary` (summary.json), and the table the command prints."""

from __future__ import annotations

from typing import Any, TypedDict

import numpy as np

from ... import sim
from ..output import number, ssd
from .setup import Run


class FirstBelow(TypedDict):
    """Where a stop test on ‖e‖ (ViSP's example: after the move) would have stopped."""

    iteration: int
    translation_error_m: float | None
    rotation_error_deg: float | None


class Closest(TypedDict):
    joint: int
    margin_deg: float


class ArmResult(TypedDict):
    """What the arm did in a run (see arm_result)."""

    joints_start_deg: list[float]
    joints_final_deg: list[float]
    velocity_limited_steps: int
    closest_to_a_limit: Closest
    smallest_jacobian_sv: float | None
    stop_reason: str
    object_in_base_frame: list[list[float]]


class _RunResult(TypedDict):
    method: str
    features: str
    orientation: str
    shift: float | str
    shift_mode: str
    interaction: str
    gain: float
    iterations: int
    converged: bool
    status: str
    final_error_norm: float | None
    final_translation_error_m: float | None
    final_rotation_error_deg: float | None
    final_offset_mm: list[float]
    final_thetau_deg: list[float]
    final_ssd: float | None
    seconds: float
    ms_per_step: float


class RunResult(_RunResult, total=False):
    """One servo of an experiment: its options, outcome and final pose; `first_below` for a
    luminance, DCT or PCA run of a Setup with `stop_below`, `arm` for a run on the arm."""

    first_below: FirstBelow | None
    arm: ArmResult


class ExperimentSummary(TypedDict):
    """summary.json of an experiment."""

    experiment: str
    title: str
    scene: str
    plane_width_m: float | None
    renderer: str
    sensor: str
    velocity_limits: list[float] | None
    arm: dict[str, Any] | None
    desired_depth_m: float
    start: dict[str, list[float]]
    dt: float
    paper: str
    notes: list[str]
    runs: list[RunResult]
    figures: list[str]


def run_result(
    run: Run,
    tr: sim.Trajectory,
    final: np.ndarray | None,
    desired: np.ndarray,
    seconds: float,
    cdMo: np.ndarray,
    stop_below: float | None = None,
) -> RunResult:
    """The result of one run: `final` the exact image at its last pose (None if it left)."""
    # The residual: the final camera in the desired camera's frame, as the paper reports it.
    offset = cdMo @ np.linalg.inv(tr.poses[-1])
    result = RunResult(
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
    )
    if stop_below is not None and run.features in ("luminance", "dct", "pca"):  # a stop test on ‖s - s*‖
        result["first_below"] = first_below(tr, stop_below, cdMo)
    return result


def arm_result(tr: sim.ArmTrajectory, arm: sim.Arm) -> ArmResult:
    """What the arm did in a run: the joints at the start and the end (deg), how many steps the
    joint speed limits slowed, the closest a joint came to a limit, the smallest singular
    value of the camera Jacobian, and why the arm stopped the run ("" if it did not)."""
    margins = np.degrees([arm.margins(q) for q in tr.joints])
    j = int(np.argmin(margins.min(axis=0)))
    return ArmResult(
        joints_start_deg=[round(float(v), 4) for v in np.degrees(tr.joints[0])],
        joints_final_deg=[round(float(v), 4) for v in np.degrees(tr.joints[-1])],
        velocity_limited_steps=tr.velocity_limited_steps,
        closest_to_a_limit=Closest(joint=j + 1, margin_deg=round(float(margins[:, j].min()), 4)),
        smallest_jacobian_sv=number(tr.jacobian_sv_min.min()) if len(tr.jacobian_sv_min) else None,
        stop_reason=tr.stop_reason,
        object_in_base_frame=np.round(tr.bMo, 6).tolist(),
    )


def first_below(tr: sim.Trajectory, bound: float, cdMo: np.ndarray) -> FirstBelow | None:
    """The first iteration (from 1) whose error norm is below `bound`, and the pose error
    after its step, or None: where a stop test (ViSP's example: after the move) would stop."""
    below = np.flatnonzero(np.asarray(tr.error_norms) < bound)
    if not len(below):
        return None
    k = int(below[0])
    t, r = sim.pose_error(tr.poses[k + 1], cdMo)
    return FirstBelow(iteration=k + 1, translation_error_m=number(t), rotation_error_deg=number(r))


def format_table(summary: ExperimentSummary) -> str:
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
