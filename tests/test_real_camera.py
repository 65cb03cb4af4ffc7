"""Real cameras: calibrations from OpenCV and ROS files, frames made ready (grey,
undistorted), and `photomoments servo` on a video that the simulator writes."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.app import cli, scenes
from photomoments.calibration import Calibration

K = np.array([[800.0, 0, 320.0], [0, 800.0, 240.0], [0, 0, 1]])


def test_calibration_from_opencv_and_its_errors():
    c = Calibration.from_opencv(K, (640, 480), np.zeros(5))
    assert c.camera == pm.Camera.default() and c.distortion is None  # zero distortion: none
    c = Calibration.from_opencv(K, (640, 480), [-0.2, 0.05, 0, 0, 0])
    assert c.distortion.tolist() == [-0.2, 0.05, 0, 0, 0]
    with pytest.raises(ValueError, match="3x3"):
        Calibration.from_opencv(np.eye(2), (640, 480))
    with pytest.raises(ValueError, match=r"\[\[fx, 0, cx\]"):
        Calibration.from_opencv(np.ones((3, 3)), (640, 480))
    with pytest.raises(ValueError, match="distortion"):
        Calibration.from_opencv(K, (640, 480), [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="width"):
        Calibration.from_opencv(K, (0, 480))


@pytest.mark.parametrize("ext", ["yml", "xml", "json"])
def test_calibration_from_an_opencv_file(tmp_path, ext):
    path = tmp_path / f"calib.{ext}"
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 320)
    fs.write("image_height", 240)
    fs.write("camera_matrix", np.array([[870.0, 0, 160], [0, 872.0, 120], [0, 0, 1]]))
    fs.write("distortion_coefficients", np.array([[0.1, -0.02, 0.001, 0.0, 0.0]]))
    fs.release()
    c = Calibration.from_file(path)
    assert c.camera == pm.Camera(320, 240, 870.0, 872.0, 160.0, 120.0)
    assert np.allclose(c.distortion, [0.1, -0.02, 0.001, 0.0, 0.0])


def test_calibration_from_a_ros_camera_info(tmp_path):
    path = tmp_path / "camera_info.yaml"
    path.write_text(
        "image_width: 640\nimage_height: 480\ncamera_name: cam\n"
        "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0]\n"
        "distortion_model: plumb_bob\n"
        "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.1, 0.01, 0.0, 0.0, 0.0]\n"
    )
    c = Calibration.from_file(path)
    assert c.camera == pm.Camera.default() and np.allclose(c.distortion, [-0.1, 0.01, 0, 0, 0])
    (tmp_path / "bad.yaml").write_text("image_width: 640\n")
    with pytest.raises(ValueError, match="camera_matrix"):
        Calibration.from_file(tmp_path / "bad.yaml")
    with pytest.raises(FileNotFoundError):
        Calibration.from_file(tmp_path / "none.yaml")


def test_prepare_makes_frames_grey_and_undistorted():
    cam = pm.Camera.default()
    scene = scenes.scene("photo")
    grey = scene.render(cam, sim.pose((0, 0, 1.8)), dtype=np.float32)
    bgr = np.repeat((grey * 255).round().astype(np.uint8)[..., None], 3, axis=2)
    plain = Calibration.from_opencv(K, (640, 480))
    assert np.array_equal(plain.prepare(bgr), (grey * 255).round().astype(np.float32))
    # Distort the image with OpenCV's model, then undistort it: the interior comes back.
    dist = np.array([-0.15, 0.03, 0.0, 0.0, 0.0])
    calib = Calibration.from_opencv(K, (640, 480), dist)
    u, v = np.meshgrid(np.arange(640, dtype=np.float64), np.arange(480, dtype=np.float64))
    # For each distorted pixel, the undistorted point it shows: cv2.undistortPoints.
    pts = cv2.undistortPoints(np.stack([u.ravel(), v.ravel()], -1)[:, None, :], K, dist, P=K).reshape(480, 640, 2)
    distorted = cv2.remap(grey, pts[..., 0].astype(np.float32), pts[..., 1].astype(np.float32), cv2.INTER_LINEAR)
    back = calib.prepare(distorted)
    inner = (slice(60, 420), slice(80, 560))
    err = np.abs(back[inner] - grey[inner])
    assert np.median(err) < 2e-3 and np.abs(distorted[inner] - grey[inner]).mean() > 10 * np.median(err)
    with pytest.raises(ValueError, match="shape"):
        calib.prepare(np.zeros((10, 10)))


def test_servo_command_on_a_video_the_simulator_writes(tmp_path, capsys):
    cam = pm.Camera.default()
    scene = scenes.scene("photo")
    goal = sim.pose((0, 0, 1.8))
    cv2.imwrite(str(tmp_path / "desired.png"), (scene.render(cam, goal) * 255).round().astype(np.uint8))
    fs = cv2.FileStorage(str(tmp_path / "calib.yml"), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 640)
    fs.write("image_height", 480)
    fs.write("camera_matrix", K)
    fs.release()
    # A camera that closes in on the goal: 12 frames from 5 cm and 10 degrees away, in colour,
    # lossless (FFV1), so that the last frame is the desired image.
    video = tmp_path / "approach.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"FFV1"), 10, (640, 480), isColor=True)
    assert writer.isOpened()
    for k in range(12):
        f = 1 - k / 11
        cMo = np.linalg.inv(sim.pose((0.05 * f, -0.03 * f, 0.0), (0, 0, 10 * f))) @ goal
        grey = (scene.render(cam, cMo) * 255).round().astype(np.uint8)
        writer.write(cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR))
    writer.release()
    args = ["servo", "--video", str(video), "--desired", str(tmp_path / "desired.png")]
    args += ["--calibration", str(tmp_path / "calib.yml"), "--depth", "1.8"]
    assert cli.main(args) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["frame"] for r in rows] == list(range(12))
    assert all(r["status"] == "ok" and len(r["velocity"]) == 6 for r in rows)
    assert rows[-1]["error_norm"] == 0 and rows[-1]["velocity"] == [0.0] * 6  # at the goal
    vx, vy, _, _, _, wz = rows[0]["velocity"]
    assert vx < 0 and vy > 0 and wz < 0  # back towards the goal: it is 5 cm right, 3 cm up, 10 deg turned
    assert cli.main([*args, "--max-frames", "3"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 3
    assert cli.main(["servo", "--video", str(tmp_path / "none.avi"), *args[3:]]) == 2
    assert "cannot open the video" in capsys.readouterr().err
