"""The benchmark's statistics, NumPy and the standard library only (docs/benchmark.md,
"Statistics"): the Wilson interval of a rate, the bootstrap over scenes of a pooled rate and
of a paired rate difference, McNemar's exact test on paired outcomes and Holm's correction.

>>> wilson_interval(8, 10)
(0.4901..., 0.9433...)
>>> mcnemar_exact(0, 6), holm([0.01, 0.04, 0.03, 0.005])
(0.03125, [0.03, 0.06, 0.06, 0.02])
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from ... import checks
from .normal import normal_quantile


def _confidence(confidence: float) -> float:
    c = checks.real("confidence", confidence)
    if not 0.0 < c < 1.0:
        raise ValueError(f"confidence must be strictly between 0 and 1, got {c}")
    return c


def _counts(converged: int, runs: int) -> tuple[int, int]:
    k = checks.integer("converged", converged, minimum=0)
    n = checks.integer("runs", runs, minimum=1)
    if k > n:
        raise ValueError(f"converged must be at most runs, got converged = {k} > runs = {n}")
    return k, n


def wilson_interval(converged: int, runs: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of a success rate.

    With p̂ = k/n and z = Φ⁻¹((1 + confidence)/2), the rates p that a two-sided score test
    at that level does not reject:
    (p̂ + z²/2n ± z √(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n). Its bounds stay in [0, 1]; at
    k = 0 the low bound is 0 and at k = n the high one is 1 (set exactly).

    Parameters
    ----------
    converged : int
        The runs that converged, k, 0 ≤ k ≤ n.
    runs : int
        The runs, n ≥ 1. No runs is a ValueError: a cell without runs has no rate, and
        the benchmark never makes one.
    confidence : float, optional
        The interval's level, strictly between 0 and 1 (0.95).

    Returns
    -------
    tuple of float
        (low, high).

    Examples
    --------
    >>> wilson_interval(8, 10)
    (0.4901..., 0.9433...)
    >>> wilson_interval(0, 10)
    (0.0, 0.2775...)
    """
    k, n = _counts(converged, runs)
    z = normal_quantile(0.5 + _confidence(confidence) / 2.0)
    p = k / n
    z2n = z * z / n
    center = (p + z2n / 2.0) / (1.0 + z2n)
    half = z / (1.0 + z2n) * math.sqrt(p * (1.0 - p) / n + z2n / (4.0 * n))
    low = 0.0 if k == 0 else max(0.0, center - half)
    high = 1.0 if k == n else min(1.0, center + half)
    return low, high


def mcnemar_exact(a_only: int, b_only: int) -> float:
    """McNemar's exact test: the two-sided binomial test of the discordant pairs.

    Of the d = b + c starts where exactly one method converged, b are A's alone. Under the
    null hypothesis (the two methods' rates are equal) b ~ Binomial(d, 1/2), and
    p = min(1, 2 Σ_{i ≤ min(b, c)} C(d, i) / 2^d), summed in integers. No discordant pair
    gives p = 1.

    Parameters
    ----------
    a_only, b_only : int
        The starts where only A, or only B, converged.

    Returns
    -------
    float
        The two-sided p-value.

    Examples
    --------
    >>> mcnemar_exact(0, 6)  # 2 (1/2)^6
    0.03125
    >>> mcnemar_exact(3, 3)
    1.0
    """
    b = checks.integer("a_only", a_only, minimum=0)
    c = checks.integer("b_only", b_only, minimum=0)
    d, k = b + c, min(b, c)
    term, tail = 1, 1
    for i in range(k):
        term = term * (d - i) // (i + 1)
        tail += term
    return min(1.0, tail / 2 ** (d - 1)) if d else 1.0


def discordant(a: npt.ArrayLike, b: npt.ArrayLike) -> tuple[int, int]:
    """(A only, B only): the starts where only method A, or only B, converged.

    Parameters
    ----------
    a, b : array_like of bool
        The outcomes (converged or not) of the two methods on the same starts, in the same order.

    Examples
    --------
    >>> discordant([True, True, False, False], [True, False, True, False])
    (1, 1)
    """
    x, y = _outcomes("a", a), _outcomes("b", b)
    if x.shape != y.shape:
        raise ValueError(f"a and b must be the outcomes of the same starts, got {len(x)} and {len(y)} outcomes")
    return int(np.sum(x & ~y)), int(np.sum(~x & y))


