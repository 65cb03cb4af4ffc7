"""Many runs stepping together (sim.simulate_many, _core.measure_planes): every run the same
bits as sim.simulate's, whatever the batch size and the number of threads, a run's error its
own, and the laws that keep state one per run."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.app import scenes

CAM = pm.Camera.default()
SCENE = sim.PlanarScene(scenes.photograph(), 1.6)
GOAL = sim.pose((0.0, 0.0, 1.0))
DESIRED = SCENE.render(CAM, GOAL)
STARTS = [
    sim.pose((0.03, -0.02, 1.1), (0, 0, 8)),
    sim.pose((-0.02, 0.01, 0.95), (0, 0, -5)),
    sim.pose((0.01, 0.02, 1.04), (0, 0, 3)),
    sim.pose((0.0, -0.03, 1.08), (0, 0, -9)),
]
#: Per-pixel operations in the fused pass (gain, offset, an occluder, quantization), and none.
SENSORS = [
    sim.Sensor(bits=8, gain=1.1, offset=-0.02),
    None,
    sim.Sensor(occlusion=0.05, occlusion_value=0.7, seed=2),
    sim.Sensor(bits=10),
]


def _moments(photometric="raw", dof=4):
    return pm.MomentFeatures(CAM, dof=dof, depth=1.0, photometric=photometric, warn_border=False)


def _laws(kind):
    """Four laws of one kind, each run its own (the hybrid keeps its phase)."""
    if kind == "wpm":
        return [pm.Servo(_moments(), DESIRED, gain=1.0)] * 4
    if kind == "wpm-6dof-affine":
        return [pm.Servo(_moments("affine", 6), DESIRED, gain=1.0)] * 4
    if kind == "luminance":
        return [pm.Servo(pm.LuminanceFeature(CAM, dof=4, depth=1.0), DESIRED, gain=1.0, mu=0.0)] * 4
    assert kind == "hybrid"
    lum = pm.Servo(pm.LuminanceFeature(CAM, dof=4, depth=1.0), DESIRED, gain=1.0, mu=0.0)
    return [pm.HybridServo(pm.Servo(_moments(), DESIRED, gain=1.0), lum, switch_below=2e-3) for _ in range(4)]


def _same(a, b):
    for field in ("poses", "velocities", "errors", "error_norms"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert a.statuses == b.statuses and a.iterations == b.iterations and a.converged == b.converged


@pytest.mark.parametrize("kind", ["wpm", "wpm-6dof-affine", "luminance", "hybrid"])
def test_every_run_of_a_batch_is_the_run_alone(kind):
    alone = [
        sim.simulate(law, SCENE, s, GOAL, iterations=30, dt=0.5, sensor=q)
        for law, s, q in zip(_laws(kind), STARTS, SENSORS, strict=True)
    ]
    if kind != "luminance":  # runs that end apart (they leave the scene from 2 to 18 steps): the batch shrinks
        assert len({a.iterations for a in alone}) > 1
    for size in (1, 3, 4):
        laws, got = _laws(kind), []
        for i in range(0, 4, size):
            part = slice(i, i + size)
            got += sim.simulate_many(
                laws[part], SCENE, STARTS[part], GOAL, iterations=30, dt=0.5, sensors=SENSORS[part]
            )
        for a, b in zip(alone, got, strict=True):
            _same(a, b)
    if kind == "hybrid":  # the law switched in some runs: the phases interleaved in the batch
        laws = _laws(kind)
        sim.simulate_many(laws, SCENE, STARTS, GOAL, iterations=30, dt=0.5, sensors=SENSORS)
        assert any(1 in law.phases for law in laws)


def test_runs_off_the_fused_path_step_between_the_calls():
    """A blurred scene and a noisy sensor render their images; in a batch with fused runs."""
    law = pm.Servo(_moments(), DESIRED, gain=1.0)
    noisy = sim.Sensor(bits=8, noise=1 / 255, seed=4)
    sensors = [None, noisy, None, None]
    alone = [sim.simulate(law, SCENE, s, GOAL, iterations=12, sensor=q) for s, q in zip(STARTS, sensors, strict=True)]
    for a, b in zip(alone, sim.simulate_many(law, SCENE, STARTS, GOAL, iterations=12, sensors=sensors), strict=True):
        _same(a, b)
    blurred = sim.PlanarScene(scenes.photograph(), 1.6, blur=0.5)
    a = sim.simulate(law, blurred, STARTS[0], GOAL, iterations=8)
    _same(a, sim.simulate_many(law, blurred, STARTS[:1], GOAL, iterations=8)[0])


@pytest.fixture(scope="module")
def pca_laws():
    """PCA-VS on the photograph, learnt from 40 views about the goal, L̂ current and desired."""
    views = sim.learning_views(SCENE, CAM, GOAL, 40, seed=3)
    feature = pm.PCAFeature.learn(CAM, views, components=12, dof=4, depth=1.0)
    return {i: pm.Servo(feature, DESIRED, gain=0.5, interaction=i) for i in ("current", "desired")}


@pytest.mark.parametrize("interaction", ["current", "desired"])
def test_pca_in_the_fused_pass_and_in_batches_is_the_image_path(pca_laws, interaction):
    """PCA-VS's image rendered and projected in the core (one basis, the images of a batch
    together: rust/pca.rs project_many), the same bits as rendering, then measuring."""
    law = pca_laws[interaction]
    assert sim.fused.fused_step(law, SCENE) is not None
    sensors = SENSORS[:3] + [None] * 7
    starts = [sim.pose((0.004 * (i - 5), 0.003 * (i % 4), 1.0 + 0.01 * (i % 3)), (0, 0, i - 5)) for i in range(10)]
    image_path = [
        sim.simulate(law, SCENE, s, GOAL, iterations=12, dt=0.5, sensor=q, fused=False)
        for s, q in zip(starts, sensors, strict=True)
    ]
    assert len({round(float(t.error_norms[-1]), 6) for t in image_path}) > 5  # the runs differ
    # Ten runs: two projections of the basis a step (8, then 2), and one at a time.
    for got in (sim.simulate_many(law, SCENE, starts, GOAL, iterations=12, dt=0.5, sensors=sensors),):
        for a, b in zip(image_path, got, strict=True):
            _same(a, b)
    _same(image_path[0], sim.simulate(law, SCENE, starts[0], GOAL, iterations=12, dt=0.5, sensor=sensors[0]))
    m = sim.fused.measure([sim.fused.fused_step(law, SCENE).request(starts[0], None, None)])[0]
    measurement = pm.features.mapping.MappingMeasurement(m[4], None, None)
    with pytest.raises(ValueError, match="made without its image"):
        law.feature.interaction(measurement, (0.0, 0.0, 1.0))


class _BadOps:
    """A sensor whose per-pixel operations the core refuses from frame 3 on."""

    def capture(self, image, frame=0):
        return image

    def pixel_ops(self, frame, shape):
        return sim.PixelOps(gain=np.nan if frame >= 3 else 1.0)


def test_a_run_that_raises_raises_alone():
    law = pm.Servo(_moments(), DESIRED, gain=1.0)
    with pytest.raises(ValueError, match="gain") as alone:
        sim.simulate(law, SCENE, STARTS[1], GOAL, iterations=10, sensor=_BadOps())
    sensors = [None, _BadOps(), None, None]
    got = sim.simulate_many(law, SCENE, STARTS, GOAL, iterations=10, sensors=sensors, errors="return")
    assert isinstance(got[1], ValueError) and str(got[1]) == str(alone.value)
    for i in (0, 2, 3):
        _same(got[i], sim.simulate(law, SCENE, STARTS[i], GOAL, iterations=10))
    with pytest.raises(ValueError, match="gain"):
        sim.simulate_many(law, SCENE, STARTS, GOAL, iterations=10, sensors=sensors)


def test_bad_input_to_simulate_many():
    law = pm.Servo(_moments(), DESIRED, gain=1.0)
    with pytest.raises(ValueError, match=r"servos must be one law or one per start \(4\), got 2"):
        sim.simulate_many([law, law], SCENE, STARTS, GOAL)
    with pytest.raises(ValueError, match=r"sensors must be one per start \(4\), got 1"):
        sim.simulate_many(law, SCENE, STARTS, GOAL, sensors=[None])
    with pytest.raises(ValueError, match="errors must be 'raise' or 'return'"):
        sim.simulate_many(law, SCENE, STARTS, GOAL, errors="ignore")
    hybrid = _laws("hybrid")[0]
    with pytest.raises(ValueError, match="runs 0 and 1 share one HybridServo"):
        sim.simulate_many([hybrid, hybrid], SCENE, STARTS[:2], GOAL)
    kernel, mip = law.feature.engine._kernel, SCENE._mipmap()
    with pytest.raises(ValueError, match="jobs\\[0\\] must give a kernel"):
        pm._core.measure_planes([(None, None, None, None, None, mip, np.eye(3), True, 0.0, None)])
    with pytest.raises(ValueError, match=r"jobs\[0\]: g must be 3x3"):
        pm._core.measure_planes([(kernel, None, None, None, None, mip, np.eye(2), True, 0.0, None)])
    with pytest.raises(ValueError, match=r"jobs\[0\]: a plane is PCA-VS's only"):
        pm._core.measure_planes([(kernel, None, None, None, (0.0, 0.0, 1.0), mip, np.eye(3), True, 0.0, None)])
    assert sim.simulate_many(law, SCENE, [], GOAL) == []


_DIGEST = """
import hashlib, sys
sys.path.insert(0, {tests!r})
import numpy as np
from photomoments import sim
import test_batch as t
h = hashlib.sha256()
for kind in ("wpm", "luminance", "hybrid"):
    for r in sim.simulate_many(t._laws(kind), t.SCENE, t.STARTS, t.GOAL, iterations=20, dt=0.5, sensors=t.SENSORS):
        h.update(r.poses.tobytes()); h.update(r.velocities.tobytes())
