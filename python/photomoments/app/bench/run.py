"""One run of the benchmark: a protocol's start, on a scene, by a method, under a
perturbation; the pieces of this package put together (protocols.py, scenes.py, perturb.py,
app/laws.py), and the row the statistics (summary.py) read. The runner that runs many of them
on the study's pool and Dask back-ends, with resume, is runner.py.

The plane of a scene is scaled to the protocol: `scenes.py` sizes each one for the default
camera at 1.8 m, and a protocol with another camera or depth sees the same share of it
(width × Z*/1.8 × the ratio of the cameras' fields of view), unless the protocol names its
own plane width (look-at: dlvs's 0.8 m). v-d runs on its own 3-D scene, the table of boxes
(its rows say scene "table", whatever the scenes asked). The desired image is rendered exact;
the perturbation changes the current images, the depth and camera the law is told, and its
delay. pca learns its basis first (learnt.py), once per process and cell.
"""

from __future__ import annotations

import functools
import math
import time
import zlib
from dataclasses import dataclass
from typing import Any, TypedDict

import numpy as np

from ... import sim
from ...camera import Camera
from ..laws import LawOptions, build_law
from ..methods import canonical, parse_method
from ..output import number, ssd
from ..scenes import table_with_objects
from .learnt import learn_pca
from .perturb import Perturbation, RunPerturbation
from .protocol_starts import Start
from .protocols import Protocol, protocol
from .scenes import bench_scene


class BenchRow(TypedDict):
    """One run: the cell (protocol, scene, method, perturbation), the start (its index, label
    and displacement), the outcome (`converged` by the protocol's rule), and what it took."""

    protocol: str
    scene: str
    method: str
    perturbation: str
    start: int
    label: str
    start_translation_m: float
    start_rotation_deg: float
    converged: bool
    status: str
    iterations: int
    translation_error_m: float | None
    rotation_error_deg: float | None
    final_ssd: float | None
    seconds: float


def plane_width(p: Protocol, scene: str) -> float:
    """The scene's plane width for protocol `p` (see the module's docstring)."""
    if p.plane_width is not None:
        return p.plane_width
    base, default = bench_scene(scene).width_m, Camera.default()
    fov = (p.camera.width / p.camera.px) / (default.width / default.px)
    return base * (p.depth / 1.8) * fov


def scene_of(protocol_name: str, scene: str) -> str:
    """The scene a protocol runs `scene` on: its own for a protocol that has one in 3-D
    (v-d: "table"), else `scene`."""
    return "table" if protocol(protocol_name).name == "v-d" else scene


@functools.lru_cache(maxsize=8)
def _scene(protocol_name: str, scene: str) -> sim.PlanarScene | sim.Scene3D:
    p = protocol(protocol_name)
    if scene_of(p.name, scene) == "table":
        return table_with_objects()
    return sim.PlanarScene(bench_scene(scene).texture(), plane_width(p, scene))


@functools.lru_cache(maxsize=8)
def _starts(protocol_name: str, count: int | None, seed: int) -> tuple[Start, ...]:
    return tuple(protocol(protocol_name).starts(count, seed))


def run_seed(seed: int, start: int, perturbation: str) -> int:
    """The seed of one run's perturbation: from the benchmark's seed, the start and the
    perturbation's text, so that each run draws its own and the same run the same."""
    return int(np.random.SeedSequence([seed, start, zlib.crc32(perturbation.encode())]).generate_state(1)[0])


class _Current:
    """A RunPerturbation's current-image transform where simulate takes a sensor."""

    def __init__(self, run: RunPerturbation) -> None:
        self.run = run

    def capture(self, image: np.ndarray, frame: int = 0) -> np.ndarray:
        return self.run.current(image, frame)

    def pixel_ops(self, frame: int, shape: tuple[int, int]) -> sim.PixelOps | None:
        return self.run.pixel_ops(frame, shape)


@dataclass(frozen=True)
class _Run:
    """One run set up: its protocol, start, scene, desired image and law, and simulate's
    arguments."""

    p: Protocol
    scene: str
    method: str
    perturbation: str
    index: int
    start: Start
    world: sim.PlanarScene | sim.Scene3D
    desired: np.ndarray
    law: sim.Law
    sensor: _Current | None
    setup_seconds: float  # the desired image and the law (not a pca basis: learnt once, apart)


