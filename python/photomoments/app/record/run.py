"""One run's observer for a Recording (RunRecorder), and the pieces the recording shares with
it: the rerun import, the 8-bit conversion, the timeline and series names."""

from __future__ import annotations

import importlib
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ...camera import Camera
from ...step import Step

if TYPE_CHECKING:
    from ...sim.loop import Law
    from . import Recording

#: The timeline every run logs on: the iteration, from 1.
TIMELINE = "iteration"
#: The series of `<run>/velocity`, in the order of the twist.
VELOCITY_NAMES: tuple[str, ...] = ("vx", "vy", "vz", "wx", "wy", "wz")
#: The longest side of the scene's texture in the 3-D view (pixels; larger ones are shrunk).
TEXTURE_SIDE = 1024

INSTALL_HINT = 'Rerun recordings need the rerun extra: pip install "photomoments[rerun]"'


def rerun() -> Any:
    """The rerun module, or an ImportError that says how to install it."""
    try:
        return importlib.import_module("rerun")
    except ImportError as e:
        raise ImportError(f"{INSTALL_HINT} ({e})") from e


def available() -> bool:
    """True when rerun-sdk is installed."""
    try:
        rerun()
    except ImportError:
        return False
    return True


def _to_u8(image: np.ndarray, full_scale: float, minus: np.ndarray | None = None) -> np.ndarray:
    """round(I · 255 / full_scale) as uint8, clipped; with `minus`, 128 + (I - minus) · 255 /
    full_scale (one pass of OpenCV's saturating arithmetic: 0.2 ms at 640x480, NumPy's three 0.7-1.8)."""
    import cv2

    a = np.asarray(image, dtype=np.float64)
    k = 255.0 / full_scale
    if minus is None:
        return cv2.addWeighted(a, k, a, 0.0, 0.0, dtype=cv2.CV_8U)
    return cv2.addWeighted(a, k, minus, -k, 128.0, dtype=cv2.CV_8U)


def _pose(name: str, value: object) -> np.ndarray:
    M = np.asarray(value, dtype=np.float64)
    if M.shape != (4, 4) or not np.isfinite(M).all():
        raise ValueError(f"{name} must be a finite 4x4 pose, got shape {M.shape}")
    return M


