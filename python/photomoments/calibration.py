"""Real cameras: a calibration (OpenCV's camera matrix, image size and lens distortion) as a
photomoments Camera, and each frame made ready for the moments (grey, undistorted, float32).

* `Calibration.from_opencv(K, (width, height), dist)`: from `cv2.calibrateCamera`'s output.
* `Calibration.from_file(path)`: the YAML, XML or JSON that `cv2.FileStorage` writes
  (`camera_matrix`, `distortion_coefficients`, `image_width`, `image_height`, as OpenCV's
  calibration sample names them) or a ROS `camera_info` YAML (the same keys, matrices as
  `{rows, cols, data}`).
* `calibration.prepare(frame)`: BGR or BGRA frames to grey, lens distortion removed by
  `cv2.remap` (maps computed once), float32. The undistorted image keeps the camera matrix,
  so `calibration.camera` describes it.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import checks
from .camera import Camera


@dataclass(frozen=True)
class Calibration:
    """A calibrated camera: `camera` (the pinhole model the undistorted frames follow) and
    `distortion`, OpenCV's coefficients (k1, k2, p1, p2[, k3, ...]), or None for none."""

    camera: Camera
    distortion: np.ndarray | None = None
    _maps: list[np.ndarray] = field(default_factory=list, repr=False, compare=False)

    @classmethod
    def from_opencv(cls, K: ArrayLike, image_size: Sequence[int], dist: ArrayLike | None = None) -> Calibration:
        """From OpenCV's 3x3 camera matrix K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], the image
        size (width, height) and the distortion coefficients (None or all zero: none)."""
        K = np.asarray(K, dtype=np.float64)
        if K.shape != (3, 3) or not np.all(np.isfinite(K)):
            raise ValueError(f"the camera matrix must be a finite 3x3 array, got shape {K.shape}")
        if K[0, 1] != 0 or np.any(K[2] != (0, 0, 1)) or K[1, 0] != 0:
            raise ValueError(f"the camera matrix must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], got {K.tolist()}")
        if len(image_size) != 2:
            raise ValueError(f"image_size must be (width, height), got {image_size!r}")
        w, h = (checks.integer(n, v, minimum=1) for n, v in zip(("width", "height"), image_size, strict=True))
        camera = Camera(w, h, float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2]))
        d = None if dist is None else np.asarray(dist, dtype=np.float64).ravel()
        if d is not None:
            if d.size not in (4, 5, 8, 12, 14) or not np.all(np.isfinite(d)):
                raise ValueError(f"distortion must hold 4, 5, 8, 12 or 14 finite coefficients, got {d.tolist()}")
            if not np.any(d):
                d = None
        return cls(camera, d)

    @classmethod
    def from_file(cls, path: str | os.PathLike[str]) -> Calibration:
        """From an OpenCV FileStorage file (YAML, XML, JSON) or a ROS camera_info YAML."""
        import cv2

        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"calibration file not found: {path}")
        fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
        try:
            if not fs.isOpened():
                raise ValueError(f"not a calibration file OpenCV can read: {path}")
            K = _matrix(fs, ("camera_matrix", "K"), path)
            if K is None:
                raise ValueError(f"{path} has no camera_matrix (or K)")
            dist = _matrix(fs, ("distortion_coefficients", "D", "dist_coeffs"), path)
            size = [fs.getNode(k).real() for k in ("image_width", "image_height")]
        finally:
            fs.release()
        if not all(v > 0 for v in size):
            raise ValueError(f"{path} has no image_width and image_height")
        return cls.from_opencv(K.reshape(3, 3), (int(size[0]), int(size[1])), dist)

    def prepare(self, frame: np.ndarray) -> np.ndarray:
        """The frame as the moments want it: grey (a 3- or 4-channel frame is taken as OpenCV's
        BGR or BGRA), undistorted, float32, the camera's size (ValueError otherwise)."""
        import cv2

        img = np.asarray(frame)
        if img.ndim == 3 and img.shape[2] in (3, 4):
            img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY if img.shape[2] == 3 else cv2.COLOR_BGRA2GRAY)
        if img.ndim != 2:
            raise ValueError(f"a frame must be grey (H, W) or colour (H, W, 3 or 4), got shape {img.shape}")
        if img.shape != self.camera.shape:
            raise ValueError(
                f"the frame has shape {img.shape}, the calibration is for {self.camera.shape} (height, width)"
            )
        img = img.astype(np.float32, copy=False)
        if self.distortion is None:
            return img
        if not self._maps:
            cam = self.camera
            K = np.array([[cam.px, 0, cam.u0], [0, cam.py, cam.v0], [0, 0, 1.0]])
            self._maps.extend(
                cv2.initUndistortRectifyMap(K, self.distortion, None, K, (cam.width, cam.height), cv2.CV_32FC1)
            )
        return cv2.remap(img, self._maps[0], self._maps[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)


def _matrix(fs: Any, names: Sequence[str], path: Path) -> np.ndarray | None:
    """The first of `names` in the file: an !!opencv-matrix, or ROS's {rows, cols, data}."""
    for name in names:
        node = fs.getNode(name)
        if node.empty():
            continue
        if node.isMap() and not node.getNode("data").empty():
            data = node.getNode("data")
            return np.array([data.at(i).real() for i in range(data.size())], dtype=np.float64)
        m = node.mat()
        if m is None:
            raise ValueError(f"{path}: {name} is neither an OpenCV matrix nor {{rows, cols, data}}")
        return np.asarray(m, dtype=np.float64).ravel()
    return None


__all__ = ["Calibration"]
