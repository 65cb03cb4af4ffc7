"""The rows of the ViSP time table that ViSP measures in C++ alone, measured in Rust alone: the
criterion benches of benches/kernel.rs (no Python call), one thread (RAYON_NUM_THREADS=1).

    python benches/visp/rust_times.py          # runs the two benches, prints their medians (µs)
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: table key -> criterion bench id (benches/kernel.rs)
BENCHES = {
    "L": "interaction_matrix/order3/uniform",
    "L_I": "luminance/interaction_of_image/640x480",
}


def rust_times(measurement_s: float = 3.0) -> dict[str, float] | None:
    """{table key: median µs} from `cargo bench`, or None without cargo (the table then has
    no Rust rows). The build is cargo's (a first run compiles the bench, a minute or two)."""
    if shutil.which("cargo") is None:
        return None
    pattern = "|".join(f"^{b}$" for b in BENCHES.values())
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    cmd = ["cargo", "bench", "-q", "--bench", "kernel", "--", pattern, "--warm-up-time", "1"]
    cmd += ["--measurement-time", str(measurement_s)]
    subprocess.run(cmd, cwd=ROOT, env=env, check=True, capture_output=True)
    out = {}
    for key, bench in BENCHES.items():
        est = ROOT / "target" / "criterion" / bench.replace("/", "_") / "new" / "estimates.json"
        out[key] = json.loads(est.read_text())["median"]["point_estimate"] / 1e3
    return out


if __name__ == "__main__":
    times = rust_times()
    if times is None:
        sys.exit("cargo not found")
    for k, v in times.items():
        print(f"{k}: {v:.3f} µs")
