"""One run of the benchmark (app/bench/run.py): the pieces put together, the row, the seeds."""

from __future__ import annotations

import pytest

from photomoments.app.bench.protocols import protocol
from photomoments.app.bench.run import BenchRow, bench_run, plane_width, run_seed


def test_a_random_6dof_run_by_wpm_reaches_the_pose():
    # The nearest bin (0-2 cm, 0-2 deg) on the procedural texture, 6-dof WPM at the study's
    # gain: measured 3.0e-6 m after 300 iterations (the protocol's rule: within 1 mm, 1 deg).
    row = bench_run("random-6dof", "texture", "wpm", "none", 0, count=4, seed=3)
    assert set(row) == set(BenchRow.__annotations__)
    assert row["method"] == "wpm" and row["perturbation"] == "none" and row["label"].startswith("0-2")
    assert row["converged"] and row["status"] == "ok" and row["translation_error_m"] < 1e-5
    again = bench_run("random-6dof", "texture", "wpm", "none", 0, count=4, seed=3)
    assert {k: v for k, v in again.items() if k != "seconds"} == {k: v for k, v in row.items() if k != "seconds"}


def test_a_perturbation_changes_the_run_and_is_echoed():
    clean = bench_run("random-6dof", "texture", "wpm:a=650", "none", 1, count=4, seed=3)
    lit = bench_run("random-6dof", "texture", "wpm:a=650", "lighting:0.2", 1, count=4, seed=3)
    assert lit["perturbation"] == "lighting:0.2" and clean["method"] == lit["method"] == "wpm:a=650"
    assert lit["translation_error_m"] != clean["translation_error_m"]


def test_seeds_and_widths():
    assert run_seed(0, 1, "none") == run_seed(0, 1, "none") != run_seed(0, 2, "none")
    assert run_seed(0, 1, "none") != run_seed(1, 1, "none") and run_seed(0, 1, "none") != run_seed(0, 1, "blur:1")
    assert plane_width(protocol("look-at"), "texture") == 0.8  # dlvs's plane
    # random-6dof: the default camera at 1.8 m, so the registry's own width
    from photomoments.app.bench.scenes import bench_scene

    assert plane_width(protocol("random-6dof"), "brick") == pytest.approx(bench_scene("brick").width_m, rel=1e-12)


@pytest.mark.parametrize(
    "args,match",
    [
        (("v-d", "texture", "wpm", "none", 0), "3-D scene"),
        (("random-6dof", "texture", "pca", "none", 0), "pca learns its basis"),
        (("random-6dof", "texture", "wpm", "none", 9), "start must be 0 to 3"),
        (("random-6dof", "texture", "sift", "none", 0), "unknown method 'sift'"),
        (("random-6dof", "texture", "wpm", "fog:1", 0), "fog"),
        (("random-6dof", "nowhere", "wpm", "none", 0), "nowhere"),
    ],
)
def test_bad_runs_are_named(args, match):
    with pytest.raises(ValueError, match=match):
        bench_run(*args, count=4, seed=3)
