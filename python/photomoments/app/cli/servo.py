"""`photomoments servo`: a real camera in the loop. Frames from a video file or device, a
desired image and a calibration in; one JSON line per frame out (the form a robot-side
process reads): the frame number, the camera twist v = (vx, vy, vz, ωx, ωy, ωz) in the camera
frame (m/s, rad/s, the law's gain applied), the status, ‖e‖ and the step's time. The robot
moves; photomoments only says how (docs/robot.md)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any, TextIO

import numpy as np

from ...features import FEATURE_NAMES
from ...servo import INTERACTIONS


def add_servo_parser(sub: Any) -> None:
    p = sub.add_parser("servo", help="servo a real camera: frames in, one JSON twist per frame out")
    p.add_argument("--video", required=True, help="a video file, or a device number (0 = the first camera)")
    p.add_argument("--desired", required=True, help="the desired image (taken by the same camera at the goal)")
    p.add_argument("--calibration", required=True, help="OpenCV FileStorage or ROS camera_info YAML/XML/JSON")
    p.add_argument("--features", default="wpm4", choices=list(FEATURE_NAMES))
    p.add_argument("--depth", type=float, default=1.0, help="Z*, the desired depth in metres (default 1)")
    p.add_argument("--gain", type=float, default=0.5, help="lambda (default 0.5)")
    p.add_argument(
        "--interaction", default=None, choices=list(INTERACTIONS), help="which L (default: the feature's, desired)"
    )
    p.add_argument("--max-frames", type=int, default=None, help="stop after this many frames")


def servo_command(args: argparse.Namespace, out: TextIO | None = None) -> int:
    import cv2

    from ...calibration import Calibration
    from ...image import load_image
    from ...servo import Servo

    calib = Calibration.from_file(args.calibration)
    desired = calib.prepare(load_image(args.desired))
    source: int | str = int(args.video) if args.video.isdigit() else args.video
    cap = cv2.VideoCapture(source)
    if not cap.isOpened():
        raise ValueError(f"cannot open the video {args.video!r}")
    servo = Servo.from_name(
        args.features, calib.camera, desired, depth=args.depth, gain=args.gain, interaction=args.interaction
    )
    weight = getattr(servo.feature, "weight", None)  # the named set's: its leak is told, not warned
    if weight is not None:
        print(f"# {servo.feature!r}, border leak {weight.border_leak(calib.camera):.2g}", file=sys.stderr)
    out = sys.stdout if out is None else out
    k = 0
    try:
        while args.max_frames is None or k < args.max_frames:
            ok, frame = cap.read()
            if not ok:
                break
            t0 = time.perf_counter()
            step = servo.step(calib.prepare(frame))
            row = dict(
                frame=k,
                status=str(step.status),
                velocity=[float(v) for v in step.velocity],
                error_norm=float(step.error_norm) if np.isfinite(step.error_norm) else None,
                ms=round(1e3 * (time.perf_counter() - t0), 3),
            )
            out.write(json.dumps(row) + "\n")
            out.flush()
            k += 1
    finally:
        cap.release()
    if k == 0:
        raise ValueError(f"no frame could be read from {args.video!r}")
    return 0
