"""The command's errors: one line, non-zero, naming the flag."""

from __future__ import annotations

import json

import numpy as np
import pytest

from photomoments.app import cli


@pytest.mark.parametrize(
    "argv,message",
    [
        (["experiment", "v-z"], "experiment must be one of iv-a"),
        (["study", "--method", "sift"], "--method is wrong: method 'sift': unknown method 'sift' (methods: wpm,"),
        (["study", "--method", "dct:spread=2"], "dct has no option 'spread' (its options: components, border)"),
        (["study", "--method", "wpm", "wpm:"], "nothing after"),
        (["study", "--method", "wpm:a=700", "wpm:a=700.0"], "--method has wpm:a=700 twice"),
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
