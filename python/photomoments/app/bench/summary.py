"""The benchmark's tables from its rows (docs/benchmark.md, "Statistics"): one summary per
cell (protocol, scene, method, perturbation), the rates pooled over scenes, and the paired
comparisons of methods on the same starts.

A row is a mapping with the study's names (app.study.StudyRow): `converged` (bool),
`translation_error_m`, `rotation_error_deg` (float; None for a run that never measured them,
not for a converged one), `iterations`, the cell's keys, `start` (the start in its scene, for
pairing), and optionally `seconds` (the wall time of the run's iterations).

>>> rows = [{"method": "wpm", "converged": c, "translation_error_m": 1e-4, "rotation_error_deg": 0.01,
...          "iterations": 50} for c in (True, True, True, False)]
>>> s = summarize(rows, keys=("method",))[0]
>>> s["cell"], s["runs"], s["converged"], s["rate"], s["median_iterations"]
({'method': 'wpm'}, 4, 3, 0.75, 50.0)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import combinations
from typing import Any, TypedDict

import numpy as np

from .stats import bootstrap_pooled_rate, bootstrap_rate_difference, discordant, holm, mcnemar_exact, wilson_interval

Row = Mapping[str, Any]
#: The cell of the per-cell table: its keys, in order.
CELL_KEYS = ("protocol", "scene", "method", "perturbation")


class _Spread(TypedDict):
    """The counts, and the spread of the converged runs' final errors and iterations."""

    cell: dict[str, Any]
    runs: int
    converged: int
    rate: float
    median_translation_error_m: float | None
    p95_translation_error_m: float | None
    median_rotation_error_deg: float | None
    p95_rotation_error_deg: float | None
    median_iterations: float | None
    ms_per_iteration: float | None


class CellSummary(_Spread):
    """One cell ({key: value}): runs, converged, rate, its 95 % Wilson interval `ci95`; the
    median and p95 of the converged runs' final translation (m) and rotation (deg) errors and
    their median iterations (None when none converged); ms per iteration of the timed runs."""

    ci95: list[float]


class PooledSummary(_Spread):
    """A cell pooled over scenes: as CellSummary, with `scenes` and `ci95` the percentile
    interval of a bootstrap over scenes (None for one scene: nothing to resample)."""

    scenes: int
    ci95: list[float] | None


class Comparison(TypedDict):
    """Methods `a` and `b` on the `pairs` starts both ran, in `cell`: their rates there, the
    starts only one converged from (`a_only`, `b_only`), McNemar's exact p-value, the same
    Holm-corrected over the table (`p_holm`), and the rate difference a − b with its bootstrap
    interval over scenes (None for one scene)."""

    cell: dict[str, Any]
    a: str
    b: str
    pairs: int
    a_rate: float
    b_rate: float
    a_only: int
    b_only: int
    p_value: float
    p_holm: float
    difference: float
    difference_ci95: list[float] | None


def _field(rows: Sequence[Row], i: int, key: str) -> Any:
    try:
        return rows[i][key]
    except KeyError:
        raise ValueError(f"rows[{i}] has no {key!r}") from None


def _converged(rows: Sequence[Row], i: int) -> bool:
    c = _field(rows, i, "converged")
    if not isinstance(c, (bool, np.bool_)):
        raise TypeError(f"rows[{i}]['converged'] must be a bool, got {c!r}")
    return bool(c)


def _median_p95(values: list[float]) -> tuple[float | None, float | None]:
    if not values:
        return None, None
    median, p95 = np.percentile(np.array(values, dtype=float), [50.0, 95.0])
    return float(median), float(p95)


