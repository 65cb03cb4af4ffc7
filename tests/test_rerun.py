"""Rerun recordings (record.py and --rerun), read back with rerun's own reader: the entities,
one frame per iteration, the values and images the law saw. Needs the extra photomoments[rerun]."""

from __future__ import annotations

import json
import warnings
from collections import defaultdict
from typing import Any

import numpy as np
import pytest

rr = pytest.importorskip("rerun")
import pyarrow as pa  # noqa: E402  (rerun-sdk's dependency)
from rerun.chunk import RrdReader  # noqa: E402

import photomoments as pm  # noqa: E402
from photomoments import sim  # noqa: E402
from photomoments.app import cli, record, scenes  # noqa: E402

# A wrong use of rerun's API only warns (RerunWarning): here it fails the test.
pytestmark = pytest.mark.filterwarnings("error::rerun.error_utils.RerunWarning")

GOAL = sim.pose((0, 0, 1.8))
START = sim.pose((0.1, -0.05, 1.9), (0, 0, 20))


class Entity:
    """What the file holds for one entity path: its static columns, and its temporal rows (the
    iteration of each, and each column)."""

    def __init__(self) -> None:
        self.static: dict[str, list[Any]] = {}
        self.iterations: list[int] = []
        self.columns: dict[str, list[Any]] = defaultdict(list)

    def at(self, column: str) -> dict[int, Any]:
        """The column's value at each iteration."""
        return dict(zip(self.iterations, self.columns[column], strict=True))


def contents(path) -> tuple[dict[str, Entity], str]:
    """{entity path: Entity} of the one recording in the file, and the recording's name."""
    reader = RrdReader(path)
    stores = reader.recordings()
    assert len(stores) == 1, stores
    out: dict[str, Entity] = defaultdict(Entity)
    name = ""
    for chunk in reader.stream(store=stores[0]).to_chunks():
        batch = chunk.to_record_batch()
        e = out[chunk.entity_path]
        # The columns of our data: not the row ids, nor rerun's wall-clock timestamps.
        cols = [f.name for f in batch.schema if f.name != "rerun.controls.RowId" and f.type.id != pa.timestamp("ns").id]
        if chunk.is_static:
            for col in cols:
                e.static[col] = batch.column(col).to_pylist()
            name = next((v[0][0] for k, v in e.static.items() if k.endswith(":name")), name)
        else:
            e.iterations += batch.column("iteration").to_pylist()
            for col in cols:
                e.columns[col] += batch.column(col).to_pylist()
    return dict(out), name


def run_entities(run: str, *, weight: bool = True, desired: bool = True) -> set[str]:
    """The entity paths a run logs (docs/recordings.md)."""
    paths = {
        f"/world/{run}/camera",
        f"/world/{run}/camera/image",
        f"/world/{run}/path",
        f"/{run}/desired",
        f"/{run}/difference",
        f"/{run}/errors",
        f"/{run}/error_norm",
        f"/{run}/log10_error_norm",
        f"/{run}/velocity",
    }
    if weight:
        paths.add(f"/{run}/weight")
    if desired:
        paths |= {f"/world/{run}/desired_camera", f"/{run}/pose_error/translation_m", f"/{run}/pose_error/rotation_deg"}
    return paths


def wpm_servo(cam: pm.Camera, desired: np.ndarray) -> pm.Servo:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pm.BorderLeakWarning)
        feature = pm.MomentFeatures(cam, dof=4, weight=pm.RadialWeight(a=650.0), depth=1.8)
    return pm.Servo(feature, desired, interaction="desired", gain=1.0)


