"""Rerun recordings of simulated runs: what the law saw and did, iteration by iteration, in an
.rrd file that the Rerun viewer opens (`rerun FILE.rrd`). An optional extra:
`pip install "photomoments[rerun]"`; the rest of the package works without it.

    with pm.record.Recording("run.rrd", scene=scene) as rec:
        observer = rec.run("WPM", servo, desired_image, goal)
        traj = sim.simulate(servo, scene, start, goal, iterations=300, dt=0.1, observer=observer)

or, for one run, `traj = pm.record.record_run("run.rrd", servo, scene, start, goal, iterations=300,
dt=0.1)`. A file holds one Rerun recording; each run logs under its label (escaped as a path
part), on the timeline `iteration` (1, 2, ...: one frame per step). Entities:

    world                          the object frame (ViewCoordinates RIGHT_HAND_Z_DOWN: x right, y back, z down)
    world/plane                    the PlanarScene, a textured mesh (world/quads/<i> for a Scene3D)
    world/<run>/camera             the camera: Pinhole, and its pose per iteration (Transform3D)
    world/<run>/camera/image       the image the law saw, through the sensor (8-bit)
    world/<run>/desired_camera     the desired pose (Transform3D + Pinhole)
    world/<run>/path               the camera centres the images were taken at (LineStrips3D)
    <run>/desired                  the desired image (8-bit)
    <run>/difference               128 + (I - I*) on the 0-255 scale, clipped (ViSP's imageDifference)
    <run>/weight                   the feature's weight map (float32), when it has one (WPM, WeightMap)
    <run>/errors                   e = s - s*, one series per feature name
    <run>/error_norm               ‖e‖, and <run>/log10_error_norm
    <run>/velocity                 the velocity applied, series vx, vy, vz, wx, wy, wz (m/s, rad/s)
    <run>/pose_error/translation_m, <run>/pose_error/rotation_deg   the pose's distance to the desired one

docs/recordings.md has the commands.
"""

from __future__ import annotations

import uuid
import warnings
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

import numpy as np

from ... import checks
from .run import TEXTURE_SIDE, TIMELINE, VELOCITY_NAMES, RunRecorder, _to_u8, available, rerun

if TYPE_CHECKING:
    from ...sim.loop import Law, Scene, Trajectory