def _spread(rows: Sequence[Row], at: Sequence[int], cell: Mapping[str, Any]) -> _Spread:
    """The _Spread of rows[i] for i in `at`."""
    if not at:
        raise ValueError("rows must hold at least one run")
    ok = [i for i in at if _converged(rows, i)]
    errors: dict[str, list[float]] = {"translation_error_m": [], "rotation_error_deg": [], "iterations": []}
    for i in ok:
        for key, values in errors.items():
            v = _field(rows, i, key)
            if v is None:
                raise ValueError(f"rows[{i}] converged but its {key!r} is None")
            values.append(float(v))
    timed = [i for i in at if rows[i].get("seconds") is not None]
    steps = sum(int(_field(rows, i, "iterations")) for i in timed)
    seconds = sum(float(rows[i]["seconds"]) for i in timed)
    t, r = _median_p95(errors["translation_error_m"]), _median_p95(errors["rotation_error_deg"])
    return _Spread(
        cell=dict(cell),
        runs=len(at),
        converged=len(ok),
        rate=len(ok) / len(at),
        median_translation_error_m=t[0],
        p95_translation_error_m=t[1],
        median_rotation_error_deg=r[0],
        p95_rotation_error_deg=r[1],
        median_iterations=_median_p95(errors["iterations"])[0],
        ms_per_iteration=1000.0 * seconds / steps if steps else None,
    )


def cell_summary(rows: Sequence[Row], cell: Mapping[str, Any] | None = None) -> CellSummary:
    """The summary of one cell's rows (at least one), labelled `cell` ({key: value}).

    Examples
    --------
    >>> rows = [{"converged": c, "translation_error_m": t, "rotation_error_deg": 0.1, "iterations": n}
    ...         for c, t, n in ((True, 1e-4, 40), (True, 3e-4, 60), (False, 0.2, 500))]
    >>> s = cell_summary(rows)
    >>> s["converged"], round(s["median_translation_error_m"], 9), s["median_iterations"], s["ci95"]
    (2, 0.0002, 50.0, [0.2076..., 0.9385...])
    """
    return _cell(rows, range(len(rows)), cell or {})


def _cell(rows: Sequence[Row], at: Sequence[int], cell: Mapping[str, Any]) -> CellSummary:
    s = _spread(rows, at, cell)
    return CellSummary(**s, ci95=list(wilson_interval(s["converged"], s["runs"])))


def _groups(
    rows: Sequence[Row], keys: Sequence[str], at: Sequence[int] | None = None
) -> dict[tuple[Any, ...], list[int]]:
    """The indices of rows (those in `at`; None: all) by their values of `keys`, in the
    order the cells first appear."""
    groups: dict[tuple[Any, ...], list[int]] = {}
    for i in range(len(rows)) if at is None else at:
        groups.setdefault(tuple(_field(rows, i, k) for k in keys), []).append(i)
    return groups


def summarize(rows: Sequence[Row], keys: Sequence[str] = CELL_KEYS) -> list[CellSummary]:
    """A CellSummary per cell, the rows grouped by their values of `keys`, cells in the
    order they first appear in `rows`."""
    return [_cell(rows, at, dict(zip(keys, k, strict=True))) for k, at in _groups(rows, keys).items()]


def pooled_summary(
    rows: Sequence[Row],
    keys: Sequence[str] = ("protocol", "method", "perturbation"),
    *,
    scene: str = "scene",
    resamples: int = 10_000,
    seed: int = 0,
) -> list[PooledSummary]:
    """A PooledSummary per cell of `keys`, its scenes pooled.

    Parameters
    ----------
    rows : sequence of mappings
        The rows, as for summarize.
    keys : sequence of str, optional
        The keys of a pooled cell: a cell's keys but its scene.
    scene : str, optional
        The key naming the scene: the unit the bootstrap resamples.
    resamples, seed : int, optional
        Those of stats.bootstrap_pooled_rate, whose 95 % interval is `ci95`.
    """
    out = []
    for k, at in _groups(rows, keys).items():
        per_scene = [(sum(_converged(rows, i) for i in s), len(s)) for s in _groups(rows, (scene,), at).values()]
        ci = None
        if len(per_scene) > 1:
            ci = list(bootstrap_pooled_rate(per_scene, resamples=resamples, seed=seed)[1:])
        s = _spread(rows, at, dict(zip(keys, k, strict=True)))
        out.append(PooledSummary(**s, scenes=len(per_scene), ci95=ci))
    return out


