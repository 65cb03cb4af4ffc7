"""What a learnt method learns before its runs: PCA-VS's basis, from views of the study's scene
drawn with their own seed (`views_seed`), never from the starts, over `pca_range` times the
starts' extent (docs/methods.md). Each process learns it once (cached), from the same seeded
views, so every worker holds the same basis; `learn_pca` also returns the seconds it took,
which the study reports apart from the runs (learning.json)."""

from __future__ import annotations

import functools
import time

from ... import sim
from ...camera import Camera
from ...features import PCAFeature
from ..methods import parse_method
from .config import StudyConfig
from .scene import SceneKey, scene_key, study_scene


def view_ranges(cfg: StudyConfig, k: float | None = None) -> tuple[float, float, float]:
    """(offset m, tilt degrees, turn degrees) of the views: `k` (None: `pca_range`) times the
    extent of the starts (random: their draws' bounds; grid: the span, the farthest depth's
    distance and the turn; no tilt in 4 dof, where the starts have none)."""
    k = cfg.pca_range if k is None else k
    if cfg.starts == "random":
        return k * cfg.max_offset_m, k * cfg.max_tilt_deg, k * cfg.max_turn_deg
    reach = max([cfg.span, *(abs(z - cfg.desired_depth) for z in cfg.depths)])
    return k * reach, 0.0 if cfg.dof == 4 else k * cfg.max_tilt_deg, k * abs(cfg.rotation_deg)


@functools.lru_cache(maxsize=4)
def _learn(
    key: SceneKey,
    desired: float,
    views: int,
    seed: int,
    ranges: tuple[float, float, float],
    dof: int,
    components: int,
) -> tuple[PCAFeature, float]:
    t0 = time.perf_counter()
    cam = Camera.default()
    offset, tilt, turn = ranges
    images = sim.learning_views(
        study_scene(key),
        cam,
        sim.pose((0, 0, desired)),
        views,
        seed=seed,
        max_offset_m=offset,
        max_tilt_deg=tilt,
        max_turn_deg=turn,
    )
    feature = PCAFeature.learn(cam, images, components=components, depth=desired, dof=4 if dof == 4 else 6)
    return feature, time.perf_counter() - t0


def learn_pca(cfg: StudyConfig, method: str = "pca") -> tuple[PCAFeature, float]:
    """The study's PCA feature for the method `method` (its views, range and components, else
    the config's `pca_views`, `pca_range` and 32), cached per process, and the seconds its
    learning took."""
    spec = parse_method(method)
    views, k = spec.get("views", cfg.pca_views), spec.get("range", cfg.pca_range)
    key = scene_key(cfg)
    return _learn(
        key, cfg.desired_depth, views, cfg.views_seed, view_ranges(cfg, k), cfg.dof, spec.get("components", 32)
    )
