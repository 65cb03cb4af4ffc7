"""One run of the study, and the rules that name its outcome."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypedDict

from ... import sim
from ...camera import Camera
from ...features import MomentFeatures
from ...step import Status
from .. import laws
from ..laws import Law, LawOptions
from ..methods import parse_method
from ..output import number, ssd
from .config import Start, StudyConfig
from .learnt import learn_pca
from .scene import current_sensor, desired_image, scene_of

if TYPE_CHECKING:
    from ..record import Recording


class StudyRow(TypedDict):
    """One row of the study (rows.jsonl, rows.csv): the start (x, y, depth and the angles rx,
    ry, rz in degrees, as StudyConfig.start_poses gives them), then the outcome."""

    method: str
    x: float
    y: float
    depth: float
    rx: float
    ry: float
    rz: float
    iterations: int
    converged: bool
    outcome: str
    status: str
    final_error_norm: float | None
    final_ssd: float | None
    translation_error_m: float | None
    rotation_error_deg: float | None


#: The columns of rows.csv, in order: StudyRow's keys.
ROW_FIELDS: tuple[str, ...] = tuple(StudyRow.__annotations__)


def law_options(cfg: StudyConfig) -> LawOptions:
    """What the study gives every method's law (app/laws.py): its dof, Ẑ*, gain and defaults."""
    return LawOptions(
        dof=cfg.dof,
        depth=cfg.desired_depth,
        gain=cfg.gain,
        a=cfg.a,
        hybrid_switch=cfg.hybrid_switch,
        orientation=cfg.orientation,
        shift=cfg.shift,
        shift_mode=cfg.shift_mode,
    )


def moment_feature(cfg: StudyConfig, method: str, camera: Camera) -> MomentFeatures:
    """WPM or UWPM features at the study's options (app/laws.py)."""
    return laws.moment_feature(method, camera, law_options(cfg))


def method_servo(cfg: StudyConfig, method: str, camera: Camera) -> Law:
    """The law of a study method (app/laws.py: its options, else the config's or the family's
    defaults), on the desired image; a pca method's basis learnt first (learnt.py)."""
    pca = learn_pca(cfg, method)[0] if parse_method(method).name == "pca" else None
    return laws.build_law(method, camera, desired_image(cfg), law_options(cfg), pca=pca)


def study_run(cfg: StudyConfig, method: str, start: Start, *, recording: Recording | None = None) -> StudyRow:
    """One run of the study from `start` (StudyConfig.start_poses). Returns the row
    (ROW_FIELDS). `recording` (a record.Recording) records the run, labelled by the method."""
    cam, scene, cdMo = Camera.default(), scene_of(cfg), sim.pose((0, 0, cfg.desired_depth))
    servo = method_servo(cfg, method, cam)
    observer = None if recording is None else recording.run(method, servo, desired_image(cfg), cdMo)
    tr = sim.simulate(
        servo, scene, cfg.start_pose(start), cdMo, sensor=current_sensor(cfg, start), observer=observer,
        **_loop_options(cfg, method),
    )  # fmt: skip
    return _row_of(cfg, method, start, tr)


def study_runs(cfg: StudyConfig, method: str, starts: Sequence[Start]) -> list[StudyRow]:
    """`study_run(cfg, method, s)` of each of `starts`, the runs stepping together
    (sim.simulate_many: the same rows); a run that raises gives its error row."""
    cam, scene, cdMo = Camera.default(), scene_of(cfg), sim.pose((0, 0, cfg.desired_depth))
    servos = [method_servo(cfg, method, cam) for _ in starts]  # one each: a hybrid keeps its phase
    trs = sim.simulate_many(
        servos, scene, [cfg.start_pose(s) for s in starts], cdMo, sensors=[current_sensor(cfg, s) for s in starts],
        errors="return", **_loop_options(cfg, method),
    )  # fmt: skip
    return [
        error_row(method, s, t) if isinstance(t, Exception) else _row_of(cfg, method, s, t)
        for s, t in zip(starts, trs, strict=True)
    ]


def _loop_options(cfg: StudyConfig, method: str) -> dict[str, Any]:
    """sim.simulate's options for a run of `method`: the dense methods (features in intensity
    units) have no feature threshold, and a noisy sensor none that can be met: the SSD and
    pose criteria decide."""
    return {
        "iterations": cfg.iterations,
        "dt": cfg.dt,
        "threshold": cfg.threshold if _has_features(cfg, method) else 0.0,
        "true_depth": False,
        "velocity_limits": sim.VISP_VELOCITY_LIMITS if cfg.velocity_limits else None,
    }


