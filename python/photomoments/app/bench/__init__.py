"""The benchmark (issue 19).

stats     Wilson intervals, bootstraps over scenes, McNemar's exact test, Holm's correction
summary   the per-cell, pooled-over-scenes and paired-comparison tables from the rows
"""

from __future__ import annotations

from .stats import (
    bootstrap_pooled_rate,
    bootstrap_rate_difference,
    discordant,
    holm,
    mcnemar_exact,
    mcnemar_paired,
    normal_quantile,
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
    "CellSummary",
    "Comparison",
    "PooledSummary",
    "bootstrap_pooled_rate",
    "bootstrap_rate_difference",
    "cell_summary",
    "discordant",
    "holm",
    "mcnemar_exact",
    "mcnemar_paired",
    "normal_quantile",
    "paired_comparisons",
    "pooled_summary",
    "summarize",
    "wilson_interval",
]
