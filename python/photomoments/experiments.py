"""The paper's simulations as functions: IV-A, V-A, V-B (one servo run per method, with
figures and a JSON summary), and the V-C convergence study (many starts, in parallel).

Every run renders the bundled, seeded scenes of `scenes.SCENES` with the planar simulator;
nothing is downloaded, and the same command gives the same numbers.
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import sim
from .camera import Camera
from .control import Servo
from .scenes import SCENES
from .weights import BorderLeakWarning, RadialWeight


@dataclass
class Run:
    """One servo of an experiment: a label and the Servo's keyword arguments."""

    label: str
    servo: dict
    true_depth: bool = True


@dataclass
class Setup:
    name: str
    title: str
    scene: str
    depth: float  # desired pose: fronto-parallel at this depth (m)
    start: tuple  # the start camera in the desired frame: (t (m), Rxyz (deg))
    runs: list[Run]
    iterations: int = 300
    dt: float = 0.1
    paper: str = ""
    notes: list[str] = field(default_factory=list)
    plane_width: float | None = None  # default: the scene's (scenes.SCENES)


EXPERIMENTS = {
    "iv-a": Setup(
        "iv-a",
        "IV-A: UWPM, 6 dof, target on a black surround, large displacement",
        "target",
        1.5,
        ((-1.0, 1.0, -1.0), (25.0, 10.0, 55.0)),
        [
            Run("UWPM", dict(features="uwpm6", interaction="current", gain=1.0)),
            Run("luminance", dict(features="luminance", gain=1.0, mu=0.01)),
        ],
        iterations=300,
        paper="UWPM: exponential decrease, straight camera path; pure luminance diverges (final error ~1e9)",
        notes=["the paper gives |t| = (1, 1, 1) m and R = (25, 10, 55) deg without signs; t = (-1, 1, -1) keeps the target in view"],
    ),
    "v-a": Setup(
        "v-a",
        "V-A: WPM, 6 dof, content entering and leaving the view",
        "photo",
        1.0,
        ((0.01, -0.01, 0.02), (1.0, -1.0, 3.0)),
        [
            Run("WPM", dict(features="wpm6", interaction="current", gain=1.5, weight=RadialWeight(650.0))),
            Run("UWPM", dict(features="uwpm6", interaction="current", gain=1.5)),
            Run("luminance", dict(features="luminance", gain=1.5, mu=0.01)),
        ],
        iterations=200,
        paper="WPM converges; UWPM diverges after about 25 iterations; pure luminance diverges",
        notes=[
            "the paper does not give the V-A displacement; this small one makes content enter and leave the view",
            "the scene is matplotlib's sample photograph on a 1.6 m plane; WPM uses the paper's a = 650",
            "on the procedural texture (scenes.bundled_texture) WPM needs a = 1200: a = 650 leaves the scene there",
        ],
    ),
    "v-b": Setup(
        "v-b",
        "V-B: WPM, 4 dof, 100 deg about the optical axis",
        "texture",
        1.0,
        ((0.05, 0.04, 0.25), (0.0, 0.0, 100.0)),
        [
            Run("WPM a=650, mean L, Z*=1", dict(features="wpm4", interaction="mean", gain=2.0), true_depth=False),
            Run("WPM a=1200, current L, true Z", dict(features="wpm4", interaction="current", gain=2.0, weight=RadialWeight(1200.0))),
        ],
        iterations=800,
        dt=0.05,
        paper="converges to 0.29 deg and (-0.07, -0.48, 0.61) mm (mean L, Z* = 1, lambda = 2)",
        notes=[
            "alpha (eq. 33) is defined modulo pi; the weighted alpha error at the start reads 77.5 deg, not 100",
            "the paper's configuration (a = 650, mean L, Z* = 1) leaves the scene here; a = 1200 with the current L and the true depth reaches the pose",
        ],
        plane_width=3.2,
    ),
}


def _scene(name: str, width_m: float | None = None) -> sim.PlanarScene:
    factory, width = SCENES[name]
    return sim.PlanarScene(factory(), width if width_m is None else width_m)


def _quiet_servo(camera, desired, **kw) -> Servo:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BorderLeakWarning)
        return Servo(camera, desired, **kw)


def ssd(image, desired) -> float:
    """Σ (I - I*)² / N_pix on the 0-255 scale (images in [0, 1])."""
    d = (np.asarray(image, np.float64) - np.asarray(desired, np.float64)) * 255.0
    return float(np.mean(d * d))


