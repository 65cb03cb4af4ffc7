"""The README's example runs as printed and gives the numbers the README states."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import pytest

import photomoments as pm

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_example_runs_and_converges(tmp_path, monkeypatch, capsys):
    text = README.read_text()
    code = re.search(r"## Example.*?```python\n(.*?)```", text, re.S).group(1)
    assert len(code.splitlines()) <= 15
    monkeypatch.chdir(tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        exec(compile(code, str(README), "exec"), {})
    assert any(issubclass(w.category, pm.BorderLeakWarning) for w in caught)  # as the README says
    first, second = capsys.readouterr().out.splitlines()
    assert first.startswith("ok [")
    converged, iterations, t, r = second.split()
    assert converged == "True" and iterations == "209"  # the README: 209 iterations
    assert float(t) == pytest.approx(1.14e-9, rel=0.05) and float(r) == pytest.approx(1.86e-8, rel=0.05)
    assert (tmp_path / "run.png").stat().st_size > 10_000
