"""The paper's 6-dof experiments with the shift points at other distances (docs/features.md,
"Why the default is auto"): every 6-dof run of IV-A, V-A, IV-B2 and V-E again with
`shift` = each argument ("paper", "auto" or a length d), the exact sensor.

    python tools/shift_sweep.py paper auto 0.3 1 3
"""

from __future__ import annotations

import dataclasses
import sys
import tempfile
import warnings

from photomoments.app.experiments import EXPERIMENTS, run_experiment


def main(shifts: list[str]) -> int:
    warnings.simplefilter("ignore")
    print(f"{'experiment':<10} {'run':<32} {'shift':>6} {'status':<11} {'iterations':>10} {'t (m)':>9} {'R (deg)':>9}")
    with tempfile.TemporaryDirectory() as out:
        for name in ("iv-a", "v-a", "iv-b2", "v-e"):
            setup = EXPERIMENTS[name]
            runs = tuple(
                dataclasses.replace(r, shift=d if d in ("paper", "auto") else float(d), label=f"{r.label}|{d}")
                for r in setup.runs
                if r.features.endswith("6")
                for d in shifts
            )
            EXPERIMENTS[name] = dataclasses.replace(setup, runs=runs)
            try:
                s = run_experiment(name, out, figures=False, sensor="exact")
            finally:
                EXPERIMENTS[name] = setup
            for r in s["runs"]:
                label, d = r["method"].split("|")
                print(
                    f"{name:<10} {label:<32} {d:>6} {r['status']:<11} {r['iterations']:>10} "
                    f"{r['final_translation_error_m']:9.2g} {r['final_rotation_error_deg']:9.2g}"
                )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:] or ["paper", "auto", "0.3", "1", "3"]))