def _has_features(cfg: StudyConfig, method: str) -> bool:
    return parse_method(method).name in ("wpm", "uwpm", "hybrid") and cfg.criterion == "paper"


def _row_of(cfg: StudyConfig, method: str, start: Start, tr: sim.Trajectory) -> StudyRow:
    """The row of a run's Trajectory: its outcome by the study's criteria (classify)."""
    ok_status = tr.status not in (sim.StopReason.LEFT_SCENE, Status.LOST, None)
    # The SSD criterion compares exact images, whatever the sensor the servo saw.
    cam = Camera.default()
    exact_ssd = (
        ssd(scene_of(cfg).render(cam, tr.poses[-1]), desired_image(cfg, sensed=False)) if ok_status else math.inf
    )
    black, white = cfg.scene_levels  # the SSD in the texture's own 0-255 scale, whatever its levels
    final_ssd = exact_ssd / (cfg.intensity_scale * (white - black)) ** 2
    t_err, r_err = tr.final_translation_error, tr.final_rotation_error_deg
    has_features = _has_features(cfg, method)
    outcome = classify(
        cfg, ok_status, has_features and tr.converged, final_ssd, t_err, r_err, has_features=has_features
    )
    norm = number(tr.error_norms[-1]) if len(tr.error_norms) else None
    status = str(tr.status or "none")
    return row(method, start, tr.iterations, outcome, status, norm, number(final_ssd), number(t_err), number(r_err))


def record_start(cfg: StudyConfig, index: int, path: Path | str) -> list[StudyRow]:
    """Every method of the study from its start number `index` (in StudyConfig.start_poses'
    order, from 0), in this process, recorded into the .rrd file `path` (record.py; the extra
    photomoments[rerun]), each method a run labelled by its name. Returns the runs' rows: the
    study's own rows for that start."""
    from ..record import Recording

    starts = list(cfg.start_poses())
    if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(starts):
        raise ValueError(f"the start to record must be a number in 0..{len(starts) - 1}, got {index!r}")
    start = starts[index]
    name = f"study, start {index}: " + ", ".join(
        f"{k} = {v:g}" for k, v in zip(("x", "y", "depth", "rx", "ry", "rz"), start, strict=True)
    )
    with Recording(path, scene=scene_of(cfg), full_scale=cfg.intensity_scale, name=name) as rec:
        return [study_run(cfg, method, start, recording=rec) for method in cfg.methods]


def row(
    method: str,
    start: Start,
    iterations: int,
    outcome: str,
    status: str,
    final_error_norm: float | None = None,
    final_ssd: float | None = None,
    translation_error_m: float | None = None,
    rotation_error_deg: float | None = None,
) -> StudyRow:
    """The row of a run of `method` from `start`."""
    x, y, z, rx, ry, rz = start
    return StudyRow(
        method=method,
        x=x,
        y=y,
        depth=z,
        rx=rx,
        ry=ry,
        rz=rz,
        iterations=iterations,
        converged=outcome == "converged",
        outcome=outcome,
        status=status,
        final_error_norm=final_error_norm,
        final_ssd=final_ssd,
        translation_error_m=translation_error_m,
        rotation_error_deg=rotation_error_deg,
    )


def error_row(method: str, start: Start, error: BaseException) -> StudyRow:
    """The row of a start whose run raised: outcome "error", the message in `status`."""
    return row(method, start, 0, "error", f"error: {type(error).__name__}: {error}"[:300])


def classify(
    cfg: StudyConfig,
    ok_status: bool,
    features_converged: bool,
    final_ssd: float,
    t_err: float,
    r_err: float,
    has_features: bool = True,
) -> str:
    """The outcome of one run: "converged" (the paper's criterion: ‖e‖ below the threshold,
    SSD below ssd_max, and, as the paper reports for its converged runs, the pose within
    t_max_m and r_max_deg); "above-threshold" (at the pose by SSD and pose error, but ‖e‖
    stayed above the threshold); "wrong-equilibrium" (the features, or for luminance the
    images, agree but the pose does not); "failed" (anything else: diverged, left the scene,
    still on its way). Luminance has no feature threshold: the SSD and pose decide."""
    at_pose = ok_status and final_ssd < cfg.ssd_max and t_err < cfg.t_max_m and r_err < cfg.r_max_deg
    if at_pose and (features_converged or not has_features):
        return "converged"
    if at_pose:
        return "above-threshold"
    if ok_status and (features_converged or final_ssd < cfg.ssd_max):
        return "wrong-equilibrium"
    return "failed"
