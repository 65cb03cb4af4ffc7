"""The benchmark of issue 19, under construction: so far its scenes.

scenes    the registry of scenes (photographs that install offline, the procedural ones),
          their licences and sources, and the split into a tuning and a held-out half
"""

from __future__ import annotations

from .scenes import (
    HALF,
    HELD_OUT,
    SCENES,
    SPLIT_SEED,
    TUNING,
    BenchScene,
    Half,
    Kind,
    SceneUnavailable,
    available_scenes,
    bench_scene,
    build_scene,
    draw_split,
    split,
    unavailable_scenes,
)

__all__ = [
    "HALF",
    "HELD_OUT",
    "SCENES",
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
    "split",
    "unavailable_scenes",
]
