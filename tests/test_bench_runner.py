"""`photomoments bench` (app/bench/runner.py): the outputs, resume to the same rows, a run that
raises as a row, the configuration checked, and a local Dask cluster giving the same rows."""

from __future__ import annotations

import json

import pytest

from killing import kill_after
from photomoments.app import cli
from photomoments.app.bench.runner import BenchConfig, bench_task, run_bench
from pngs import check_figures

# Two runs a task (--batch 2): the kill tests find a batch written and the next one not.
BENCH = ["bench", "--method", "wpm", "luminance", "--starts", "4", "--seed", "3", "--batch", "2", "--workers", "1"]


def _rows(folder):
    return sorted((folder / "rows.jsonl").read_text().splitlines())


def _same(rows_a, rows_b):
    strip = lambda rows: sorted(json.dumps({k: v for k, v in json.loads(r).items() if k != "seconds"}) for r in rows)  # noqa: E731
    return strip(rows_a) == strip(rows_b)


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "whole"
    assert cli.main([*BENCH, "--out", str(out)]) == 0
    return out


def test_the_outputs(whole, capsys):
    rows = [json.loads(r) for r in _rows(whole)]
    assert len(rows) == 8 and {r["method"] for r in rows} == {"wpm", "luminance"}
    assert (whole / "rows.csv").read_text().count("\n") == 9
    summary = json.loads((whole / "summary.json").read_text())
    cells = {c["cell"]["method"]: c for c in summary["cells"]}
    for m, c in cells.items():
        conv = sum(r["converged"] for r in rows if r["method"] == m)
        assert c["runs"] == 4 and c["converged"] == conv
        lo, hi = c["ci95"]
        assert lo <= c["rate"] <= hi
    assert len(summary["paired"]) == 1 and summary["errors"] == 0
    board = (whole / "leaderboard.md").read_text()
    assert "## random-6dof, texture, none" in board and "`wpm`" in board and "`luminance`" in board
    check_figures(whole, ["rate_by_method.png", "rate_by_distance.png", "rate_by_scene.png"])


def test_resume_runs_only_the_missing_and_gives_the_same_rows(whole, tmp_path):
    out = tmp_path / "part"
    out.mkdir()
    (out / "config.json").write_text((whole / "config.json").read_text())
    lines = (whole / "rows.jsonl").read_text().splitlines()
    (out / "rows.jsonl").write_text("\n".join(lines[:3]) + "\n" + lines[3][:30])  # killed mid-line
    assert cli.main([*BENCH, "--resume", str(out)]) == 0
    assert _same(_rows(out), _rows(whole))
    assert cli.main([*BENCH[:-4], "--seed", "4", "--workers", "1", "--resume", str(out)]) == 2  # another config
    assert cli.main([*BENCH, "--resume", str(tmp_path / "empty")]) == 2


def _untimed_cells(f):
    return [{k: v for k, v in c.items() if k != "ms_per_iteration"} for c in json.loads(f.read_text())["cells"]]


def _kill_after(out, n_rows: int) -> None:
    kill_after(BENCH, out, n_rows, timeout=120)


@pytest.mark.slow
@pytest.mark.parametrize("n_rows", [1, 5])
def test_a_killed_benchmark_resumes_to_the_uninterrupted_rows(whole, tmp_path, n_rows):
    out = tmp_path / "killed"
    _kill_after(out, n_rows)
    assert not (out / "summary.json").exists()
    assert 0 < len(_rows(out)) < 8
    assert cli.main([*BENCH, "--resume", str(out)]) == 0
    assert _same(_rows(out), _rows(whole))
    assert _untimed_cells(out / "summary.json") == _untimed_cells(whole / "summary.json")


def test_a_run_that_raises_is_a_row():
    row = bench_task(("random-6dof", "file:/nowhere/wall.png@2", "wpm", "none", 0, 4, 0))  # the file went
    assert (
        row["status"].startswith("error: ValueError") and "no file /nowhere" in row["status"] and not row["converged"]
    )


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(protocols=("nowhere",)), "nowhere"),
        (dict(scenes=("nowhere",)), "nowhere"),
        (dict(methods=("wpm", "wpm:")), "nothing after"),
        (dict(methods=("wpm", "wpm")), "each once"),
        (dict(perturbations=("fog:1",)), "fog"),
        (dict(starts=0), "starts must be at least 1"),
    ],
)
def test_bad_configurations_are_named(kw, match):
    with pytest.raises(ValueError, match=match):
        BenchConfig(**kw)


@pytest.mark.slow
def test_a_local_dask_cluster_gives_the_same_rows(whole, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        cfg = BenchConfig(methods=("wpm", "luminance"), starts=4, seed=3)
        run_bench(cfg, tmp_path, scheduler=cluster.scheduler_address)
    assert _same(_rows(tmp_path), _rows(whole))


def test_a_texture_file_from_the_command_line(tmp_path):
    import cv2
    import numpy as np

    from photomoments.app.scenes import bundled_texture

    cv2.imwrite(str(tmp_path / "wall.png"), (255 * bundled_texture()).astype(np.uint8))
    args = ["bench", "--method", "wpm", "--starts", "4", "--seed", "3", "--workers", "1"]
    assert (
        cli.main([*args, "--texture", str(tmp_path / "wall.png"), "--plane-width", "3.2", "--out", str(tmp_path / "o")])
        == 0
    )
    rows = [json.loads(r) for r in _rows(tmp_path / "o")]
    assert {r["scene"] for r in rows} == {f"file:{tmp_path / 'wall.png'}@3.2"} and len(rows) == 4
    assert cli.main([*args, "--texture", str(tmp_path / "wall.png"), "--out", str(tmp_path / "p")]) == 2  # no width


def test_v_d_runs_once_on_its_table_whatever_the_scenes():
    cfg = BenchConfig(protocols=("v-d", "random-6dof"), scenes=("texture", "hopper"), starts=2)
    tasks = cfg.tasks()
    assert {t[1] for t in tasks if t[0] == "v-d"} == {"table"}
    assert {t[1] for t in tasks if t[0] == "random-6dof"} == {"texture", "hopper"}
    assert len(tasks) == 2 + 2 * 2
