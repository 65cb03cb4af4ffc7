"""The benchmark's scenes (issue 19): real photographs that install offline and the bundled
procedural scenes, each with its licence and source, split once into a tuning half and a
held-out half.

Sources, and what makes a scene available:

* matplotlib (a dependency): its sample photograph `grace_hopper.jpg`, always there.
* scikit-image, the extra `bench` (``pip install 'photomoments[bench]'``): the sample
  photographs its wheel ships in `skimage/data/`, read from there (never through
  `skimage.data`'s fetcher: nothing is downloaded; its download-on-first-use samples are not used).
* Debian's `visp-images-data` (``apt-get install visp-images-data``): ViSP's Klimt and Solvay,
  in `app.scenes.VISP_IMAGES` or the folder PHOTOMOMENTS_VISP_IMAGES names.
* photomoments itself: the procedural `blocks` and `texture` of `app.scenes`.

Grey levels: OpenCV decodes a file to 8-bit RGB (the pixels `skimage.data` gives), then
`COLOR_BGR2GRAY` (BT.601 luma), / 255: float32 in [0, 1]. (`cv2.IMREAD_GRAYSCALE`, which
`app.scenes.photograph` uses, rounds otherwise: `hopper` differs from the study's `photo` by
up to 13 levels on 1.7 % of pixels.)

Plane widths: a photograph's plane is 3.2 m across its shorter side (the study's `photo`,
tools/scene_survey.py's rule): the default camera sees only texture at 1.8 m (a 1.44 m x
1.08 m view) and from every start of V-C's grid (2.5 m across a square needed). `blocks` and
`texture` keep `app.scenes`' widths.

The split: `draw_split` deals every name, installed or not, source by source in a seeded
order, to the half with fewer so far (a tie: a seeded coin); `TUNING`, `HELD_OUT` are its result.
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
Origin = Literal["matplotlib", "scikit-image", "visp-images-data", "photomoments"]
ORIGIN: checks.Choice[Origin] = checks.Choice("origin", Origin)
Half = Literal["tuning", "held-out"]
HALF: checks.Choice[Half] = checks.Choice("half", Half)

#: The study's desired depth (StudyConfig.desired_depth), at which the widths fill the view.
DESIRED_DEPTH = 1.8
#: A photograph's plane is this wide across the image's shorter side (m).
SHORTER_SIDE_M = 3.2
#: The seed of the split's draw (the issue's number).
SPLIT_SEED = 19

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
        if bgr is None:  # pragma: no cover - a damaged install
            raise SceneUnavailable(f"OpenCV cannot decode {path}")
        out: np.ndarray = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY).astype(np.float32) / np.float32(255.0)
        return out

    def build(self, *, blur: float = 0.0, renderer: Renderer = "exact") -> PlanarScene:
        """The scene plane, `width_m` wide, centred on the object frame's origin."""
        return PlanarScene(self.texture(), self.width_m, blur=blur, renderer=renderer)


def _skimage(name: str, file: str, width_m: float, licence: str, source: str) -> BenchScene:
    return BenchScene(name, "photograph", "scikit-image", width_m, licence, f"scikit-image data/{file}: {source}", file)


def _visp(name: str, file: str, width_m: float, source: str) -> BenchScene:
    licence = (
        "GPL-2: Debian's copyright file for visp-images-data gives it for all the package's files "
        "(Files: *, Copyright 2005-2018 Inria)"
    )
    return BenchScene(name, "photograph", "visp-images-data", width_m, licence, f"ViSP-images/{file}: {source}", file)


