"""The `>>>` examples in the docstrings run, as scikit-image's do: every module of the
installed package (the application's too), and each is checked to hold examples where it says."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import numpy as np
import pytest

import photomoments

MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(photomoments.__path__, "photomoments.")
    if not m.name.endswith("__main__") and m.name.split(".")[1] != "_deprecation"
)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in finder.find(module, name, extraglobs={"np": np}):
        if test.examples:
            runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed (output above)"


def test_the_examples_are_there():
    # The modules whose docstrings promise an example: a test that finds none would pass.
    counted = {}
    for name in (
        "photomoments.camera",
        "photomoments.moments",
        "photomoments.servo",
        "photomoments.checks",
        "photomoments.points",
        "photomoments.features.points",
        "photomoments.app.bench.perturb",
        "photomoments.app.bench.normal",
        "photomoments.app.bench.stats",
        "photomoments.app.bench.summary",
    ):
        tests = doctest.DocTestFinder().find(importlib.import_module(name), name)
        counted[name] = sum(len(t.examples) for t in tests)
    assert all(n >= 2 for n in counted.values()), counted
