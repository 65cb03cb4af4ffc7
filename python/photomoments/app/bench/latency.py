"""A law that sees late: the benchmark's latency perturbation (perturb.py), and the camera the
simulator renders with when the law is told another (a calibration error)."""

from __future__ import annotations

from collections import deque

import numpy as np

from ... import checks, sim
from ...camera import Camera
from ...features import VisualFeature
from ...step import Step


class PerturbedLaw:
    """A law that sees the image (and plane) of `latency` steps before: at step k, that of
    step max(1, k - latency) (the first steps get the first image); its `camera`, what
    sim.simulate renders with, is `camera` (the law's own by default)."""

    def __init__(self, law: sim.Law, latency: int = 0, camera: Camera | None = None) -> None:
        self.law = law
        self.latency = checks.integer("latency", latency, minimum=0)
        if camera is not None and not isinstance(camera, Camera):
            raise TypeError(f"camera must be a Camera, got {type(camera).__name__}")
        self.camera = law.camera if camera is None else camera
        self._past: deque[tuple[np.ndarray, tuple[float, float, float] | None]] = deque(maxlen=self.latency + 1)

    @property
    def feature(self) -> VisualFeature:
        return self.law.feature

    def step(self, image: np.ndarray, plane: tuple[float, float, float] | None = None) -> Step:
        """The law's step on the image (and plane) of `latency` steps before."""
        self._past.append((np.array(image, copy=True), plane))
        old, old_plane = self._past[0]
        return self.law.step(old, plane=old_plane)
