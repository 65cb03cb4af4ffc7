"""The SIMD switch (rust/simd.rs): PHOTOMOMENTS_SIMD caps every kernel's level, simd_level()
reports the level used, and a wrong value fails the import with a ValueError."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import photomoments as pm

#: What simd_level() reports for each value of PHOTOMOMENTS_SIMD.
REPORTED = {"avx512": "avx512", "avx2": "avx2+fma", "avx2+fma": "avx2+fma", "neon": "neon", "scalar": "scalar"}

#: Order-8 radial moments of the bundled image, in float64 and uint8: printed as JSON.
MOMENTS = """
import json, warnings
import numpy as np
import photomoments as pm
with warnings.catch_warnings():
    warnings.simplefilter("ignore", pm.BorderLeakWarning)
    engine = pm.MomentEngine(pm.Camera.default(), 8, pm.RadialWeight(a=650.0))
img = pm.bundled_image()
print(json.dumps([pm.simd_level(), engine.moments(img).tolist(), engine.moments(img.astype(np.float64)).tolist()]))
"""


def _python(code: str, simd: str | None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env.pop("PHOTOMOMENTS_SIMD", None)
    if simd is not None:
        env["PHOTOMOMENTS_SIMD"] = simd
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)


def test_the_level_reported_is_the_one_asked_for():
    asked = os.environ.get("PHOTOMOMENTS_SIMD", "").strip().lower()
    assert pm.simd_level() in {"avx512", "avx2+fma", "neon", "scalar"}
    if asked:
        assert pm.simd_level() == REPORTED[asked]


def test_an_unknown_value_fails_the_import():
    proc = _python("import photomoments", "sse9")
    assert proc.returncode != 0
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith('ValueError: PHOTOMOMENTS_SIMD="sse9" is not a SIMD level on '), proc.stderr
    assert "scalar" in last and "leave it unset" in last


def test_a_level_above_the_cpu_fails_the_import():
    best = _python("import photomoments; print(photomoments.simd_level())", None).stdout.strip()
    above = {"avx2+fma": "avx512", "scalar": "avx2" if best == "scalar" and _is_x86() else None}.get(best)
    if above is None:
        pytest.skip(f"this CPU runs the highest level of its architecture ({best})")
    proc = _python("import photomoments", above)
    assert proc.returncode != 0
    assert f"asks for more than this CPU has: its best is {best}" in proc.stderr, proc.stderr


def _is_x86() -> bool:
    import platform

    return platform.machine().lower() in {"x86_64", "amd64"}


def test_every_level_gives_the_same_moments_to_rounding():
    """The scalar kernel, and AVX2 on an AVX-512 CPU, against the CPU's best: the same moments
    up to rounding (their sums go in other orders), and at each level uint8 and float64 give
    the same bits. Measured on the AVX-512 machine, max |difference| / max |m|: 4.1e-18
    (AVX2), 1.3e-19 (scalar); the tolerance is ten times the larger."""
    best_run = _python(MOMENTS, None)
    assert best_run.returncode == 0, best_run.stderr
    best, m8, m64 = json.loads(best_run.stdout)
    assert m8 == m64
    levels = ["scalar"] + (["avx2"] if best == "avx512" else [])
    for level in levels:
        proc = _python(MOMENTS, level)
        assert proc.returncode == 0, proc.stderr
        got, g8, g64 = json.loads(proc.stdout)
        assert got == REPORTED[level]
        assert g8 == g64, level
        scale = np.abs(np.asarray(m8)).max()
        err = np.abs(np.asarray(g8) - np.asarray(m8)).max() / scale
        assert err <= 4e-17, (level, err)