_NO_KNOWN = "no known copyright restrictions"
_SCENES = (
    BenchScene(
        "hopper",
        "photograph",
        "matplotlib",
        3.2,
        "public domain: a U.S. Navy portrait, a work of the U.S. government (matplotlib's sample_data "
        "states no licence of its own)",
        "matplotlib sample_data/grace_hopper.jpg: Grace Hopper (the study's scene photo)",
        "grace_hopper.jpg",
    ),
    _skimage(
        "astronaut",
        "astronaut.png",
        3.2,
        f"public domain: '{_NO_KNOWN}, released into the public domain'",
        "Eileen Collins, from the NASA Great Images database (flic.kr/p/r9qvLn)",
    ),
    _skimage("brick", "brick.png", 3.2, "CC0", "a brick wall, from CC0Textures (Bricks25), warped and cropped"),
    _skimage("camera", "camera.png", 3.2, "CC0 by the photographer (Lav Varshney)", "the cameraman"),
    _skimage("chelsea", "chelsea.png", 4.81, "CC0 by the photographer (Stefan van der Walt)", "Chelsea the cat"),
    _skimage(
        "clock",
        "clock_motion.png",
        4.27,
        "public domain: released by the photographer (Stefan van der Walt)",
        "a wall clock, motion-blurred",
    ),
    _skimage(
        "coffee",
        "coffee.png",
        4.8,
        "CC0 by the photographer (Rachel Michetti)",
        "a coffee cup, courtesy of Pikolo Espresso Bar",
    ),
    _skimage("coins", "coins.png", 4.06, _NO_KNOWN, "Greek coins from Pompeii, from the Brooklyn Museum Collection"),
    _skimage("grass", "grass.png", 3.2, "CC0", "grass, from DeviantArt (linolafett, Grass 01), cropped"),
    _skimage("gravel", "gravel.png", 3.2, "CC0", "gravel, from CC0Textures (Gravel04), rescaled and cropped"),
    _skimage(
        "hubble",
        "hubble_deep_field.jpg",
        3.67,
        "public domain: captured by NASA, 'may be freely used in the public domain'",
        "the Hubble eXtreme Deep Field, from HubbleSite (2012/37)",
    ),
    _skimage(
        "ihc",
        "ihc.png",
        3.2,
        _NO_KNOWN,
        "immunohistochemical staining of colonic glands, from the Center for Microscopy And Molecular Imaging",
    ),
    _skimage(
        "retina",
        "retina.jpg",
        3.2,
        "CC0 1.0 Universal Public Domain Dedication",
        "a fundus photograph of a normal left eye (Mikael Häggström), from Wikimedia Commons",
    ),
    _skimage(
        "rocket",
        "rocket.jpg",
        4.8,
        "public domain: released by SpaceX",
        "the launch of DSCOVR on Falcon 9, from SpaceX's photos on Flickr",
    ),
    _visp("klimt", "Klimt/Klimt.pgm", 3.2, "the Klimt image of ViSP's photometric servoing example"),
    _visp(
        "solvay",
        "Solvay/Solvay_conference_1927_Version2_1280x881.png",
        4.65,
        "the photograph of the 1927 Solvay conference",
    ),
    BenchScene(
        "blocks",
        "procedural",
        "photomoments",
        bundled.SCENES["blocks"].width_m,
        "MIT (photomoments)",
        "app.scenes.polygon_blocks: 60 seeded grey polygons on black (the study's scene blocks)",
        make=bundled.polygon_blocks,
    ),
    BenchScene(
        "texture",
        "procedural",
        "photomoments",
        bundled.SCENES["texture"].width_m,
        "MIT (photomoments)",
        "the bundled data/texture.png, app.scenes.dense_texture's seeded blobs (the study's scene texture)",
        make=bundled.bundled_texture,
    ),
)

#: The benchmark's scenes by name, available here or not.
SCENES: dict[str, BenchScene] = {s.name: s for s in _SCENES}


def bench_scene(name: str) -> BenchScene:
    """The entry `name` ("photo": the study's name for "hopper"); else a ValueError listing them."""
    return checks.key("scene", "hopper" if name == "photo" else name, SCENES)


def available_scenes(kind: Kind | None = None) -> list[BenchScene]:
    """The scenes that load here (of `kind`, or all), in the registry's order."""
    if kind is not None:
        KIND(kind)
    return [s for s in SCENES.values() if (kind is None or s.kind == kind) and s.available]


def unavailable_scenes() -> dict[str, str]:
    """{name: why it cannot be loaded here} for the scenes that do not load."""
    return {s.name: reason for s in SCENES.values() if (reason := s.unavailable()) is not None}


def build_scene(name: str, *, blur: float = 0.0, renderer: Renderer = "exact") -> PlanarScene:
    """The plane of the scene `name` (SceneUnavailable if its source is not installed)."""
    return bench_scene(name).build(blur=blur, renderer=renderer)


def draw_split(seed: int = SPLIT_SEED) -> dict[Half, tuple[str, ...]]:
    """The seeded split of every name: origin by origin (`Origin`'s order), its sorted names
    permuted by one generator, each dealt to the half with fewer so far (a tie: a coin from
    the same generator): each half holds half of every origin's names, to one."""
    rng = np.random.default_rng(checks.integer("seed", seed, minimum=0))
    halves: dict[Half, list[str]] = {"tuning": [], "held-out": []}
    for origin in ORIGIN.choices:
        names = sorted(s.name for s in _SCENES if s.origin == origin)
        for i in rng.permutation(len(names)):
            t, h = len(halves["tuning"]), len(halves["held-out"])
            half: Half = "tuning" if t < h or (t == h and rng.integers(2) == 0) else "held-out"
            halves[half].append(names[int(i)])
    return {h: tuple(sorted(names)) for h, names in halves.items()}


#: The split, drawn once by draw_split(SPLIT_SEED) and written here (tests check the two agree).
TUNING: tuple[str, ...] = ("astronaut", "clock", "coffee", "coins", "grass", "gravel", "retina", "solvay", "texture")
HELD_OUT: tuple[str, ...] = ("blocks", "brick", "camera", "chelsea", "hopper", "hubble", "ihc", "klimt", "rocket")


def split(half: Half) -> tuple[str, ...]:
    """The names of one half of the split ("tuning" or "held-out"), available or not."""
    return TUNING if HALF(half) == "tuning" else HELD_OUT
