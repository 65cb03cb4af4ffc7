"""One benchmark scene (scenes.py holds the registry): where its file is, or what to install
for it, its licence and source, and its texture in grey levels; and a user's image file as a
scene, named ``file:PATH@WIDTH``.

Grey levels: OpenCV decodes a file to 8-bit RGB (the pixels `skimage.data` gives), then
`COLOR_BGR2GRAY` (BT.601 luma), / 255: float32 in [0, 1]. (`cv2.IMREAD_GRAYSCALE`, which
`app.scenes.photograph` uses, rounds otherwise: `hopper` differs from the study's `photo` by
up to 13 levels on 1.7 % of pixels.)
"""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from ... import checks
from ...sim import PlanarScene, Renderer
from .. import scenes as bundled

Kind = Literal["photograph", "procedural"]
KIND: checks.Choice[Kind] = checks.Choice("kind", Kind)
Origin = Literal["matplotlib", "scikit-image", "visp-images-data", "photomoments", "file"]
ORIGIN: checks.Choice[Origin] = checks.Choice("origin", Origin)

_INSTALL = {
    "scikit-image": "install the extra bench: pip install 'photomoments[bench]' (scikit-image)",
    "visp-images-data": "install Debian's visp-images-data (apt-get install visp-images-data), or set "
    "PHOTOMOMENTS_VISP_IMAGES to a folder that holds ViSP-images' Klimt/ and Solvay/",
}


class SceneUnavailable(RuntimeError):
    """A scene whose source is not installed here; the message says what to install."""


def _folder(origin: Origin) -> Path:
    """Where the files of `origin` are, or SceneUnavailable saying what to install."""
    if origin == "matplotlib":
        import matplotlib

        return Path(matplotlib.get_data_path()) / "sample_data"
    if origin == "scikit-image":
        spec = importlib.util.find_spec("skimage")
        if spec is None or spec.origin is None:
            raise SceneUnavailable(f"scikit-image is not installed: {_INSTALL[origin]}")
        return Path(spec.origin).parent / "data"  # the samples its wheel ships
    if origin == "visp-images-data":
        return Path(os.environ.get("PHOTOMOMENTS_VISP_IMAGES", bundled.VISP_IMAGES))
    if origin == "file":
        return Path()  # a user's file: its own path
    raise ValueError(f"origin {origin!r} has no folder")  # pragma: no cover - procedural scenes have none


@dataclass(frozen=True)
class BenchScene:
    """A plane `width_m` wide (the height from the texture's aspect), its texture `file` in its
    origin's folder or made by `make`; `licence` and `source` as its origin states them."""

    name: str
    kind: Kind
    origin: Origin
    width_m: float
    licence: str
    source: str
    file: str = ""
    make: Callable[[], np.ndarray] | None = None

    def path(self) -> Path:
        """The photograph's file, or SceneUnavailable saying what to install."""
        if self.make is not None:
            raise ValueError(f"the procedural scene {self.name!r} has no file")
        path = _folder(self.origin) / self.file
        if not path.is_file():
            hint = (
                "the installed scikit-image's wheel does not hold it (0.26's does): pip install 'photomoments[bench]'"
                if self.origin == "scikit-image"
                else _INSTALL.get(self.origin, "")
            )
            raise SceneUnavailable(f"the scene {self.name!r} needs {path}, which is not there: {hint}")
        return path

    def unavailable(self) -> str | None:
        """Why the scene cannot be loaded here, or None when it can."""
        if self.make is not None:
            return None
        try:
            self.path()
        except SceneUnavailable as e:
            return str(e)
        return None

    @property
    def available(self) -> bool:
        """Whether the scene loads here (`unavailable()` says why not)."""
        return self.unavailable() is None

    def texture(self) -> np.ndarray:
        """The texture: 2-D float32 in [0, 1] (SceneUnavailable if its source is missing)."""
        if self.make is not None:
            return np.asarray(self.make(), dtype=np.float32)
        import cv2

        path = self.path()
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)  # 8 bits, a grey file's level in all three
        if bgr is None:  # a damaged install, or a user's file that is not an image
            raise SceneUnavailable(f"OpenCV cannot decode {path}")
        out: np.ndarray = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY).astype(np.float32) / np.float32(255.0)
        return out

    def build(self, *, blur: float = 0.0, renderer: Renderer = "exact") -> PlanarScene:
        """The scene plane, `width_m` wide, centred on the object frame's origin."""
        return PlanarScene(self.texture(), self.width_m, blur=blur, renderer=renderer)


def file_scene(path: str | os.PathLike[str], width_m: float) -> str:
    """The name of the image file `path` as a scene on a plane `width_m` wide (m):
    ``file:PATH@WIDTH``, the path absolute so that any worker finds it and every row says which
    file and scale it ran on (ValueError: no such file or a bad width; SceneUnavailable: OpenCV
    cannot decode it).

    >>> _file_entry("file:wall.png@0")
    Traceback (most recent call last):
    ...
    ValueError: scene: a file is named file:PATH@WIDTH (WIDTH in metres, > 0), got 'file:wall.png@0'
    """
    width = checks.real("plane_width", width_m, positive=True)
    return _file_entry(f"file:{Path(path).resolve()}@{width:.10g}").name


def _file_entry(name: str) -> BenchScene:
    path, at, text = name.removeprefix("file:").rpartition("@")
    try:
        width = float(text)
    except ValueError:
        width = float("nan")
    if not at or not path or not width > 0 or width == float("inf"):
        raise ValueError(f"scene: a file is named file:PATH@WIDTH (WIDTH in metres, > 0), got {name!r}")
    if not Path(path).is_file():
        raise ValueError(f"scene {name!r}: there is no file {path}")
    entry = BenchScene(name, "photograph", "file", width, "the user's", f"the image file {path}", path)
    entry.texture()  # a file OpenCV cannot decode fails here, naming it
    return entry