def test_record_run_holds_every_entity_and_one_frame_per_iteration(tmp_path):
    cam = pm.Camera.default()
    scene = scenes.scene("photo")
    desired = scene.render(cam, GOAL)
    path = tmp_path / "sub" / "run.rrd"  # the folder is made
    traj = record.record_run(path, wpm_servo(cam, desired), scene, START, GOAL, label="WPM", iterations=6, dt=0.1)
    plain = sim.simulate(wpm_servo(cam, desired), scene, START, GOAL, iterations=6, dt=0.1)
    assert np.array_equal(traj.poses, plain.poses) and np.array_equal(traj.errors, plain.errors)  # unchanged
    assert traj.iterations == 6 and path.stat().st_size > 100_000

    got, name = contents(path)
    assert name == "run"  # the file's stem
    assert set(got) - {"/__properties"} == {"/world", "/world/plane"} | run_entities("WPM")
    frames = list(range(1, 7))
    for entity in run_entities("WPM"):
        e = got[entity]
        if entity.endswith(("/desired", "/weight", "/path", "/desired_camera")):
            assert not e.iterations and e.static, entity
        else:
            assert sorted(e.iterations) == frames, entity
    assert got["/WPM/errors"].static["SeriesLines:names"] == [["xn", "yn", "an", "alpha"]]
    assert got["/WPM/velocity"].static["SeriesLines:names"] == [list(record.VELOCITY_NAMES)]
    errors, norms, vels = (got[f"/WPM/{n}"].at("Scalars:scalars") for n in ("errors", "error_norm", "velocity"))
    t = got["/WPM/pose_error/translation_m"].at("Scalars:scalars")
    moves = got["/world/WPM/camera"].at("Transform3D:translation")
    for k in frames:
        np.testing.assert_allclose(errors[k], traj.errors[k - 1], rtol=1e-12)
        np.testing.assert_allclose(norms[k], [traj.error_norms[k - 1]], rtol=1e-12)
        np.testing.assert_allclose(vels[k], traj.velocities[k - 1], rtol=1e-12)
        assert t[k][0] == pytest.approx(sim.pose_error(traj.poses[k - 1], GOAL)[0], rel=1e-12)
        # The camera's pose oMc (float32 in the file): where the image of iteration k was taken.
        np.testing.assert_allclose(moves[k][0], np.linalg.inv(traj.poses[k - 1])[:3, 3], atol=1e-6)
    ((strip,),) = got["/world/WPM/path"].static["LineStrips3D:strips"]  # one row, one strip
    assert len(strip) == 6
    pinhole = got["/world/WPM/camera"].static
    assert pinhole["Pinhole:resolution"] == [[[640.0, 480.0]]]
    # Rerun's image_from_camera is column-major: [px, 0, 0, 0, py, 0, cx, cy, 1], pixel centres at +0.5.
    np.testing.assert_allclose(pinhole["Pinhole:image_from_camera"][0][0], [800, 0, 0, 0, 800, 0, 320.5, 240.5, 1])
    plane = got["/world/plane"].static["Mesh3D:vertex_positions"][0]
    np.testing.assert_allclose(np.abs(plane), [[scene.width_m / 2, scene.height_m / 2, 0]] * 4, rtol=1e-6)


def test_the_images_are_those_the_law_saw(tmp_path):
    # Through a noisy 8-bit sensor: the recording has the noisy frames, not re-rendered ones.
    cam = pm.Camera.default()
    scene = scenes.scene("photo")
    sensor = sim.sensor("8bit+noise")
    desired = sensor.capture(scene.render(cam, GOAL), frame=0)
    servo = wpm_servo(cam, desired)
    seen: dict[int, np.ndarray] = {}
    with record.Recording(tmp_path / "noisy.rrd", scene=scene, jpeg_quality=None, every=2) as rec:
        observer = rec.run("WPM", servo, desired, GOAL)

        def both(k, image, step, cMo, v):
            seen[k] = image.copy()
            observer(k, image, step, cMo, v)

        traj = sim.simulate(servo, scene, START, GOAL, iterations=5, dt=0.1, sensor=sensor, observer=both)
    assert traj.iterations == 5 and observer.frames == 5
    got, _ = contents(tmp_path / "noisy.rrd")
    assert sorted(got["/WPM/error_norm"].iterations) == [1, 2, 3, 4, 5]
    images = got["/world/WPM/camera/image"]
    assert sorted(images.iterations) == [1, 3, 5]  # every=2: the images of every other iteration
    (d,) = got["/WPM/desired"].static["Image:buffer"]
    assert np.array_equal(np.array(d, np.uint8).reshape(480, 640), np.rint(desired * 255).astype(np.uint8))
    clean = scene.render(cam, START)
    for k, buffer in images.at("Image:buffer").items():
        img = np.array(buffer, np.uint8).reshape(480, 640)
        assert np.array_equal(img, np.rint(seen[k] * 255).astype(np.uint8)), k  # exact: 8-bit codes
        diff = np.array(got["/WPM/difference"].at("Image:buffer")[k], np.uint8).reshape(480, 640)
        assert np.array_equal(diff, np.clip(128 + img.astype(int) - np.rint(desired * 255), 0, 255)), k
    first = np.array(images.at("Image:buffer")[1], np.uint8).reshape(480, 640)
    assert not np.array_equal(first, np.rint(clean * 255).astype(np.uint8))  # the noise is there


def test_luminance_has_no_weight_map_and_a_scene3d_its_quads(tmp_path):
    cam = pm.Camera(160, 120, 200.0, 200.0, 80.0, 60.0)
    scene = scenes.scene("table")
    goal = sim.pose((0, 0, 0.5))
    desired = scene.render(cam, goal)
    servo = pm.Servo(pm.LuminanceFeature(cam, depth=0.5), desired, mu=0.01)
    start = sim.pose((0.005, 0.0, 0.52))
    traj = record.record_run(tmp_path / "lum.rrd", servo, scene, start, goal, label="pure luminance", iterations=3)
    got, _ = contents(tmp_path / "lum.rrd")
    run = rr.escape_entity_path_part("pure luminance")
    quads = {f"/world/quads/{i}" for i in range(len(scene.quads))}
    assert set(got) - {"/__properties"} == {"/world"} | quads | run_entities(run, weight=False)
    assert got[f"/{run}/errors"].static["SeriesLines:names"] == [["|I - I*|"]]
    assert sorted(got[f"/{run}/error_norm"].iterations) == list(range(1, traj.iterations + 1))