print(h.hexdigest())
"""


def test_the_same_bits_whatever_the_number_of_threads():
    """The core's pool reads RAYON_NUM_THREADS once per process: one process per count."""
    code = _DIGEST.format(tests=os.path.dirname(__file__))
    digests = set()
    for threads in ("1", "2", "3"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        digests.add(out.stdout.strip())
    h = hashlib.sha256()
    for kind in ("wpm", "luminance", "hybrid"):
        for law, s, q in zip(_laws(kind), STARTS, SENSORS, strict=True):
            r = sim.simulate(law, SCENE, s, GOAL, iterations=20, dt=0.5, sensor=q)
            h.update(r.poses.tobytes())
            h.update(r.velocities.tobytes())
    assert digests == {h.hexdigest()}


# The study and the benchmark in batches: the same rows, resume and error rows as without.
def _study_rows(folder):
    return sorted((folder / "rows.jsonl").read_text().splitlines())


def test_a_study_in_batches_gives_the_same_rows_and_resumes(tmp_path, monkeypatch):
    from photomoments.app.study import StudyConfig, run_study
    from photomoments.app.study import run as study_run_module

    cfg = StudyConfig(methods=("wpm", "hybrid"), grid=3, depths=(1.8,), iterations=25)
    run_study(cfg, tmp_path / "one", workers=1)
    run_study(cfg, tmp_path / "batch", workers=1, batch=4)  # 9 starts a method: batches of 4, 4, 1
    assert _study_rows(tmp_path / "batch") == _study_rows(tmp_path / "one")
    part = tmp_path / "part"
    part.mkdir()
    (part / "config.json").write_text((tmp_path / "one" / "config.json").read_text())
    lines = (tmp_path / "one" / "rows.jsonl").read_text().splitlines()
    (part / "rows.jsonl").write_text("\n".join(lines[:5]) + "\n")
    run_study(cfg, part, workers=1, batch=4, resume=True)
    assert _study_rows(part) == _study_rows(tmp_path / "one")
    # A start whose run raises: its error row, the other runs of its batch as before.
    bad = list(cfg.start_poses())[2]
    real = study_run_module.current_sensor

    class Broken:
        def capture(self, image, frame=0):
            raise RuntimeError("the camera driver fell over")

    monkeypatch.setattr(study_run_module, "current_sensor", lambda c, s: Broken() if s == bad else real(c, s))
    run_study(cfg, tmp_path / "fault", workers=1, batch=4)
    rows = [json.loads(r) for r in _study_rows(tmp_path / "fault")]
    errors = [r for r in rows if r["outcome"] == "error"]
    assert len(rows) == 18 and len(errors) == 2 and {(r["x"], r["y"], r["depth"]) for r in errors} == {bad[:3]}
    assert errors[0]["status"] == "error: RuntimeError: the camera driver fell over"
    start = lambda r: (r["x"], r["y"], r["depth"], r["rx"], r["ry"], r["rz"])  # noqa: E731
    others = [json.loads(r) for r in _study_rows(tmp_path / "one")]
    assert sorted(json.dumps(r) for r in rows if r["outcome"] != "error") == sorted(
        json.dumps(r) for r in others if start(r) != tuple(bad)
    )
    with pytest.raises(ValueError, match="batch must be a whole number of runs, at least 1, got 0"):
        run_study(cfg, tmp_path / "zero", batch=0)


def _untimed(folder):
    rows = [json.loads(r) for r in (folder / "rows.jsonl").read_text().splitlines()]
    return sorted(json.dumps({k: v for k, v in r.items() if k != "seconds"}) for r in rows)


def test_a_benchmark_in_batches_gives_the_same_rows_and_error_rows(tmp_path):
    from photomoments.app.bench.runner import BenchConfig, bench_batch, bench_task, run_bench

    cfg = BenchConfig(methods=("wpm", "luminance", "hybrid"), perturbations=("none", "lighting:0.2"), starts=4)
    run_bench(cfg, tmp_path / "one", workers=1)
    run_bench(cfg, tmp_path / "batch", workers=1, batch=3)  # 4 runs a cell: batches of 3 and 1
    assert _untimed(tmp_path / "batch") == _untimed(tmp_path / "one")
    tasks = [("random-6dof", "texture", "wpm", "none", i, 4, 0) for i in (0, 7, 2)]  # start 7 does not exist
    rows = bench_batch(tasks)
    assert rows[1]["status"].startswith("error: ValueError: start must be 0 to 3") and rows[1]["start"] == 7
    for task, row in zip(tasks[::2], rows[::2], strict=True):
        alone = bench_task(task)
        assert {k: v for k, v in row.items() if k != "seconds"} == {k: v for k, v in alone.items() if k != "seconds"}
    assert all(r["seconds"] > 0 for r in rows[::2])
