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


@pytest.mark.slow  # 16 s: 300 renders of the 3-D scene
def test_v_d_runs_on_its_table_of_boxes():
    # VD_START's box, start 0 of 4 (seed 3): WPM 4 dof, mean L at Z* = 0.5 m everywhere;
    # measured 0.91 mm and 0.0056 deg after the protocol's 300 iterations (the floor the
    # experiment's notes explain), inside the rule's 1 mm.
    row = bench_run("v-d", "hopper", "wpm", "none", 0, count=4, seed=3)
    assert row["scene"] == "table" and row["protocol"] == "v-d"
    assert row["converged"] and 0.8e-3 < row["translation_error_m"] < 1e-3


@pytest.mark.slow  # 17 s: 200 views learnt, two runs of 7 s
def test_pca_learns_its_basis_then_runs():
    # random-6dof's nearest bin on the texture; the basis from 200 views over twice the
    # protocol's extent (learnt.py), learnt once: the second run reuses it.
    from photomoments.app.bench import learnt

    learnt.learn_pca.cache_clear()
    row = bench_run("random-6dof", "texture", "pca", "none", 0, count=4, seed=3)
    assert row["method"] == "pca" and row["status"] == "ok"
    assert row["converged"] and row["translation_error_m"] < 1e-13  # measured 5.5e-15 m
    bench_run("random-6dof", "texture", "pca", "none", 1, count=4, seed=3)
    assert learnt.learn_pca.cache_info().hits >= 1 and learnt.learn_pca.cache_info().misses == 1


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
        (("random-6dof", "file:/nowhere/wall.png@2", "wpm", "none", 0), "no file /nowhere"),
        (("random-6dof", "file:wall.png", "wpm", "none", 0), "file:PATH@WIDTH"),
        (("random-6dof", "texture", "wpm", "none", 9), "start must be 0 to 3"),
        (("random-6dof", "texture", "sift", "none", 0), "unknown method 'sift'"),
        (("random-6dof", "texture", "wpm", "fog:1", 0), "fog"),
        (("random-6dof", "nowhere", "wpm", "none", 0), "nowhere"),
    ],
)
def test_bad_runs_are_named(args, match):
    with pytest.raises(ValueError, match=match):
        bench_run(*args, count=4, seed=3)


def test_a_last_step_behind_the_plane_is_left_scene_not_an_error():
    # v-c's start 77 on coins with a = 1300: the 300th step takes the camera behind the plane,
    # so the loop ends "ok" after its iterations and the final image cannot be rendered; the
    # row said "error: ValueError: the camera is behind the scene plane" before.
    pytest.importorskip("skimage")
    row = bench_run("v-c", "coins", "wpm:a=1300", "none", 77, count=243, seed=0)
    assert row["status"] == "left-scene" and not row["converged"] and row["final_ssd"] is None


def test_a_clean_run_takes_the_fused_pass_and_gives_the_image_path_row(monkeypatch):
    """Perturbations that leave the pixels pass no sensor, so that sim.simulate may measure
    without the image; the row is the image path's, bit for bit."""
    from photomoments import sim
    from photomoments.app.bench import run as run_module
    from photomoments.app.bench.perturb import Perturbation

    leaves = {text: Perturbation.parse(text).for_run(1).leaves_pixels for text in ("none", "depth:0.2", "latency:1")}
    assert leaves == {"none": True, "depth:0.2": True, "latency:1": True}
    assert not any(Perturbation.parse(t).for_run(1).leaves_pixels for t in ("lighting:0.2", "occlusion:0.05"))
    calls = []
    simulate = sim.simulate

    def spy(*args, fused=True, **kw):
        calls.append((fused, kw["sensor"], sim.fused.fused_step(args[0], args[1]) is not None))
        return simulate(*args, fused=fused, **kw)

    monkeypatch.setattr(run_module.sim, "simulate", spy)
    fused = bench_run("random-6dof", "texture", "wpm", "none", 0, count=4, seed=3)
    image = bench_run("random-6dof", "texture", "wpm", "none", 0, count=4, seed=3, fused=False)
    assert calls == [(True, None, True), (False, None, True)]
    assert {k: v for k, v in fused.items() if k != "seconds"} == {k: v for k, v in image.items() if k != "seconds"}
