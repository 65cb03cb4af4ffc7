"""The paper's experiments, by the command and by run_experiment, on reduced settings where
they pin nothing and in full where they pin the paper's claims."""

from __future__ import annotations

import json

import pytest

from photomoments.app import cli, scenes
from photomoments.app.experiments import EXPERIMENTS
from pngs import check_figures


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
    check_figures(out, summary["figures"])
    assert set(summary["figures"]) == {"errors.png", "velocities.png", "trajectory.png", "images.png"}


def _klimt_missing() -> bool:
    try:
        scenes.visp_klimt()
    except FileNotFoundError:
        return True
    return False


needs_klimt = pytest.mark.skipif(_klimt_missing(), reason="ViSP's Klimt image: apt-get install visp-images-data")


# visp-mapping learns its PCA basis from 2000 views before its first step (about 40 s): slow.
_MARKS = {"visp-photometric": (needs_klimt,), "visp-mapping": (needs_klimt, pytest.mark.slow)}


@pytest.mark.parametrize("name", [pytest.param(n, marks=_MARKS.get(n, ())) for n in sorted(EXPERIMENTS)])
def test_each_experiment_runs(tmp_path, name, capsys):
    out = tmp_path / name
    assert cli.main(["experiment", name, "--out", str(out), "--iterations", "8"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["experiment"] == name and summary["paper"]
    check_figures(out, summary["figures"])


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
    # measured 3.0e-7 with the AVX-512 kernels, 1.02e-6 with AVX2 and 4.3e-7 with the scalar
    # ones (the same pose to 1e-4): the floor the edge samples set, read in each kernel's rounding
    assert wpm["final_error_norm"] < 1.5e-6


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


@pytest.mark.slow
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


def test_visp_mapping_views_follow_the_examples_draws():
    # vpUniRand(17): the first two views' draws (offset x, y, z, look-at x, y, turn in whole
    # degrees), as a port of ViSP's PCG32 gives them (/work/research/methods.md, 2.3); the
    # look-at pose puts the object origin at `from`, its z axis along from - to.
    import numpy as np

    from photomoments.app.experiments.visp_views import example_view_poses, look_at

    p0, p1 = example_view_poses(2, 0.6, 0.42, 0.8)
    np.testing.assert_allclose(p0[:3, 3], [-0.025312592, 0.006441665, 0.8 + 0.036805116], atol=1e-9)
    np.testing.assert_allclose(p1[:3, 3], [-0.020921551, -0.025022212, 0.8 + 0.010518260], atol=1e-9)
    forward = p0[:3, 3] - np.array([0.008913158, -0.017998694, 0.0])
    np.testing.assert_allclose(p0[:3, 2], forward / np.linalg.norm(forward), atol=1e-8)
    # The up vector turned by -7 degrees about z: the x axis (right) turned as much.
    assert np.degrees(np.arctan2(p0[1, 0], p0[0, 0])) == pytest.approx(-7.0, abs=0.5)
    np.testing.assert_allclose(look_at(np.array([0, 0, 0.8]), np.zeros(3), np.array([0, 1.0, 0])), [
        [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.8], [0, 0, 0, 1]], atol=1e-15)  # fmt: skip
    for p in (p0, p1):
        np.testing.assert_allclose(p[:3, :3] @ p[:3, :3].T, np.eye(3), atol=1e-12)


@pytest.mark.slow
@needs_klimt
def test_visps_photometric_mapping_example(tmp_path):
    # ViSP's mapping example (docs/visp.md): the stop test (‖s - s*‖² <= 200) stops ViSP's DCT
    # run at pass 126, 5.7 mm and 0.41 deg away; through 399 passes it ends 0.16 mm, 0.011 deg.
    # Ours (our renderer, 8-bit images) measured: DCT 7-tap 113 (7.3 mm), 5-point 115
    # (7.3 mm), PCA 279 (4.4 mm); after 399: 1.95e-4, 1.81e-4 and 2.29e-4 m.
    from photomoments.app.experiments import run_experiment

    s = run_experiment("visp-mapping", tmp_path, figures=False)
    seven, five, pca = s["runs"]
    # The PCA basis comes from an eigen-decomposition whose last bits depend on the BLAS's
    # threads: its run gets a little room.
    for r, stop, final, room in ((seven, 113, 1.95e-4, 0), (five, 115, 1.81e-4, 0), (pca, 279, 2.29e-4, 3)):
        assert r["status"] == "ok" and r["iterations"] == 399
        assert r["first_below"] is not None
        assert abs(r["first_below"]["iteration"] - stop) <= room
        assert r["final_translation_error_m"] == pytest.approx(final, rel=0.01 if room == 0 else 0.05)
        assert r["final_rotation_error_deg"] < 0.02  # measured 0.014, 0.013, 0.016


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