class RunRecorder:
    """One run of a Recording: an Observer for `sim.simulate` (made by `Recording.run`)."""

    def __init__(
        self,
        recording: Recording,
        label: str,
        servo: Law,
        desired_image: np.ndarray,
        cMo_desired: np.ndarray | None,
    ) -> None:
        camera = servo.camera
        if not isinstance(camera, Camera):
            raise TypeError(f"servo.camera must be a Camera, got {type(camera).__name__}")
        desired = np.asarray(desired_image)
        if desired.shape != camera.shape or desired.dtype.kind not in "uif":
            raise ValueError(
                f"desired_image must be a real {camera.shape} (height, width) image for this camera, "
                f"got shape {desired.shape} and dtype {desired.dtype}"
            )
        self.recording = recording
        self.label = label
        self.camera = camera
        self.names = tuple(servo.feature.names)
        self.frames = 0
        self.cMo_desired = None if cMo_desired is None else _pose("cMo_desired", cMo_desired)
        self._desired = np.asarray(desired, dtype=np.float64)
        self._centres: list[np.ndarray] = []
        rr, log = recording._rr, recording._stream.log
        run = rr.escape_entity_path_part(label)
        self.prefix = run
        self._world = f"world/{run}"
        pinhole = self._pinhole()
        log(f"{self._world}/camera", pinhole, static=True)
        log(f"{run}/desired", rr.Image(_to_u8(self._desired, recording.full_scale)), static=True)
        log(f"{run}/errors", rr.SeriesLines(names=list(self.names)), static=True)
        log(f"{run}/velocity", rr.SeriesLines(names=list(VELOCITY_NAMES)), static=True)
        if self.cMo_desired is not None:
            log(f"{self._world}/desired_camera", self._transform(self.cMo_desired), pinhole, static=True)
        weight = getattr(servo.feature, "weight", None)
        wmap = weight.weight_map(camera) if weight is not None else None
        if wmap is not None:
            log(f"{run}/weight", rr.Image(np.asarray(wmap, dtype=np.float32)), static=True)

    def __repr__(self) -> str:
        return f"RunRecorder({self.label!r}, {self.frames} frames)"

    def _pinhole(self) -> Any:
        c, distance = self.camera, 0.2
        if self.cMo_desired is not None:  # a fifth of the desired distance to the scene
            distance = max(0.2 * float(np.linalg.norm(self.cMo_desired[:3, 3])), 1e-3)
        # ViSP's pixel (u, v) is the pixel's centre; Rerun puts pixel centres at (u + 0.5, v + 0.5).
        K = [[c.px, 0, c.u0 + 0.5], [0, c.py, c.v0 + 0.5], [0, 0, 1]]
        rr = self.recording._rr
        return rr.Pinhole(
            image_from_camera=K,
            resolution=[c.width, c.height],
            camera_xyz=rr.ViewCoordinates.RDF,
            image_plane_distance=distance,
        )

    def _transform(self, cMo: np.ndarray) -> Any:
        oMc = np.linalg.inv(cMo)
        return self.recording._rr.Transform3D(translation=oMc[:3, 3], mat3x3=oMc[:3, :3])

    def _image(self, u8: np.ndarray) -> Any:
        rr, quality = self.recording._rr, self.recording.jpeg_quality
        if quality is None:
            return rr.Image(u8)
        import cv2

        ok, data = cv2.imencode(".jpg", u8, [cv2.IMWRITE_JPEG_QUALITY, quality])
        if not ok:  # pragma: no cover - OpenCV encodes any 8-bit grey image
            return rr.Image(u8)
        return rr.EncodedImage(contents=data.tobytes(), media_type="image/jpeg")

    def __call__(self, iteration: int, image: np.ndarray, step: Step, cMo: np.ndarray, velocity: np.ndarray) -> None:
        rec = self.recording
        if rec.closed:
            raise ValueError(f"the recording {rec.path} is closed")
        rr, stream, run = rec._rr, rec._stream, self.prefix
        stream.set_time(TIMELINE, sequence=int(iteration))
        stream.log(f"{self._world}/camera", self._transform(cMo))
        self._centres.append(np.linalg.inv(cMo)[:3, 3])
        if (iteration - 1) % rec.every == 0:
            stream.log(f"{self._world}/camera/image", self._image(_to_u8(image, rec.full_scale)))
            stream.log(f"{run}/difference", self._image(_to_u8(image, rec.full_scale, self._desired)))
        error = np.asarray(step.error, dtype=np.float64)
        if error.shape == (len(self.names),):
            stream.log(f"{run}/errors", rr.Scalars(error))
        norm = float(step.error_norm)
        stream.log(f"{run}/error_norm", rr.Scalars(norm))
        if norm > 0 and math.isfinite(norm):
            stream.log(f"{run}/log10_error_norm", rr.Scalars(math.log10(norm)))
        stream.log(f"{run}/velocity", rr.Scalars(np.asarray(velocity, dtype=np.float64)))
        if self.cMo_desired is not None:
            from ...sim.se3 import pose_error

            t, r = pose_error(cMo, self.cMo_desired)
            stream.log(f"{run}/pose_error/translation_m", rr.Scalars(t))
            stream.log(f"{run}/pose_error/rotation_deg", rr.Scalars(r))
        self.frames += 1

    def _finish(self) -> None:
        if self._centres:
            rr = self.recording._rr
            path = rr.LineStrips3D([np.array(self._centres)], radii=rr.Radius.ui_points(1.5))
            self.recording._stream.log(f"{self._world}/path", path, static=True)
