"""The study's outputs: rows written as they arrive, the per-method summary and its table."""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from .run import ROW_FIELDS


def atomic_write_text(path: Path, text: str) -> None:
    """Write `text` to `path` through a temporary file and a rename: a kill at any moment
    leaves the old file or the new one."""
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def read_rows(folder: Path) -> list[dict[str, Any]]:
    """The rows of rows.jsonl in `folder`, without a last line cut short by a kill."""
    rows: list[dict[str, Any]] = []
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


class RowWriter:
    """Writes each row to rows.jsonl and rows.csv in `folder` at once (flushed), so an
    interrupted study keeps every row already run. `rows`: the rows of an interrupted study
    to keep (the files are rewritten with them, atomically, then appended to)."""

    def __init__(self, folder: Path, rows: list[dict[str, Any]] | None = None) -> None:
        self.rows: list[dict[str, Any]] = list(rows or [])
        atomic_write_text(folder / "rows.jsonl", "".join(json.dumps(r) + "\n" for r in self.rows))
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=list(ROW_FIELDS))
        w.writeheader()
        w.writerows(self.rows)
        atomic_write_text(folder / "rows.csv", buf.getvalue())
        self._jsonl = open(folder / "rows.jsonl", "a")  # noqa: SIM115 - closed in __exit__
        self._csv_file = open(folder / "rows.csv", "a", newline="")  # noqa: SIM115
        self._csv = csv.DictWriter(self._csv_file, fieldnames=list(ROW_FIELDS))

    def write(self, row: dict[str, Any]) -> None:
        self.rows.append(row)
        self._jsonl.write(json.dumps(row) + "\n")
        self._jsonl.flush()
        self._csv.writerow(row)
        self._csv_file.flush()

    def __enter__(self) -> RowWriter:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self._jsonl.close()
        self._csv_file.close()


ERRORS = ("translation_error_m", "rotation_error_deg")


def study_summary(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """{method: {"runs", "converged", "rate", "wrong_equilibrium", "above_threshold", and the
    max, median and 95th percentile of the converged runs' final translation (m) and rotation
    (deg) errors: "max_translation_error_m", "median_translation_error_m",
    "p95_translation_error_m", ... "_rotation_error_deg"}, and the same three prefixed
    "in_scene_" over every run that ended in the scene, converged or not (where a noisy sensor
    leaves the moments a few millimetres from the pose, beyond the 1 mm of "converged")} from
    the rows."""
    out = {}
    for m in sorted({r["method"] for r in rows}):
        rs = [r for r in rows if r["method"] == m]
        ok = [r for r in rs if r["converged"]]
        out[m] = summary = dict[str, Any](
            runs=len(rs),
            converged=len(ok),
            rate=len(ok) / len(rs),
            wrong_equilibrium=sum(1 for r in rs if r["outcome"] == "wrong-equilibrium"),
            above_threshold=sum(1 for r in rs if r["outcome"] == "above-threshold"),
            errors=sum(1 for r in rs if r["outcome"] == "error"),
        )
        in_scene = [r for r in rs if r.get("status") not in ("left-scene", "lost") and r[ERRORS[0]] is not None]
        for prefix, group in (("", ok), ("in_scene_", in_scene)):
            for key in ERRORS:
                errors = np.array([r[key] for r in group], dtype=float)
                for stat, value in (("max", 100.0), ("median", 50.0), ("p95", 95.0)):
                    summary[f"{prefix}{stat}_{key}"] = float(np.percentile(errors, value)) if len(errors) else None
    return out


def format_rates(summary: dict[str, dict[str, Any]]) -> str:
    """The summary as a text table, one line per method."""
    lines = [
        f"{'method':<12} {'runs':>5} {'converged':>10} {'rate':>8} {'at pose, ‖e‖ > thr.':>20} {'wrong eq.':>10}"
        f"  {'t median / p95 (m)':>19}  {'R median / p95 (deg)':>19}"
    ]
    for m, s in summary.items():
        lines.append(
            f"{m:<12} {s['runs']:>5} {s['converged']:>10} {100 * s['rate']:>7.1f}% "
            f"{s['above_threshold']:>20} {s['wrong_equilibrium']:>10}"
            f"  {_pair(s, 'translation_error_m'):>19}  {_pair(s, 'rotation_error_deg'):>19}"
        )
    return "\n".join(lines)


def _pair(s: dict[str, Any], key: str) -> str:
    """'median / p95' of the converged runs, or '-' when none converged."""
    if s.get(f"median_{key}") is None:
        return "-"
    return f"{s[f'median_{key}']:.2g} / {s[f'p95_{key}']:.2g}"
