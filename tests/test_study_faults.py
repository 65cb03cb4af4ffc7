"""Faults during a study: a start that raises is recorded as an outcome and the study goes on;
a Dask worker killed mid-study leaves every start run exactly once in the output."""

from __future__ import annotations

import importlib
import json
import os
import signal
import sys
import threading
import time

import pytest

from photomoments.app.study import StudyConfig, run_study

# the module (the package's `execute` is its function of the same name)
execute = importlib.import_module("photomoments.app.study.execute")

CFG = StudyConfig(methods=("wpm",), grid=3, iterations=20)


def _keys(folder):
    rows = [json.loads(line) for line in (folder / "rows.jsonl").read_text().splitlines()]
    return rows, [(r["method"], r["x"], r["y"], r["depth"]) for r in rows]


@pytest.mark.parametrize(
    "workers", [1, pytest.param(2, marks=pytest.mark.skipif(sys.platform != "linux", reason="fork"))]
)
@pytest.mark.slow
def test_a_start_that_raises_is_an_outcome_and_the_study_goes_on(tmp_path, monkeypatch, workers):
    bad = list(CFG.start_poses())[4]
    real = execute.study_run

    def flaky(cfg, method, start):
        if start == bad:
            raise RuntimeError("the camera driver fell over")
        return real(cfg, method, start)

    monkeypatch.setattr(execute, "study_run", flaky)  # the pool forks: its workers see it too
    summary = run_study(CFG, tmp_path, workers=workers, progress=None)
    rows, keys = _keys(tmp_path)
    assert len(rows) == 27 and len(set(keys)) == 27
    (err,) = [r for r in rows if r["outcome"] == "error"]
    assert (err["x"], err["y"], err["depth"]) == bad[:3]
    assert err["status"] == "error: RuntimeError: the camera driver fell over" and not err["converged"]
    assert summary["wpm"]["errors"] == 1 and summary["wpm"]["runs"] == 27


@pytest.mark.slow
def test_a_killed_dask_worker_leaves_no_hole_and_no_duplicate(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            pids = list(client.run(os.getpid).values())
        result: dict = {}
        cfg = StudyConfig(methods=("wpm",), grid=3, iterations=80)  # long enough to kill a worker mid-way
        study = threading.Thread(
            target=lambda: result.update(s=run_study(cfg, tmp_path, scheduler=cluster.scheduler_address, progress=None))
        )
        study.start()
        rows = tmp_path / "rows.jsonl"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not (rows.is_file() and rows.read_text().count("\n") >= 3):
            time.sleep(0.01)
        assert study.is_alive() and rows.read_text().count("\n") < 27  # mid-study
        os.kill(pids[0], signal.SIGKILL)  # its nanny starts another; its tasks run again elsewhere
        study.join(timeout=300)
        assert not study.is_alive()
    rows_, keys = _keys(tmp_path)
    assert len(rows_) == 27 and len(set(keys)) == 27  # every start once: no hole, no duplicate
    assert all(r["outcome"] != "error" for r in rows_)
    assert result["s"]["wpm"]["runs"] == 27
