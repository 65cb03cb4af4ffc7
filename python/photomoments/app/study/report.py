"""The study's outputs: rows written as they arrive, the per-method summary and its table."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import Generic, TypedDict, TypeVar

import numpy as np

from ..output import atomic_write_text
from .run import ROW_FIELDS, StudyRow


def read_rows(folder: Path) -> list[StudyRow]:
    """The rows of rows.jsonl in `folder`, without a last line cut short by a kill."""
    rows: list[StudyRow] = []
    path = folder / "rows.jsonl"
    if not path.is_file():
        return rows
    lines = path.read_text().split("\n")
    for i, line in enumerate(lines):
        if not line:
            continue
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            if i < len(lines) - 1:  # a broken line before the end: not a kill, a damaged file
                raise ValueError(f"{path}, line {i + 1}: not a row: {line[:60]!r}") from None
    return rows


R = TypeVar("R", bound=Mapping[str, object])


class RowWriter(Generic[R]):
    """Writes each row to rows.jsonl and rows.csv in `folder` at once (flushed), so an
    interrupted study keeps every row already run. `rows`: the rows of an interrupted study
    to keep (the files are rewritten with them, atomically, then appended to); `fields`: the
    CSV's columns (the study's; the benchmark gives its own)."""

    def __init__(self, folder: Path, rows: list[R] | None = None, fields: Sequence[str] = ROW_FIELDS) -> None:
        self.rows: list[R] = list(rows or [])
        atomic_write_text(folder / "rows.jsonl", "".join(json.dumps(r) + "\n" for r in self.rows))
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=list(fields))
        w.writeheader()
        w.writerows(self.rows)
        atomic_write_text(folder / "rows.csv", buf.getvalue())
        self._jsonl = open(folder / "rows.jsonl", "a")  # noqa: SIM115 - closed in __exit__
        self._csv_file = open(folder / "rows.csv", "a", newline="")  # noqa: SIM115
        self._csv = csv.DictWriter(self._csv_file, fieldnames=list(fields))

    def write(self, row: R) -> None:
        self.rows.append(row)
        self._jsonl.write(json.dumps(row) + "\n")
        self._jsonl.flush()
        self._csv.writerow(row)
        self._csv_file.flush()

    def __enter__(self) -> RowWriter[R]:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self._jsonl.close()
        self._csv_file.close()


class MethodSummary(TypedDict):
    """One method's line of summary.json: its counts, and the max, median and 95th percentile
    of the final translation (m) and rotation (deg) errors of the converged runs, and of
    every run that ended in the scene, converged or not ("in_scene_": where a noisy sensor
    leaves the moments a few millimetres from the pose, beyond the 1 mm of "converged")."""

    runs: int
    converged: int
    rate: float
    wrong_equilibrium: int
    above_threshold: int
    errors: int
    max_translation_error_m: float | None
    median_translation_error_m: float | None
    p95_translation_error_m: float | None
    max_rotation_error_deg: float | None
    median_rotation_error_deg: float | None
    p95_rotation_error_deg: float | None
    in_scene_max_translation_error_m: float | None
    in_scene_median_translation_error_m: float | None
    in_scene_p95_translation_error_m: float | None
    in_scene_max_rotation_error_deg: float | None
    in_scene_median_rotation_error_deg: float | None
    in_scene_p95_rotation_error_deg: float | None


def _spread(values: list[float | None]) -> tuple[float | None, float | None, float | None]:
    """(max, median, 95th percentile), None for none."""
    a = np.array(values, dtype=float)
    if not len(a):
        return None, None, None
    return float(np.percentile(a, 100.0)), float(np.percentile(a, 50.0)), float(np.percentile(a, 95.0))


def method_summary(rs: list[StudyRow]) -> MethodSummary:
    """The summary of one method's rows."""
    ok = [r for r in rs if r["converged"]]
    in_scene = [r for r in rs if r["status"] not in ("left-scene", "lost") and r["translation_error_m"] is not None]
    t = _spread([r["translation_error_m"] for r in ok])
    a = _spread([r["rotation_error_deg"] for r in ok])
    ts = _spread([r["translation_error_m"] for r in in_scene])
    as_ = _spread([r["rotation_error_deg"] for r in in_scene])
    return MethodSummary(
        runs=len(rs),
        converged=len(ok),
        rate=len(ok) / len(rs),
        wrong_equilibrium=sum(1 for r in rs if r["outcome"] == "wrong-equilibrium"),
        above_threshold=sum(1 for r in rs if r["outcome"] == "above-threshold"),
        errors=sum(1 for r in rs if r["outcome"] == "error"),
        max_translation_error_m=t[0],
        median_translation_error_m=t[1],
        p95_translation_error_m=t[2],
        max_rotation_error_deg=a[0],
        median_rotation_error_deg=a[1],
        p95_rotation_error_deg=a[2],
        in_scene_max_translation_error_m=ts[0],
        in_scene_median_translation_error_m=ts[1],
        in_scene_p95_translation_error_m=ts[2],
        in_scene_max_rotation_error_deg=as_[0],
        in_scene_median_rotation_error_deg=as_[1],
        in_scene_p95_rotation_error_deg=as_[2],
    )


def study_summary(rows: list[StudyRow]) -> dict[str, MethodSummary]:
    """{method: MethodSummary} from the rows, methods in alphabetical order."""
    return {m: method_summary([r for r in rows if r["method"] == m]) for m in sorted({r["method"] for r in rows})}


def format_rates(summary: dict[str, MethodSummary]) -> str:
    """The summary as a text table, one line per method."""
    lines = [
        f"{'method':<12} {'runs':>5} {'converged':>10} {'rate':>8} {'at pose, ‖e‖ > thr.':>20} {'wrong eq.':>10}"
        f"  {'t median / p95 (m)':>19}  {'R median / p95 (deg)':>19}"
    ]
    for m, s in summary.items():
        lines.append(
            f"{m:<12} {s['runs']:>5} {s['converged']:>10} {100 * s['rate']:>7.1f}% "
            f"{s['above_threshold']:>20} {s['wrong_equilibrium']:>10}"
            f"  {_pair(s['median_translation_error_m'], s['p95_translation_error_m']):>19}"
            f"  {_pair(s['median_rotation_error_deg'], s['p95_rotation_error_deg']):>19}"
        )
    return "\n".join(lines)


def _pair(median: float | None, p95: float | None) -> str:
    """'median / p95' of the converged runs, or '-' when none converged."""
    return "-" if median is None or p95 is None else f"{median:.2g} / {p95:.2g}"