def paired_comparisons(
    rows: Sequence[Row],
    keys: Sequence[str] = ("protocol", "perturbation"),
    *,
    pairs: Sequence[tuple[str, str]] | None = None,
    scene: str = "scene",
    start: Sequence[str] = ("start",),
    method: str = "method",
    resamples: int = 10_000,
    seed: int = 0,
) -> list[Comparison]:
    """Methods compared on the starts both ran, in each cell of `keys`.

    McNemar's exact test pools the cell's scenes; `p_holm` is Holm's correction of its p-value
    over every comparison returned; `difference_ci95` bootstraps over scenes.

    Parameters
    ----------
    rows : sequence of mappings
        The rows, as for summarize.
    keys : sequence of str, optional
        The keys of a cell in which methods are compared.
    pairs : sequence of (str, str), optional
        The (a, b) methods to compare in each cell; None: every pair of the methods there,
        in the order they appear.
    scene, start : str and sequence of str, optional
        The keys that name a start: its scene (the bootstrap's unit) and its place in it.
    method : str, optional
        The key naming the method.
    resamples, seed : int, optional
        Those of stats.bootstrap_rate_difference.

    Examples
    --------
    >>> rows = [{"method": m, "scene": "s", "start": i, "converged": c, "iterations": 9,
    ...          "translation_error_m": 0.0, "rotation_error_deg": 0.0}
    ...         for i in range(8) for m, c in (("wpm", i < 7), ("luminance", i < 1))]
    >>> c = paired_comparisons(rows, keys=())[0]
    >>> c["a"], c["b"], c["a_only"], c["b_only"], c["p_value"]
    ('wpm', 'luminance', 6, 0, 0.03125)
    """
    made: list[Comparison] = []
    for k, at in _groups(rows, keys).items():
        cell = dict(zip(keys, k, strict=True))
        outcomes: dict[str, dict[tuple[Any, ...], bool]] = {}
        for i in at:
            where = tuple(_field(rows, i, f) for f in (scene, *start))
            seen = outcomes.setdefault(_field(rows, i, method), {})
            if where in seen:
                named = ", ".join((scene, *start))
                raise ValueError(
                    f"rows[{i}]: a second row of {method} {rows[i][method]!r} at {named} = {where} in {cell}"
                )
            seen[where] = _converged(rows, i)
        for a, b in combinations(outcomes, 2) if pairs is None else pairs:
            made.append(_compare(cell, a, b, outcomes, resamples, seed))
    for c, p in zip(made, holm([c["p_value"] for c in made]), strict=True):
        c["p_holm"] = p
    return made


def _compare(
    cell: dict[str, Any], a: str, b: str, outcomes: dict[str, dict[tuple[Any, ...], bool]], resamples: int, seed: int
) -> Comparison:
    if a == b:
        raise ValueError(f"pairs must name two methods, got ({a!r}, {b!r})")
    for m in (a, b):
        if m not in outcomes:
            raise ValueError(f"pairs names method {m!r}, which has no rows in {cell}")
    at = [s for s in outcomes[a] if s in outcomes[b]]
    if not at:
        raise ValueError(f"methods {a!r} and {b!r} share no start in {cell}")
    x = np.array([outcomes[a][s] for s in at])
    y = np.array([outcomes[b][s] for s in at])
    a_only, b_only = discordant(x, y)
    per_scene: dict[Any, list[int]] = {}
    for s, u, v in zip(at, x, y, strict=True):
        counts = per_scene.setdefault(s[0], [0, 0, 0])
        counts[0] += int(u)
        counts[1] += int(v)
        counts[2] += 1
    ci = None
    if len(per_scene) > 1:
        scenes = [(c[0], c[1], c[2]) for c in per_scene.values()]
        ci = list(bootstrap_rate_difference(scenes, resamples=resamples, seed=seed)[1:])
    return Comparison(
        cell=cell,
        a=a,
        b=b,
        pairs=len(at),
        a_rate=float(x.mean()),
        b_rate=float(y.mean()),
        a_only=a_only,
        b_only=b_only,
        p_value=mcnemar_exact(a_only, b_only),
        p_holm=1.0,
        difference=float(x.mean() - y.mean()),
        difference_ci95=ci,
    )
