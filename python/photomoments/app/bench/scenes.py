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
* a user's image file, named ``file:PATH@WIDTH`` (`file_scene`): in no half.

Grey levels, and a user's file as a scene: scene_entry.py.

Plane widths: a photograph's plane is 3.2 m across its shorter side (the study's `photo`,
tools/scene_survey.py's rule): the default camera sees only texture at 1.8 m (a 1.44 m x
1.08 m view) and from every start of V-C's grid (2.5 m across a square needed). `blocks` and
`texture` keep `app.scenes`' widths.

The split: `draw_split` deals every name, installed or not, source by source in a seeded
order, to the half with fewer so far (a tie: a seeded coin); `TUNING`, `HELD_OUT` are its result.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ... import checks
from ...sim import PlanarScene, Renderer
from .. import scenes as bundled
from .scene_entry import KIND, ORIGIN, BenchScene, Kind, SceneUnavailable, _file_entry, file_scene

__all__ = [
    "DESIRED_DEPTH",
    "HALF",
    "HELD_OUT",
    "KIND",
    "ORIGIN",
    "SCENES",
    "SHORTER_SIDE_M",
    "SPLIT_SEED",
    "TUNING",
    "BenchScene",
    "Half",
    "Kind",
    "SceneUnavailable",
    "available_scenes",
    "bench_scene",
    "build_scene",
    "draw_split",
    "file_scene",
    "split",
    "unavailable_scenes",
]

Half = Literal["tuning", "held-out"]
HALF: checks.Choice[Half] = checks.Choice("half", Half)

#: The study's desired depth (StudyConfig.desired_depth), at which the widths fill the view.
DESIRED_DEPTH = 1.8
#: A photograph's plane is this wide across the image's shorter side (m).
SHORTER_SIDE_M = 3.2
#: The seed of the split's draw (the issue's number).
SPLIT_SEED = 19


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
    """The entry `name` ("photo": the study's "hopper"; ``file:PATH@WIDTH``: `file_scene`);
    else a ValueError listing them."""
    if name.startswith("file:"):
        return _file_entry(name)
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
    for origin in ORIGIN.choices[:-1]:  # not "file": a user's files are in no half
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
