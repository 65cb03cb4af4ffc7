"""The study's outputs: rows written as they arrive, the per-method summary and its table."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from types import TracebackType
from typing import Any

from .run import ROW_FIELDS


class RowWriter:
    """Writes each row to rows.jsonl and rows.csv in `folder` at once (flushed), so an
    interrupted study keeps every row already run."""

    def __init__(self, folder: Path) -> None:
        self._jsonl = open(folder / "rows.jsonl", "w")  # noqa: SIM115 - closed in __exit__
        self._csv_file = open(folder / "rows.csv", "w", newline="")  # noqa: SIM115
        self._csv = csv.DictWriter(self._csv_file, fieldnames=list(ROW_FIELDS))
        self._csv.writeheader()
        self.rows: list[dict[str, Any]] = []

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


def study_summary(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """{method: {"runs", "converged", "rate", "wrong_equilibrium", "above_threshold",
    "max_translation_error_m", "max_rotation_error_deg"}} from the rows."""
    out = {}
    for m in sorted({r["method"] for r in rows}):
        rs = [r for r in rows if r["method"] == m]
        ok = [r for r in rs if r["converged"]]
        out[m] = dict(
            runs=len(rs),
            converged=len(ok),
            rate=len(ok) / len(rs),
            wrong_equilibrium=sum(1 for r in rs if r["outcome"] == "wrong-equilibrium"),
            above_threshold=sum(1 for r in rs if r["outcome"] == "above-threshold"),
            max_translation_error_m=max((r["translation_error_m"] for r in ok), default=None),
            max_rotation_error_deg=max((r["rotation_error_deg"] for r in ok), default=None),
        )
    return out


def format_rates(summary: dict[str, dict[str, Any]]) -> str:
    """The summary as a text table, one line per method."""
    lines = [f"{'method':<12} {'runs':>5} {'converged':>10} {'rate':>8} {'at pose, ‖e‖ > thr.':>20} {'wrong eq.':>10}"]
    for m, s in summary.items():
        lines.append(
            f"{m:<12} {s['runs']:>5} {s['converged']:>10} {100 * s['rate']:>7.1f}% "
            f"{s['above_threshold']:>20} {s['wrong_equilibrium']:>10}"
        )
    return "\n".join(lines)