def run_experiment(name: str, out: Path | str, iterations: int | None = None, figures: bool = True) -> dict:
    """Run experiment `name` (a key of EXPERIMENTS); write summary.json and the figures into
    `out`; return the summary."""
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}: choose one of {', '.join(EXPERIMENTS)}")
    setup = EXPERIMENTS[name]
    out = _out_dir(out)
    cam = Camera.default()
    scene = _scene(setup.scene, setup.plane_width)
    cdMo = sim.pose((0, 0, setup.depth))
    start = np.linalg.inv(sim.pose(*setup.start)) @ cdMo
    desired = scene.render(cam, cdMo)
    initial = scene.render(cam, start)
    n_iter = setup.iterations if iterations is None else int(iterations)
    results, trajs = [], {}
    for run in setup.runs:
        servo = _quiet_servo(cam, desired, depth=setup.depth, **run.servo)
        t0 = time.perf_counter()
        tr = sim.simulate(servo, scene, start, cdMo, iterations=n_iter, dt=setup.dt, true_depth=run.true_depth)
        final = scene.render(cam, tr.poses[-1]) if tr.statuses[-1] != "left-scene" else None
        results.append(
            dict(
                method=run.label,
                features=run.servo["features"],
                interaction=run.servo.get("interaction", "desired"),
                gain=run.servo.get("gain", 1.0),
                iterations=tr.iterations,
                converged=bool(tr.converged),
                status=tr.statuses[-1] if tr.statuses else "none",
                final_error_norm=_num(tr.error_norms[-1]) if len(tr.error_norms) else None,
                final_translation_error_m=_num(tr.final_translation_error),
                final_rotation_error_deg=_num(tr.final_rotation_error_deg),
                final_ssd=_num(ssd(final, desired)) if final is not None else None,
                seconds=round(time.perf_counter() - t0, 3),
            )
        )
        trajs[run.label] = tr
    summary = dict(
        experiment=setup.name,
        title=setup.title,
        scene=setup.scene,
        plane_width_m=scene.width_m,
        desired_depth_m=setup.depth,
        start=dict(t_m=list(setup.start[0]), r_deg=list(setup.start[1])),
        dt=setup.dt,
        paper=setup.paper,
        notes=setup.notes,
        runs=results,
        figures=[],
    )
    if figures:
        from . import figures as fig

        summary["figures"] = fig.experiment_figures(out, setup, trajs, cdMo, initial, desired)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _out_dir(out) -> Path:
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise OSError(f"cannot write to the output folder {out}: {e.strerror or e}") from None
    return out


def format_table(summary: dict) -> str:
    w = max([12] + [len(r["method"]) for r in summary["runs"]])
    rows = [f"{'method':<{w}} {'iterations':>10} {'t error (m)':>12} {'R error (deg)':>14} {'SSD':>10}  converged  status"]
    for r in summary["runs"]:
        t = "-" if r["final_translation_error_m"] is None else f"{r['final_translation_error_m']:.2e}"
        a = "-" if r["final_rotation_error_deg"] is None else f"{r['final_rotation_error_deg']:.2e}"
        s = "-" if r["final_ssd"] is None else f"{r['final_ssd']:.3g}"
        rows.append(f"{r['method']:<{w}} {r['iterations']:>10} {t:>12} {a:>14} {s:>10}  {'yes' if r['converged'] else 'no':<9}  {r['status']}")
    return "\n".join(rows)


# ---------------------------------------------------------------------------------------
# V-C: the convergence study

METHODS = {"wpm": "wpm", "uwpm": "uwpm", "luminance": "luminance"}

#: Plane widths of the bundled scenes in the study: large enough to fill the view from 2.2 m
#: turned by 25 degrees (checked by check_study_scene).
STUDY_PLANE_WIDTH = {"blocks": 3.0, "texture": 3.2, "photo": 3.2}


@dataclass(frozen=True)
class StudyConfig:
    methods: tuple = ("wpm", "uwpm", "luminance")
    scene: str = "blocks"
    texture_path: str | None = None
    plane_width: float | None = None
    dof: int = 4
    gain: float = 1.0
    a: float = 650.0  # the radial weight of WPM
    grid: int = 9
    depths: tuple = (1.8, 1.9, 2.0)
    desired_depth: float = 1.8
    span: float = 0.2
    rotation_deg: float = 25.0
    iterations: int = 300
    dt: float = 0.1
    threshold: float = 1e-10
    ssd_max: float = 1.0
    t_max_m: float = 1e-3
    r_max_deg: float = 1.0
    blur: float = 0.0  # Gaussian blur of every rendered image (camera optics), in image pixels
    surround: bool = False  # let the plane's black surround enter the view (no fill check)

    def starts(self):
        xs = np.linspace(-self.span, self.span, self.grid) if self.grid > 1 else np.array([0.0])
        for z in self.depths:
            for y in xs:
                for x in xs:
                    yield (float(x), float(y), float(z))


_CACHE: dict = {}


