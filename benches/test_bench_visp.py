"""photomoments and ViSP 3.5 side by side (benches/visp/peer.py): the timing table with the
ratios, printed at the end of `python -m pytest benches --benchmark-enable` (pytest-benchmark
does not time ViSP's C++ program, so peer.py times both sides, interleaved, and this test
hands its table to the closing summary). Skipped without ViSP or without --benchmark-enable.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

PEER = Path(__file__).resolve().parent / "visp" / "peer.py"
#: Where the table waits for the closing summary (conftest.py).
VISP_TABLE = pytest.StashKey[str]()


def _load_peer():
    spec = importlib.util.spec_from_file_location("visp_peer", PEER)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["visp_peer"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_visp_peer_times(request, tmp_path):
    if not request.config.getoption("benchmark_enable"):  # the addopts disable, the flag enables
        pytest.skip("timing: run with --benchmark-enable")
    peer = _load_peer()
    reason = peer.missing_reason()
    if reason:
        pytest.skip(reason)
    res = peer.compare(tmp_path, rounds=3)
    times = res["times_us"]
    assert all(t["ours"] > 0 and t["visp"] > 0 for t in times.values())
    request.config.stash[VISP_TABLE] = peer.machine() + "\n\n" + peer.table(res)
