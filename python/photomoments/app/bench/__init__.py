"""The benchmark (issue 19), under construction: its scenes, protocols, perturbations and statistics so far.

scenes    the registry of scenes (photographs that install offline, the procedural ones),
          their licences and sources, and the split into a tuning and a held-out half
normal    the normal quantile (Acklam's, one Halley step)
stats     Wilson intervals, bootstraps over scenes, McNemar's exact test, Holm's correction
perturb   the perturbations (lighting, moving lights, occlusion, the 8-bit sensor, blur, a
          wrong depth, a calibration error, latency), each with a strength, seeded per run
summary   the per-cell, pooled-over-scenes and paired-comparison tables from the rows
figures   rate by method (Wilson bars) and against the start's displacement
run       one run: a protocol's start, a scene, a method, a perturbation; its row
protocols where the starts come from and what counts as success: v-c, look-at (dlvs),
          visp, random-6dof, v-d (protocol_starts: their generators)
"""

from __future__ import annotations

from .latency import PerturbedLaw
from .normal import normal_quantile
from .perturb import PERTURBATIONS, Perturbation, RunPerturbation
from .protocol_starts import Start
from .protocols import PROTOCOL, PROTOCOLS, Protocol, ProtocolName, protocol
from .run import BenchRow, bench_run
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
from .stats import (
    bootstrap_pooled_rate,
    bootstrap_rate_difference,
    discordant,
    holm,
    mcnemar_exact,
    mcnemar_paired,
    wilson_interval,
)
from .summary import (
    CELL_KEYS,
    CellSummary,
    Comparison,
    PooledSummary,
    cell_summary,
    paired_comparisons,
    pooled_summary,
    summarize,
)

__all__ = [
    "CELL_KEYS",
    "HALF",
    "HELD_OUT",
    "PERTURBATIONS",
    "PROTOCOL",
    "PROTOCOLS",
    "SCENES",
    "SPLIT_SEED",
    "TUNING",
    "BenchRow",
    "BenchScene",
    "CellSummary",
    "Comparison",
    "Half",
    "Kind",
    "Perturbation",
    "PerturbedLaw",
    "PooledSummary",
    "Protocol",
    "ProtocolName",
    "RunPerturbation",
    "SceneUnavailable",
    "Start",
    "available_scenes",
    "bench_run",
    "bench_scene",
    "bootstrap_pooled_rate",
    "bootstrap_rate_difference",
    "build_scene",
    "cell_summary",
    "discordant",
    "draw_split",
    "holm",
    "mcnemar_exact",
    "mcnemar_paired",
    "normal_quantile",
    "paired_comparisons",
    "pooled_summary",
    "protocol",
    "split",
    "summarize",
    "unavailable_scenes",
    "wilson_interval",
]