def mcnemar_paired(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    """McNemar's exact p-value (mcnemar_exact) of two methods' outcomes on the same starts.

    Examples
    --------
    >>> mcnemar_paired([True] * 7 + [False], [False] * 7 + [False])  # 7 vs 0: 2 (1/2)^7
    0.015625
    """
    return mcnemar_exact(*discordant(a, b))


def _outcomes(name: str, value: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    x = np.asarray(value)
    if x.ndim != 1 or (x.size and x.dtype != np.bool_):
        raise TypeError(f"{name} must be a one-dimensional sequence of booleans, got {x.dtype} of shape {x.shape}")
    return x.astype(bool)


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm's step-down adjustment of m p-values, in their order.

    Sorted p(1) ≤ ... ≤ p(m), the adjusted p(i) is max over j ≤ i of min(1, (m − j + 1) p(j)):
    monotone in the p-values, capped at 1. Rejecting where the adjusted value is ≤ α keeps the
    family-wise error rate at α, whatever the dependence between the tests.

    Parameters
    ----------
    pvalues : sequence of float
        Each in [0, 1].

    Returns
    -------
    list of float

    Examples
    --------
    >>> holm([0.01, 0.04, 0.03, 0.005])
    [0.03, 0.06, 0.06, 0.02]
    """
    p = [checks.real(f"pvalues[{i}]", v) for i, v in enumerate(pvalues)]
    bad = [i for i, v in enumerate(p) if not 0.0 <= v <= 1.0]
    if bad:
        raise ValueError(f"pvalues must be in [0, 1], got pvalues[{bad[0]}] = {p[bad[0]]}")
    m = len(p)
    out = [0.0] * m
    running = 0.0
    for rank, i in enumerate(sorted(range(m), key=p.__getitem__)):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out


def _resamples(per_scene: Sequence[Sequence[int]], resamples: int, seed: int, width: int) -> npt.NDArray[np.int64]:
    """The scenes' counts (S, width) resampled: (resamples, width) sums over S scenes drawn."""
    counts = np.array(per_scene, dtype=np.int64)
    if counts.ndim != 2 or counts.shape[1] != width:
        raise ValueError(f"per_scene must be a sequence of {width}-tuples of counts, got shape {counts.shape}")
    if len(counts) < 2:
        raise ValueError(f"a bootstrap over scenes needs at least 2 scenes, got {len(counts)}")
    if np.any(counts < 0) or np.any(counts[:, -1] < 1) or np.any(counts[:, :-1] > counts[:, -1:]):
        raise ValueError("per_scene: every scene needs runs >= 1 and 0 <= converged <= runs")
    b = checks.integer("resamples", resamples, minimum=1)
    rng = np.random.default_rng(checks.integer("seed", seed))
    picks = rng.integers(0, len(counts), size=(b, len(counts)))
    sums: npt.NDArray[np.int64] = counts[picks].sum(axis=1)
    return sums


def _percentiles(values: npt.NDArray[np.float64], confidence: float) -> tuple[float, float]:
    tail = 50.0 * (1.0 - _confidence(confidence))
    low, high = np.percentile(values, [tail, 100.0 - tail])
    return float(low), float(high)


def bootstrap_pooled_rate(
    per_scene: Sequence[tuple[int, int]], *, resamples: int = 10_000, seed: int = 0, confidence: float = 0.95
) -> tuple[float, float, float]:
    """A rate pooled over scenes, with its percentile interval from a bootstrap over scenes.

    Each resample draws S scenes with replacement and takes Σ converged / Σ runs over them.
    The starts are nested in the scenes: resampling whole scenes keeps the spread between
    scenes, which a Wilson interval on the pooled counts ignores.

    Parameters
    ----------
    per_scene : sequence of (converged, runs)
        One pair per scene, at least two scenes, each with runs ≥ 1.
    resamples : int, optional
        The bootstrap resamples (10 000).
    seed : int, optional
        The seed of the numpy.random.Generator: the same seed, the same interval.
    confidence : float, optional
        The interval's level (0.95).

    Returns
    -------
    tuple of float
        (rate, low, high): the pooled rate of the scenes given, and the interval.

    Examples
    --------
    >>> bootstrap_pooled_rate([(5, 10), (5, 10), (5, 10)])  # the same rate everywhere
    (0.5, 0.5, 0.5)
    """
    sums = _resamples(per_scene, resamples, seed, 2)
    total = np.array(per_scene, dtype=np.int64).sum(axis=0)
    return (float(total[0] / total[1]), *_percentiles(sums[:, 0] / sums[:, 1], confidence))


def bootstrap_rate_difference(
    per_scene: Sequence[tuple[int, int, int]], *, resamples: int = 10_000, seed: int = 0, confidence: float = 0.95
) -> tuple[float, float, float]:
    """The difference of two methods' pooled rates on the same starts, bootstrapped over scenes.

    Parameters
    ----------
    per_scene : sequence of (a_converged, b_converged, runs)
        Per scene, the paired starts where A converged, where B did, and their number.
    resamples, seed, confidence
        As for bootstrap_pooled_rate.

    Returns
    -------
    tuple of float
        (rate A − rate B, low, high).

    Examples
    --------
    >>> bootstrap_rate_difference([(8, 4, 10), (6, 2, 10)])  # A 4 ahead in each scene
    (0.4, 0.4, 0.4)
    """
    sums = _resamples(per_scene, resamples, seed, 3)
    total = np.array(per_scene, dtype=np.int64).sum(axis=0)
    return (float((total[0] - total[1]) / total[2]), *_percentiles((sums[:, 0] - sums[:, 1]) / sums[:, 2], confidence))
