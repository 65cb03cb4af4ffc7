"""Benchmark set-up: one thread everywhere (OpenBLAS, OpenCV, rayon), and a closing table of
median times with ratios to the cv2.moments and NumPy baselines.

Run on purpose (ordinary test runs skip benches/ and disable timing):
    python -m pytest benches --benchmark-enable
"""

from __future__ import annotations

import os

# Before NumPy loads: the NumPy baseline gets one BLAS thread, like the others.
# (rayon is not limited: moments_batch is the one call meant to use all cores.)
for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")


def pytest_configure(config):
    import cv2

    cv2.setNumThreads(1)


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    from test_bench_moments import INTERLEAVED
    from test_bench_visp import VISP_TABLE

    if INTERLEAVED in config.stash:  # test_bench_moments.py: the moment targets, interleaved
        terminalreporter.write_sep("-", "photomoments: the moment targets, interleaved (one thread)")
        terminalreporter.write_line(config.stash[INTERLEAVED])

    if VISP_TABLE in config.stash:  # test_bench_visp.py: ViSP and photomoments, interleaved
        terminalreporter.write_sep("-", "photomoments and ViSP 3.5 (benches/visp/peer.py)")
        terminalreporter.write_line(config.stash[VISP_TABLE])
    session = getattr(config, "_benchmarksession", None)
    if session is None or not session.benchmarks:
        return
    groups = {}
    for bench in session.benchmarks:
        if bench.stats is not None:
            groups.setdefault(bench.group or "", []).append(bench)
    tr = terminalreporter
    for group, benches in groups.items():
        ref_cv = next((b.stats.min for b in benches if "cv2" in b.name and "uint8" in b.name), None)
        ref_cv = ref_cv or next((b.stats.min for b in benches if b.name == "render_opencv_magnified"), None)
        ref_np = next((b.stats.min for b in benches if "numpy" in b.name), None)
        tr.write_sep("-", f"photomoments: {group} (one thread unless noted)")
        tr.write_line(f"{'benchmark':<50} {'min':>9} {'median':>9} {'min / cv2':>13} {'min / NumPy':>12}")
        for b in sorted(benches, key=lambda b: b.stats.min):
            t, med = b.stats.min, b.stats.median
            cv = f"{t / ref_cv:.2f}x" if ref_cv else "-"
            npr = f"{t / ref_np:.2f}x" if ref_np else "-"
            tr.write_line(f"{b.name:<50} {t * 1e6:>7.1f}us {med * 1e6:>7.1f}us {cv:>13} {npr:>12}")