def _study_scene(cfg: StudyConfig) -> sim.PlanarScene:
    key = (cfg.scene, cfg.texture_path, cfg.plane_width, cfg.blur)
    if key not in _CACHE:
        if cfg.texture_path:
            from .image import load_image

            tex = load_image(cfg.texture_path).astype(np.float32)
            tex /= max(float(tex.max()), 1.0)
            _CACHE[key] = sim.PlanarScene(tex, cfg.plane_width, blur=cfg.blur)
        else:
            factory, _ = SCENES[cfg.scene]
            _CACHE[key] = sim.PlanarScene(factory(), STUDY_PLANE_WIDTH[cfg.scene], blur=cfg.blur)
    return _CACHE[key]


def study_run(cfg: StudyConfig, method: str, start_xyz) -> dict:
    """One run of the study: from the start (x, y, depth) turned by the rotation about the
    optical axis, with L̂ = L_s(s*, Ẑ*)."""
    cam = Camera.default()
    scene = _study_scene(cfg)
    cdMo = sim.pose((0, 0, cfg.desired_depth))
    x, y, z = start_xyz
    cMo = sim.pose((x, y, z), (0, 0, cfg.rotation_deg))
    key = ("desired", id(scene), cfg.desired_depth)
    if key not in _CACHE:
        _CACHE[key] = scene.render(cam, cdMo)
    desired = _CACHE[key]
    if method == "luminance":
        servo = _quiet_servo(cam, desired, features="luminance", depth=cfg.desired_depth, gain=cfg.gain, dof=cfg.dof)
        threshold = 0.0  # no feature threshold: the SSD and pose criteria decide
    else:
        weight = RadialWeight(cfg.a) if method == "wpm" else None
        servo = _quiet_servo(cam, desired, features=f"{method}{cfg.dof}", depth=cfg.desired_depth, gain=cfg.gain,
                             interaction="desired", weight=weight)
        threshold = cfg.threshold
    tr = sim.simulate(servo, scene, cMo, cdMo, iterations=cfg.iterations, dt=cfg.dt, threshold=threshold, true_depth=False)
    ok_status = tr.statuses[-1] not in ("left-scene", "lost") if tr.statuses else False
    final_ssd = ssd(scene.render(cam, tr.poses[-1]), desired) if ok_status else math.inf
    t_err, r_err = tr.final_translation_error, tr.final_rotation_error_deg
    outcome = classify(cfg, ok_status, method != "luminance" and bool(tr.converged), final_ssd, t_err, r_err,
                       has_features=method != "luminance")
    converged = outcome == "converged"
    return dict(
        method=method,
        x=x,
        y=y,
        depth=z,
        iterations=tr.iterations,
        converged=converged,
        outcome=outcome,
        status=tr.statuses[-1] if tr.statuses else "none",
        final_error_norm=_num(tr.error_norms[-1]) if len(tr.error_norms) else None,
        final_ssd=_num(final_ssd),
        translation_error_m=_num(t_err),
        rotation_error_deg=_num(r_err),
    )


def classify(cfg: StudyConfig, ok_status: bool, features_converged: bool, final_ssd: float, t_err: float,
             r_err: float, has_features: bool = True) -> str:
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


def _study_task(args):
    return study_run(*args)


def check_study_scene(cfg: StudyConfig) -> None:
    """A ValueError if the plane does not fill the view at the farthest starts."""
    cam = Camera.default()
    scene = _study_scene(cfg)
    probe = sim.PlanarScene(np.ones_like(scene.texture), scene.width_m, background=0.0)
    for z in (max(cfg.depths), cfg.desired_depth):
        for x in (-cfg.span, cfg.span):
            for y in (-cfg.span, cfg.span):
                img = probe.render(cam, sim.pose((x, y, z), (0, 0, cfg.rotation_deg)))
                if img.min() < 0.5:
                    raise ValueError(
                        f"the plane ({scene.width_m:g} m wide) does not fill the view from "
                        f"(x, y, depth) = ({x:g}, {y:g}, {z:g}) m: use a larger --plane-width, "
                        "or --surround to let its black surround in"
                    )


