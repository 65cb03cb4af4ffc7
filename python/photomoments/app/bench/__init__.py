"""The benchmark (issue 19).

stats     Wilson intervals, bootstraps over scenes, McNemar's exact test, Holm's correction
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

__all__ = [
    "bootstrap_pooled_rate",
    "bootstrap_rate_difference",
    "discordant",
    "holm",
    "mcnemar_exact",
    "mcnemar_paired",
    "normal_quantile",
    "wilson_interval",
]
