"""The commands, on reduced settings: outputs written and well formed, errors one line."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from photomoments.app import cli, scenes
from photomoments.app.cli import study as cli_study
from photomoments.app.experiments import EXPERIMENTS
from photomoments.app.study import StudyConfig, run_study


def _check_figures(out, names):
    for name in names:
        p = out / name
        assert p.is_file() and p.stat().st_size > 5000, name
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_demo_writes_table_figures_and_json(tmp_path, capsys):
    out = tmp_path / "demo"
    assert cli.main(["demo", "--out", str(out), "--iterations", "15"]) == 0
    text = capsys.readouterr().out
    assert "method" in text and "WPM" in text and "luminance" in text
    summary = json.loads((out / "summary.json").read_text())
    assert summary["experiment"] == "v-a"
    assert {r["method"] for r in summary["runs"]} >= {"UWPM", "luminance"}
    for r in summary["runs"]:
        assert set(r) >= {"iterations", "converged", "status", "final_translation_error_m", "final_rotation_error_deg"}
        assert 1 <= r["iterations"] <= 15
    _check_figures(out, summary["figures"])
    assert set(summary["figures"]) == {"errors.png", "velocities.png", "trajectory.png", "images.png"}


def _klimt_missing() -> bool:
    try:
        scenes.visp_klimt()
    except FileNotFoundError:
        return True
    return False


needs_klimt = pytest.mark.skipif(_klimt_missing(), reason="ViSP's Klimt image: apt-get install visp-images-data")


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=needs_klimt) if n == "visp-photometric" else n for n in sorted(EXPERIMENTS)]
)
def test_each_experiment_runs(tmp_path, name, capsys):
    out = tmp_path / name
    assert cli.main(["experiment", name, "--out", str(out), "--iterations", "8"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["experiment"] == name and summary["paper"]
    _check_figures(out, summary["figures"])


def test_iv_a_reproduces_the_paper(tmp_path):
    # UWPM converges; pure luminance (Levenberg-Marquardt) does not: it stays in the scene but
    # stalls far away (measured 0.752 m and 29.4 deg after 300 iterations, SSD 28).
    from photomoments.app.experiments import run_experiment

    s = run_experiment("iv-a", tmp_path, figures=False)
    uwpm, lum = s["runs"]
    assert uwpm["converged"] and uwpm["iterations"] == 234
    # measured 2.5e-9 m and 9.1e-8 deg
    assert uwpm["final_translation_error_m"] < 2.5e-8 and uwpm["final_rotation_error_deg"] < 9e-7
    assert not lum["converged"] and lum["status"] == "ok" and lum["iterations"] == 300
    assert lum["final_translation_error_m"] == pytest.approx(0.752, rel=1e-3)
    assert lum["final_rotation_error_deg"] == pytest.approx(29.4, rel=1e-3)


def test_v_a_reproduces_the_paper(tmp_path):
    # The demo's task: WPM converges; UWPM leaves the scene (the paper: it diverges after about
    # 25 iterations; here after 163, 2.16 m away); pure luminance is still on its way after 200
    # iterations (4.0 mm and 0.22 deg away; the paper: it diverges).
    from photomoments.app.experiments import run_experiment

    s = run_experiment("v-a", tmp_path, figures=False)
    runs = {r["method"]: r for r in s["runs"]}
    wpm, uwpm, lum = runs["WPM"], runs["UWPM"], runs["luminance"]
    assert wpm["converged"] and wpm["iterations"] == 141
    # measured 4.0e-11 m and 2.3e-9 deg
    assert wpm["final_translation_error_m"] < 4e-10 and wpm["final_rotation_error_deg"] < 2.5e-8
    assert uwpm["status"] == "left-scene" and uwpm["iterations"] == 163
    assert lum["status"] == "ok" and lum["iterations"] == 200 and not lum["converged"]
    assert lum["final_translation_error_m"] == pytest.approx(3.97e-3, rel=1e-2)
    assert lum["final_ssd"] == pytest.approx(0.744, rel=1e-2)


def test_v_b_needs_alpha_over_a_full_turn(tmp_path):
    # The paper's configuration (a = 650, mean L, Z* = 1, lambda = 2) from 100 degrees: with
    # α modulo π the camera leaves the scene after one step; with the full-turn α it converges.
    from photomoments.app.experiments import run_experiment

    s = run_experiment("v-b", tmp_path, figures=False)
    paper, full = s["runs"]
    assert paper["status"] == "left-scene" and paper["iterations"] == 1
    assert full["converged"] and full["iterations"] == 229 and full["orientation"] == "full-turn"
    # measured 1.6e-11 m and 5.6e-9 deg
    assert full["final_translation_error_m"] < 1.5e-10 and full["final_rotation_error_deg"] < 5e-8


@pytest.mark.slow
def test_iv_b1_uwpm_reaches_the_pose_on_a_dark_surround(tmp_path):
    # A surround of 0.12, not black: the UWPM interaction matrix assumes I = 0 on the border,
    # so UWPM converges, but slowly (1550 iterations); WPM, whose weight vanishes there, in 215.
    from photomoments.app.experiments import run_experiment

    s = run_experiment("iv-b1", tmp_path, figures=False)
    uwpm, wpm = s["runs"]
    assert uwpm["converged"] and uwpm["iterations"] == 1550
    assert wpm["converged"] and wpm["iterations"] == 215
    for r in (uwpm, wpm):  # measured 5.1e-11 and 6.0e-12 m; 1.1e-8 and 4.9e-9 deg
        assert r["final_translation_error_m"] < 1e-10 and r["final_rotation_error_deg"] < 2e-8


@pytest.mark.slow
def test_iv_b2_uwpm6_from_the_papers_displacement(tmp_path):
    from photomoments.app.experiments import run_experiment

    s = run_experiment("iv-b2", tmp_path, figures=False)
    (uwpm,) = s["runs"]
    assert uwpm["converged"] and uwpm["iterations"] == 1236
    # measured 1.8e-10 m and 2.0e-8 deg (the paper's real robot: 0.6 mm and 0.04 deg)
    assert uwpm["final_translation_error_m"] < 2.5e-10 and uwpm["final_rotation_error_deg"] < 3e-8


@pytest.mark.slow
def test_v_d_on_a_table_of_boxes_ends_within_half_a_millimetre(tmp_path):
    # Not a plane: edge pixels are 8 x 8 samples, so the image still changes in small steps
    # as edges cross the samples, and ‖e‖ stops near 1e-6; the features' smallest singular
    # value (about 3e-3) turns that into a few tenths of a millimetre.
    from photomoments.app.experiments import run_experiment

    s = run_experiment("v-d", tmp_path, figures=False)
    (wpm,) = s["runs"]
    assert wpm["status"] == "ok" and not wpm["converged"] and wpm["iterations"] == 300
    assert wpm["final_translation_error_m"] == pytest.approx(4.27e-4, rel=0.01)
    assert wpm["final_rotation_error_deg"] == pytest.approx(1.73e-2, rel=0.01)
    assert wpm["final_error_norm"] < 1e-6  # measured 3.0e-7


@pytest.mark.slow
def test_v_e_needs_the_scale_free_shift(tmp_path):
    # 6 dof, mean L, an 8-bit camera with noise of one code: the paper's shift points (sqrt(m00)
    # from the centroid) leave the scene; d = 3 ends 5.7 mm and 0.61 deg from the pose (the
    # paper's robot: 1.1 mm, 0.18 deg), and 0.023 mm, 0.0025 deg with an exact sensor.
    from photomoments.app.experiments import run_experiment

    s = run_experiment("v-e", tmp_path, figures=False)
    paper, ours = s["runs"]
    assert s["sensor"] == "8bit+noise"
    assert paper["status"] == "left-scene" and paper["iterations"] == 7
    assert ours["status"] == "ok" and ours["iterations"] == 1500
    assert ours["final_translation_error_m"] == pytest.approx(5.73e-3, rel=0.01)
    assert ours["final_rotation_error_deg"] == pytest.approx(0.609, rel=0.01)
    s = run_experiment("v-e", tmp_path, figures=False, sensor="exact")
    paper, ours = s["runs"]
    # A diverging run: the iteration it leaves at moves with the last bits of the arithmetic
    # (measured 28, 32, 40 and 29 across kernel and solver builds equal to rounding); what
    # holds is that it leaves, early, where d = 3 runs its 1500 iterations.
    assert paper["status"] == "left-scene" and paper["iterations"] < 60
    assert ours["final_translation_error_m"] == pytest.approx(2.33e-5, rel=0.01)
    assert ours["final_rotation_error_deg"] == pytest.approx(2.47e-3, rel=0.01)


@needs_klimt
def test_visps_photometric_example(tmp_path):
    # ViSP's example (docs/visp.md): its stop test at step 271, 5.0e-6 m after 399 steps, the
    # error wandering 3.6e-6 to 1.3e-5 m from step 350 on, as 8-bit images stop resolving it.
    from photomoments.app.experiments import run_experiment

    s = run_experiment("visp-photometric", tmp_path, figures=False)
    seven, five, wpm, wpm_fitted = s["runs"]
    assert seven["status"] == "ok" and seven["iterations"] == 400 and seven["first_below"]["iteration"] == 145
    assert seven["final_translation_error_m"] == pytest.approx(1.95e-5, rel=0.01)
    # The 5-point gradient reaches a pose where the 8-bit image equals the desired one.
    assert five["converged"] and five["iterations"] == 239 and five["final_translation_error_m"] < 2e-7
    for r in (wpm, wpm_fitted):  # measured 1.16 m and 0.23 m away
        assert r["status"] == "ok" and r["final_translation_error_m"] > 0.2


def test_scene_without_its_data_says_how_to_get_it(monkeypatch, tmp_path):
    monkeypatch.setenv("PHOTOMOMENTS_VISP_IMAGES", str(tmp_path))
    with pytest.raises(FileNotFoundError, match="visp-images-data"):
        scenes.scene("klimt")


def test_the_opencv_renderer_gives_the_first_numbers(tmp_path):
    # IV-A as the first renderer ran it (cv2.warpPerspective): 5.5e-8 m after about 243
    # iterations. The OpenCV image is not smooth, so where ‖e‖ crosses 1e-10 moves with the
    # last bits of the arithmetic: measured 243 (column-folded kernel, LAPACK inverse), 242
    # (kernel folded in both axes), 245 (and the Rust 6 x 6 solve).
    from photomoments.app.experiments import run_experiment

    s = run_experiment("iv-a", tmp_path, figures=False, renderer="opencv")
    uwpm = s["runs"][0]
    assert s["renderer"] == "opencv" and 240 <= uwpm["iterations"] <= 246
    assert uwpm["final_translation_error_m"] == pytest.approx(5.53e-8, rel=1e-2)


@pytest.mark.parametrize(
    "ok,feat,ssd,t,r,has_features,outcome",
    [
        (True, True, 0.5, 1e-4, 0.01, True, "converged"),
        (True, False, 0.5, 1e-4, 0.01, True, "above-threshold"),  # at the pose, ‖e‖ not below 1e-10
        (True, True, 0.5, 5e-3, 0.01, True, "wrong-equilibrium"),  # features agree, 5 mm off
        (True, True, 3.0, 1e-4, 0.01, True, "wrong-equilibrium"),  # features agree, images do not
        (True, False, 0.5, 1e-4, 2.0, True, "wrong-equilibrium"),  # images agree, 2 deg off
        (True, False, 50.0, 0.1, 10.0, True, "failed"),
        (False, False, math.inf, 1e-4, 0.01, True, "failed"),  # left the scene
        (True, False, 0.5, 1e-4, 0.01, False, "converged"),  # luminance: SSD and pose decide
        (True, False, 0.5, 0.1, 10.0, False, "wrong-equilibrium"),
    ],
)
def test_study_outcomes(ok, feat, ssd, t, r, has_features, outcome):
    from photomoments.app.study import classify

    assert classify(StudyConfig(), ok, feat, ssd, t, r, has_features=has_features) == outcome


def _rows(out):
    return [json.loads(line) for line in (out / "rows.jsonl").read_text().splitlines()]


def test_study_small_grid(tmp_path, capsys):
    out = tmp_path / "study"
    args = [
        "study",
        "--grid",
        "1",
        "--iterations",
        "30",
        "--method",
        "wpm",
        "luminance",
        "--workers",
        "2",
        "--out",
        str(out),
    ]
    assert cli.main(args) == 0
    assert "rate" in capsys.readouterr().out
    rows = _rows(out)
    assert len(rows) == 2 * 3  # 2 methods x 3 depths x 1 x 1
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == {"wpm", "luminance"}
    for m, s in summary.items():
        assert (
            s["runs"] == 3
            and 0 <= s["rate"] <= 1
            and s["converged"] == sum(r["converged"] for r in rows if r["method"] == m)
        )
    assert (out / "rows.csv").read_text().count("\n") == 7
    _check_figures(out, ["convergence_map.png"])
    assert json.loads((out / "config.json").read_text())["grid"] == 1


def test_study_summary_statistics_are_over_the_converged_runs():
    from photomoments.app.study.report import format_rates, study_summary

    t = [1e-4, 3e-4, 2e-4, 9e-4, 5e-1]  # the last did not converge: left out
    rows = [
        dict(
            method="wpm",
            converged=i < 4,
            outcome="converged" if i < 4 else "failed",
            status="ok",
            translation_error_m=v,
            rotation_error_deg=10 * v,
        )
        for i, v in enumerate(t)
    ]
    rows.append(dict(rows[-1], status="left-scene", translation_error_m=3.5))  # not in the in-scene group
    rows.append(
        dict(
            method="luminance",
            converged=False,
            outcome="failed",
            status="ok",
            translation_error_m=1.0,
            rotation_error_deg=1.0,
        )
    )
    s = study_summary(rows)
    assert s["wpm"]["converged"] == 4 and s["wpm"]["rate"] == 4 / 6
    assert s["wpm"]["median_translation_error_m"] == pytest.approx(2.5e-4, rel=1e-12)
    assert s["wpm"]["p95_translation_error_m"] == pytest.approx(np.percentile(t[:4], 95), rel=1e-12)
    assert s["wpm"]["max_rotation_error_deg"] == pytest.approx(9e-3, rel=1e-12)
    assert s["luminance"]["median_translation_error_m"] is None
    assert s["wpm"]["in_scene_max_translation_error_m"] == 0.5  # the run that did not converge
    assert s["luminance"]["in_scene_median_translation_error_m"] == 1.0
    table = format_rates(s)
    assert "0.00025 / 0.00081" in table and table.splitlines()[1].split()[0] == "luminance"


def test_each_study_run_has_its_own_sensor_noise():
    from photomoments.app.study.scene import current_sensor

    cfg = StudyConfig(sensor="8bit+noise", grid=1)
    a, b = list(cfg.start_poses())[:2]
    img = np.full((480, 640), 0.5)
    frame = current_sensor(cfg, a).capture(img, frame=3)
    assert np.array_equal(frame, current_sensor(cfg, a).capture(img, frame=3))  # reproducible
    assert not np.array_equal(frame, current_sensor(cfg, b).capture(img, frame=3))
    assert current_sensor(StudyConfig(), a) is None  # exact: no sensor at all


def test_study_on_the_photograph_with_blur(tmp_path):
    out = tmp_path / "photo"
    args = [
        "study",
        "--scene",
        "photo",
        "--blur",
        "1.5",
        "--grid",
        "1",
        "--iterations",
        "5",
        "--method",
        "wpm",
        "--workers",
        "1",
        "--out",
        str(out),
    ]
    assert cli.main(args) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["scene"] == "photo" and config["blur"] == 1.5
    assert len(_rows(out)) == 3


@pytest.mark.filterwarnings("ignore::photomoments.BorderLeakWarning")  # a = 650 leaks; on threads
def test_study_on_a_local_dask_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        cfg = StudyConfig(methods=("wpm",), grid=1, iterations=20)
        summary = run_study(cfg, tmp_path, scheduler=cluster.scheduler_address, progress=None)
    assert summary["wpm"]["runs"] == 3
    assert len(_rows(tmp_path)) == 3


def test_interrupted_study_keeps_its_rows(tmp_path):
    def progress(done, total):
        assert total == 4
        if done == 2:
            raise KeyboardInterrupt

    cfg = StudyConfig(methods=("wpm",), grid=2, depths=(1.8,), iterations=10)
    with pytest.raises(KeyboardInterrupt):
        run_study(cfg, tmp_path, workers=1, progress=progress)
    rows = _rows(tmp_path)
    assert len(rows) == 2 and all(r["method"] == "wpm" for r in rows)
    assert (tmp_path / "rows.csv").read_text().count("\n") == 3


def test_progress_bar_writes_one_line_per_tenth_in_a_log():
    import io

    stream = io.StringIO()
    bar = cli_study.ProgressBar(stream)
    for done in range(1, 21):
        bar(done, 20)
    assert stream.getvalue().count("\r") == 10 and "20/20 runs" in stream.getvalue()


@pytest.mark.parametrize(
    "argv,message",
    [
        (["experiment", "v-z"], "experiment must be one of iv-a"),
        (["study", "--method", "sift"], "argument --method: invalid choice: 'sift'"),
        (["study", "--orientation", "fullturn"], "argument --orientation: invalid choice: 'fullturn'"),
        (["servo", "--video", "0", "--desired", "d.png", "--calibration", "c.yaml", "--features", "wpm5"], "'wpm5'"),
        (["study", "--texture", "/no/such/file.png", "--plane-width", "2"], "not found"),
        (["study", "--texture", __file__, "--plane-width", "2"], "not a readable image"),
        (["study", "--texture", __file__], "--plane-width"),
        (["demo", "--out", __file__ + "/inside-a-file"], "cannot write"),
        (["study", "--iterations", "0"], "--iterations"),
        (["study", "--blur", "-1"], "--blur"),
        (["study", "--gain", "0"], "--gain"),
        (["study", "--plane-width", "2"], "--plane-width goes with a texture file"),
        (["study", "--a", "nan"], "--a must be finite"),
    ],
)
def test_bad_input_is_one_line_and_nonzero(argv, message, capsys):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err and "Traceback" not in err


def test_plane_too_small_is_reported(tmp_path, capsys):
    import cv2

    img = tmp_path / "small.png"
    cv2.imwrite(str(img), (np.random.default_rng(0).random((64, 64)) * 255).astype(np.uint8))
    assert cli.main(["study", "--texture", str(img), "--plane-width", "0.5", "--out", str(tmp_path / "o")]) == 2
    assert "does not fill the view" in capsys.readouterr().err
    # ... unless the surround is asked for: then the black around the plane enters the view.
    args = [
        "study",
        "--texture",
        str(img),
        "--plane-width",
        "0.5",
        "--surround",
        "--grid",
        "1",
        "--iterations",
        "3",
        "--method",
        "uwpm",
        "--workers",
        "1",
        "--out",
        str(tmp_path / "o"),
    ]
    assert cli.main(args) == 0
    assert json.loads((tmp_path / "o" / "config.json").read_text())["surround"] is True


@pytest.mark.parametrize(
    "kw,option",
    [
        (dict(gain=0.0), "gain"),
        (dict(iterations=0), "iterations"),
        (dict(grid=2.5), "grid"),
        (dict(methods=("sift",)), "methods"),
        (dict(scene="moon"), "scene"),
        (dict(texture_path="x.png"), "plane_width"),
        (dict(depths=()), "depths"),
        (dict(dof=5), "dof"),
        (dict(threshold=-1.0), "threshold"),
    ],
)
def test_study_config_is_checked_in_library_words(kw, option):
    from photomoments.app.study import StudyConfigError

    with pytest.raises(StudyConfigError) as info:
        StudyConfig(**kw)
    assert info.value.option == option and str(info.value).startswith(option) and "--" not in str(info.value)