def run_study(cfg: StudyConfig, out, workers: int | None = None, scheduler: str | None = None,
              progress=sys.stderr) -> dict:
    """Run the V-C protocol for every method in `cfg`, in parallel (a local process pool of
    `workers`, or a Dask cluster at `scheduler`); write rows.jsonl and rows.csv as runs
    finish, then summary.json and the convergence map. Returns the summary. A
    KeyboardInterrupt keeps the rows already written and re-raises."""
    for m in cfg.methods:
        if m not in METHODS:
            raise ValueError(f"unknown method {m!r}: choose among {', '.join(METHODS)}")
    if cfg.dof not in (4, 6):
        raise ValueError(f"--dof must be 4 or 6, got {cfg.dof}")
    if cfg.grid < 1:
        raise ValueError(f"--grid must be >= 1, got {cfg.grid}")
    if cfg.iterations < 1:
        raise ValueError(f"--iterations must be >= 1, got {cfg.iterations}")
    for name, value in (("gain", cfg.gain), ("dt", cfg.dt)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"--{name} must be finite and > 0, got {value}")
    for name, value in (("a", cfg.a), ("blur", cfg.blur), ("threshold", cfg.threshold)):
        if not (math.isfinite(value) and value >= 0):
            raise ValueError(f"--{name} must be finite and >= 0, got {value}")
    out = _out_dir(out)
    if cfg.surround:
        _study_scene(cfg)  # still a clear error now for a bad texture or blur
    else:
        check_study_scene(cfg)
    tasks = [(cfg, m, s) for m in cfg.methods for s in cfg.starts()]
    rows = []
    fields = ["method", "x", "y", "depth", "iterations", "converged", "outcome", "status",
              "final_error_norm", "final_ssd", "translation_error_m", "rotation_error_deg"]
    t0 = time.perf_counter()
    with open(out / "rows.jsonl", "w") as fj, open(out / "rows.csv", "w", newline="") as fc:
        writer = csv.DictWriter(fc, fieldnames=fields)
        writer.writeheader()

        def record(row):
            rows.append(row)
            fj.write(json.dumps(row) + "\n")
            fj.flush()
            writer.writerow(row)
            fc.flush()
            if progress is not None:
                _progress(progress, len(rows), len(tasks), t0)

        try:
            for row in _execute(tasks, workers, scheduler):
                record(row)
        finally:
            if progress is not None:
                progress.write("\n")
    summary = study_summary(rows, cfg)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    config = {k: (list(v) if isinstance(v, tuple) else v) for k, v in cfg.__dict__.items()}
    config["seconds"] = round(time.perf_counter() - t0, 1)
    (out / "config.json").write_text(json.dumps(config, indent=2))
    from . import figures as fig

    fig.convergence_map(out / "convergence_map.png", rows, cfg)
    return summary


def _execute(tasks, workers, scheduler):
    if scheduler:
        try:
            from dask.distributed import Client, as_completed
        except ImportError:
            raise ValueError("--scheduler needs dask.distributed: pip install 'dask[distributed]'") from None
        try:
            client = Client(scheduler, timeout=10)
        except (OSError, TimeoutError) as e:
            raise ValueError(f"cannot reach the Dask scheduler at {scheduler}: {e}") from None
        try:
            futures = client.map(_study_task, tasks, pure=False)
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            client.close()
        return
    n = workers or os.cpu_count() or 1
    if n <= 1:
        for t in tasks:
            yield _study_task(t)
        return
    import multiprocessing as mp

    ctx = mp.get_context("fork") if hasattr(os, "fork") else mp.get_context()
    pool = ctx.Pool(n)
    try:
        yield from pool.imap_unordered(_study_task, tasks)
        pool.close()
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.join()


def _progress(stream, done, total, t0):
    if not getattr(stream, "isatty", lambda: False)() and done % max(1, total // 10) and done != total:
        return  # in a log, one line per tenth
    width = 30
    fill = int(width * done / total)
    rate = done / max(time.perf_counter() - t0, 1e-9)
    eta = (total - done) / rate if rate > 0 else 0
    stream.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {done}/{total} runs, {eta:5.0f} s left")
    stream.flush()


def study_summary(rows, cfg: StudyConfig | None = None) -> dict:
    """{method: {"runs", "converged", "rate", ...}} from the rows."""
    out = {}
    for m in sorted({r["method"] for r in rows}):
        rs = [r for r in rows if r["method"] == m]
        conv = sum(1 for r in rs if r["converged"])
        wrong = sum(1 for r in rs if r["outcome"] == "wrong-equilibrium")
        above = sum(1 for r in rs if r["outcome"] == "above-threshold")
        ok = [r for r in rs if r["converged"]]
        out[m] = dict(
            runs=len(rs),
            converged=conv,
            rate=conv / len(rs) if rs else 0.0,
            wrong_equilibrium=wrong,
            above_threshold=above,
            max_translation_error_m=max((r["translation_error_m"] for r in ok), default=None),
            max_rotation_error_deg=max((r["rotation_error_deg"] for r in ok), default=None),
        )
    return out


def format_rates(summary: dict) -> str:
    lines = [f"{'method':<12} {'runs':>5} {'converged':>10} {'rate':>8} {'at pose, ‖e‖ > thr.':>20} {'wrong eq.':>10}"]
    for m, s in summary.items():
        lines.append(f"{m:<12} {s['runs']:>5} {s['converged']:>10} {100 * s['rate']:>7.1f}% "
                     f"{s['above_threshold']:>20} {s['wrong_equilibrium']:>10}")
    return "\n".join(lines)


__all__ = ["EXPERIMENTS", "StudyConfig", "format_rates", "format_table", "run_experiment", "run_study", "ssd"]
