"""What a learnt method (pca) learns before its benchmark runs: PCA-VS's basis from seeded
views of the run's scene around the protocol's desired pose, as the study learns it
(app/study/learnt.py): `views` views (200), over `range` (2) times the extent of the
protocol's starts, never from the starts themselves. The extent is read from a draw of
`EXTENT_DRAW` starts with the seed `VIEWS_SEED` (not a run's seed): the largest offset (m) and
the largest rotation (degrees, as both the tilt and the turn; no tilt in 4 dof). Each process
learns a basis once per (protocol, scene, method) and keeps it (`learn_pca`)."""

from __future__ import annotations

import functools

import numpy as np

from ... import sim
from ...features import PCAFeature
from ..methods import parse_method
from .protocols import protocol

#: The seed of the views and of the extent's draw, apart from every run's (the study's views_seed).
VIEWS_SEED = 1
#: How many starts the extent is read from.
EXTENT_DRAW = 200


def extent(protocol_name: str) -> tuple[float, float, float]:
    """(offset m, tilt degrees, turn degrees): the protocol's starts' largest displacement."""
    p = protocol(protocol_name)
    starts = p.starts(EXTENT_DRAW if p.name != "v-c" else None, seed=VIEWS_SEED)
    offset = max(s.translation_m for s in starts)
    rotation = max(s.rotation_deg for s in starts)
    return offset, 0.0 if p.dof == 4 else rotation, rotation


@functools.lru_cache(maxsize=4)
def learn_pca(protocol_name: str, scene: sim.PlanarScene | sim.Scene3D, method: str) -> PCAFeature:
    """The PCA feature `method` (its views, range, components) learns for `protocol_name` on
    `scene` (the run's own scene object: run.py caches it, so this cache keys on it)."""
    p, spec = protocol(protocol_name), parse_method(method)
    k = float(spec.get("range", 2.0))
    offset, tilt, turn = (k * e for e in extent(p.name))
    images = sim.learning_views(
        scene,
        p.camera,
        p.cdMo,
        spec.get("views", 200),
        seed=VIEWS_SEED,
        max_offset_m=offset,
        max_tilt_deg=tilt,
        max_turn_deg=turn,
    )
    components = spec.get("components", 32)
    return PCAFeature.learn(p.camera, np.asarray(images), components=components, depth=p.depth, dof=p.dof)