class Recording:
    """An .rrd file being written: one Rerun recording, holding one run or several.

    `scene` (a PlanarScene or Scene3D; None: no geometry) is drawn in the 3-D view;
    `full_scale` is the intensity shown as white (images are logged as 8-bit, I · 255 /
    full_scale); `jpeg_quality` (1-100) compresses the current and difference images, None
    keeps them lossless (about five times larger); `every` logs those images every `every`
    iterations only (the pose and the series at every one); `name` is the recording's name in
    the viewer (default: the file's stem). The parent folder is created. Use it as a context
    manager, or call `close()`: the file is complete only then.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        scene: Scene | None = None,
        full_scale: float = 1.0,
        jpeg_quality: int | None = 90,
        every: int = 1,
        name: str | None = None,
    ) -> None:
        rr = rerun()
        self.full_scale = checks.real("full_scale", full_scale, positive=True)
        if jpeg_quality is not None and not 1 <= checks.integer("jpeg_quality", jpeg_quality) <= 100:
            raise ValueError(f"jpeg_quality must be in 1..100 (or None: lossless), got {jpeg_quality}")
        self.jpeg_quality = jpeg_quality
        self.every = checks.integer("every", every, minimum=1)
        self.path = Path(path)
        if self.path.is_dir():
            raise IsADirectoryError(f"the recording path {self.path} is a folder: give a file name such as run.rrd")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise OSError(f"cannot create the folder of the recording {self.path}: {e.strerror or e}") from None
        self._rr = rr
        self._stream = rr.RecordingStream("photomoments", recording_id=str(uuid.uuid4()))
        try:
            self._stream.save(str(self.path))
        except RuntimeError as e:
            raise OSError(f"cannot write the recording {self.path}: {e}") from None
        self._stream.send_recording_name(self.path.stem if name is None else str(name))
        self._runs: dict[str, RunRecorder] = {}
        self.closed = False
        self._stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
        if scene is not None:
            self._log_scene(scene)

    def __repr__(self) -> str:
        state = "closed" if self.closed else "open"
        return f"Recording({str(self.path)!r}, {len(self._runs)} runs, {state})"

    def __enter__(self) -> Recording:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, traceback: TracebackType | None
    ) -> None:
        self.close()

    def _log_scene(self, scene: Scene) -> None:
        from ...sim.planar import PlanarScene
        from ...sim.scene3d import Scene3D

        if isinstance(scene, PlanarScene):
            self._log_quad("world/plane", scene.texture, scene.width_m, scene.height_m, np.eye(4))
        elif isinstance(scene, Scene3D):
            for i, q in enumerate(scene.quads):
                self._log_quad(f"world/quads/{i}", q.texture, q.width_m, q.height_m, q.oMq)

    def _log_quad(self, entity: str, texture: np.ndarray, width: float, height: float, oMq: np.ndarray) -> None:
        """A textured rectangle in the z = 0 plane of `oMq`, texture columns along +x, rows +y."""
        rr = self._rr
        h, w = texture.shape
        tex = _to_u8(texture, self.full_scale)
        if max(h, w) > TEXTURE_SIDE:
            import cv2

            k = TEXTURE_SIDE / max(h, w)
            tex = cv2.resize(tex, (max(1, round(w * k)), max(1, round(h * k))), interpolation=cv2.INTER_AREA)
        x, y = width / 2, height / 2
        corners = np.array([[-x, -y, 0, 1], [x, -y, 0, 1], [x, y, 0, 1], [-x, y, 0, 1]]) @ oMq.T
        mesh = rr.Mesh3D(
            vertex_positions=corners[:, :3],
            triangle_indices=[[0, 1, 2], [0, 2, 3]],
            vertex_texcoords=[[0, 0], [1, 0], [1, 1], [0, 1]],  # Rerun's uv: (0, 0) the top-left texel
            albedo_texture=np.repeat(tex[:, :, None], 3, axis=2),
        )
        self._stream.log(entity, mesh, static=True)

    def run(
        self,
        label: str,
        servo: Law,
        desired_image: np.ndarray,
        cMo_desired: np.ndarray | None = None,
    ) -> RunRecorder:
        """The observer of one run (pass it to `sim.simulate(..., observer=)`), logged under
        `label`: `servo` gives the camera, the feature's names and its weight map;
        `desired_image` is the image the servo was given (through its sensor, if any);
        `cMo_desired` draws the desired camera and the pose error (None: neither)."""
        if self.closed:
            raise ValueError(f"the recording {self.path} is closed")
        if not isinstance(label, str) or not label:
            raise TypeError(f"label must be a non-empty string, got {label!r}")
        if label in self._runs:
            raise ValueError(f"the recording {self.path} already has a run labelled {label!r}")
        peak = float(np.nanmax(desired_image)) if np.size(desired_image) else 0.0
        if peak > 1.01 * self.full_scale:  # every image of the run would be white where it is
            warnings.warn(
                f"the desired image peaks at {peak:g}, above full_scale = {self.full_scale:g}: the recorded "
                f"images saturate; pass Recording(..., full_scale={255 if peak <= 255 else peak:g})",
                stacklevel=2,
            )
        recorder = RunRecorder(self, label, servo, desired_image, cMo_desired)
        self._runs[label] = recorder
        return recorder

    @property
    def runs(self) -> dict[str, RunRecorder]:
        """The runs recorded so far, by label."""
        return dict(self._runs)

    def close(self) -> None:
        """Log each run's path and finish the file (again: nothing)."""
        if self.closed:
            return
        for recorder in self._runs.values():
            recorder._finish()
        self._stream.flush()
        self._stream.disconnect()
        self.closed = True


def record_run(
    path: str | Path,
    servo: Law,
    scene: Scene,
    cMo_start: np.ndarray,
    cMo_desired: np.ndarray,
    *,
    desired_image: np.ndarray | None = None,
    label: str = "run",
    full_scale: float = 1.0,
    jpeg_quality: int | None = 90,
    every: int = 1,
    **options: Any,
) -> Trajectory:
    """`sim.simulate(servo, scene, cMo_start, cMo_desired, **options)` (iterations, dt,
    threshold, true_depth, sensor, velocity_limits), recorded into the .rrd file `path` under
    `label`. `desired_image` is the image the servo was given (None: the scene rendered at
    cMo_desired); the other options are Recording's. Returns the Trajectory."""
    from ...sim.loop import simulate

    if "observer" in options:
        raise TypeError("record_run makes the observer itself: call sim.simulate with Recording.run to add yours")
    desired = scene.render(servo.camera, cMo_desired) if desired_image is None else desired_image
    with Recording(path, scene=scene, full_scale=full_scale, jpeg_quality=jpeg_quality, every=every) as rec:
        observer = rec.run(label, servo, desired, cMo_desired)
        return simulate(servo, scene, cMo_start, cMo_desired, observer=observer, **options)


__all__ = ["TIMELINE", "VELOCITY_NAMES", "Recording", "RunRecorder", "available", "record_run", "rerun"]