def test_several_runs_in_one_recording_and_its_errors(tmp_path):
    cam = pm.Camera.default()
    scene = scenes.scene("photo")
    desired = scene.render(cam, GOAL)
    path = tmp_path / "two.rrd"
    with record.Recording(path, name="two runs") as rec:
        for label, n in (("a", 2), ("b", 4)):
            servo = wpm_servo(cam, desired)
            sim.simulate(servo, scene, START, GOAL, iterations=n, dt=0.1, observer=rec.run(label, servo, desired))
        with pytest.raises(ValueError, match="already has a run labelled 'a'"):
            rec.run("a", servo, desired)
        with pytest.raises(ValueError, match="desired_image"):
            rec.run("c", servo, desired[:10])
    assert repr(rec) == f"Recording({str(path)!r}, 2 runs, closed)"
    with pytest.raises(ValueError, match="closed"):
        rec.run("d", servo, desired)
    got, name = contents(path)
    assert name == "two runs"
    assert set(got) - {"/__properties"} == {"/world"} | run_entities("a", desired=False) | run_entities(
        "b", desired=False
    )
    assert sorted(got["/a/velocity"].iterations) == [1, 2] and sorted(got["/b/velocity"].iterations) == [1, 2, 3, 4]
    with pytest.raises(IsADirectoryError, match="is a folder"):
        record.Recording(tmp_path)
    with pytest.raises(ValueError, match="jpeg_quality"):
        record.Recording(tmp_path / "x.rrd", jpeg_quality=0)
    with pytest.raises(TypeError, match="observer"):
        record.record_run(tmp_path / "y.rrd", servo, scene, START, GOAL, observer=print)


def _frames(got: dict[str, Entity], run: str) -> list[int]:
    return sorted(got[f"/{rr.escape_entity_path_part(run)}/error_norm"].iterations)


def test_demo_flag_records_each_run(tmp_path, capsys):
    path = tmp_path / "demo.rrd"
    assert cli.main(["demo", "--out", str(tmp_path / "d"), "--iterations", "3", "--rerun", str(path)]) == 0
    assert f"recording in {path}" in capsys.readouterr().out
    summary = json.loads((tmp_path / "d" / "summary.json").read_text())
    got, name = contents(path)
    assert name == summary["title"]
    assert [r["method"] for r in summary["runs"]] == ["WPM", "UWPM", "luminance"]
    for r in summary["runs"]:
        assert _frames(got, r["method"]) == list(range(1, r["iterations"] + 1)) and r["iterations"] == 3
    assert "/world/plane" in got and "/WPM/weight" in got and "/luminance/weight" not in got
    assert "/UWPM/weight" not in got  # the uniform weight has no map


def test_a_folder_as_the_file_is_one_line(tmp_path, capsys):
    assert cli.main(["demo", "--out", str(tmp_path / "d"), "--iterations", "1", "--rerun", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert (
        err.startswith("photomoments: error: the recording path")
        and "is a folder" in err
        and len(err.splitlines()) == 1
    )


def test_experiment_flag_on_a_3d_scene(tmp_path, capsys):
    path = tmp_path / "vd.rrd"
    assert cli.main(["experiment", "v-d", "--out", str(tmp_path / "e"), "--iterations", "2", "--rerun", str(path)]) == 0
    got, _ = contents(path)
    assert {p for p in got if p.startswith("/world/quads/")} == {
        f"/world/quads/{i}" for i in range(len(scenes.scene("table").quads))
    }
    assert _frames(got, "WPM") == [1, 2]


def test_study_flag_records_one_start_outside_the_pool(tmp_path, capsys):
    out, path = tmp_path / "s", tmp_path / "study.rrd"
    argv = ["study", "--grid", "1", "--iterations", "4", "--method", "wpm", "luminance", "--workers", "2"]
    assert cli.main([*argv, "--out", str(out), "--rerun", str(path), "--rerun-start", "2"]) == 0
    assert "start 2 of every method recorded" in capsys.readouterr().out
    rows = [json.loads(line) for line in (out / "rows.jsonl").read_text().splitlines()]
    assert len(rows) == 6  # 1 x 1 grid, 3 depths, 2 methods: the study itself is whole
    got, name = contents(path)
    assert name.startswith("study, start 2: ") and "depth = 2" in name  # the third start: the third depth
    for method in ("wpm", "luminance"):
        (row,) = [r for r in rows if r["method"] == method and r["depth"] == 2.0]
        assert _frames(got, method) == list(range(1, row["iterations"] + 1))
    assert cli.main([*argv, "--out", str(out), "--rerun", str(path), "--rerun-start", "3"]) == 2
    assert "--rerun-start must be in 0..2" in capsys.readouterr().err


def test_a_desired_image_above_full_scale_warns(tmp_path):
    # 0-255 images with the default full_scale = 1 would be recorded white: a warning says so.
    cam = pm.Camera(64, 48, 80.0, 80.0, 32.0, 24.0)
    scene = sim.PlanarScene(pm.bundled_image(), 1.6)
    desired = scene.render(cam, sim.pose((0.0, 0.0, 1.0)))  # 0-255
    servo = pm.Servo(cam, desired, features="luminance")
    with record.Recording(tmp_path / "w.rrd") as rec, pytest.warns(UserWarning, match="full_scale=255"):
        rec.run("run", servo, desired)