def _setup(
    protocol_name: str, scene: str, method: str, perturbation: str, start: int, count: int | None, seed: int
) -> _Run:
    p = protocol(protocol_name)
    method, perturb, scene = canonical(method), Perturbation.parse(perturbation), scene_of(protocol_name, scene)
    starts = _starts(p.name, count, seed)
    if not 0 <= start < len(starts):
        raise ValueError(f"start must be 0 to {len(starts) - 1} (the protocol's {len(starts)} starts), got {start}")
    world = _scene(p.name, scene)
    pca = learn_pca(p.name, world, method) if parse_method(method).name == "pca" else None  # not timed
    t0 = time.perf_counter()
    desired = world.render(p.camera, p.cdMo)
    run = perturb.for_run(run_seed(seed, start, str(perturb)))
    options = LawOptions(dof=p.dof, depth=run.depth(p.depth), gain=p.gain)
    law = run.wrap(build_law(method, run.law_camera(p.camera), desired, options, pca=pca), camera=p.camera)
    sensor = None if run.leaves_pixels else _Current(run)  # None: the fused pass may run
    seconds = time.perf_counter() - t0
    return _Run(p, scene, method, str(perturb), start, starts[start], world, desired, law, sensor, seconds)


def _loop_options(p: Protocol, fused: bool) -> dict[str, Any]:
    return {
        "iterations": p.iterations,
        "dt": p.dt,
        "threshold": 0.0,
        "true_depth": False,
        "velocity_limits": p.velocity_limits,
        "fused": fused,
    }


def bench_run(
    protocol_name: str,
    scene: str,
    method: str,
    perturbation: str,
    start: int,
    *,
    count: int | None = None,
    seed: int = 0,
    fused: bool = True,
) -> BenchRow:
    """The run from start number `start` of `protocol_name`'s `count` starts drawn with `seed`
    (None: the protocol's default count), on `scene`, by `method` (app/methods.py), under
    `perturbation` (perturb.py's text: "none", "lighting:0.2", ...). `fused` is sim.simulate's
    (False: every image rendered, the path before issue 21; benches/workload.py compares)."""
    r = _setup(protocol_name, scene, method, perturbation, start, count, seed)
    t0 = time.perf_counter()
    tr = sim.simulate(r.law, r.world, r.start.cMo, r.p.cdMo, sensor=r.sensor, **_loop_options(r.p, fused))
    return _row(r, tr, r.setup_seconds + time.perf_counter() - t0)


def bench_runs(
    protocol_name: str,
    scene: str,
    method: str,
    perturbation: str,
    starts: list[int],
    *,
    count: int | None = None,
    seed: int = 0,
) -> list[BenchRow | Exception]:
    """`bench_run` of each of `starts` (one cell), the runs stepping together
    (sim.simulate_many: the same rows but for `seconds`, the batch's time shared out by
    iterations); a run that raises gives its exception in its place."""
    runs: list[_Run | Exception] = []
    for i in starts:
        try:
            runs.append(_setup(protocol_name, scene, method, perturbation, i, count, seed))
        except Exception as e:
            runs.append(e)
    ready = [r for r in runs if isinstance(r, _Run)]
    if not ready:
        return [r for r in runs if isinstance(r, Exception)]
    p, t0 = ready[0].p, time.perf_counter()
    trs = sim.simulate_many(
        [r.law for r in ready], ready[0].world, [r.start.cMo for r in ready], p.cdMo,
        sensors=[r.sensor for r in ready], errors="return", **_loop_options(p, True),
    )  # fmt: skip
    # The batch's time (its laws built, then its steps) shared out by iterations.
    seconds = time.perf_counter() - t0 + sum(r.setup_seconds for r in ready)
    total = max(1, sum(t.iterations for t in trs if isinstance(t, sim.Trajectory)))
    result = iter(trs)
    out: list[BenchRow | Exception] = []
    for r in runs:
        t = r if isinstance(r, Exception) else next(result)
        out.append(t if isinstance(t, Exception) else _row(r, t, seconds * t.iterations / total))  # type: ignore[arg-type]
    return out


def _row(r: _Run, tr: sim.Trajectory, seconds: float) -> BenchRow:
    p, s = r.p, r.start
    left = tr.status in (sim.StopReason.LEFT_SCENE, None)
    status = str(tr.status)
    try:
        final_ssd = math.inf if left else ssd(r.world.render(p.camera, tr.poses[-1]), r.desired)
    except ValueError:  # the last step took the camera behind the plane (no step after it saw it)
        left, status, final_ssd = True, str(sim.StopReason.LEFT_SCENE), math.inf
    return BenchRow(
        protocol=p.name,
        scene=r.scene,
        method=r.method,
        perturbation=r.perturbation,
        start=r.index,
        label=s.label,
        start_translation_m=s.translation_m,
        start_rotation_deg=s.rotation_deg,
        converged=bool(not left and p.success(s.cMo, tr.poses[-1], final_ssd)),
        status=status,
        iterations=tr.iterations,
        translation_error_m=number(tr.final_translation_error),
        rotation_error_deg=number(tr.final_rotation_error_deg),
        final_ssd=number(final_ssd),
        seconds=round(seconds, 3),
    )
