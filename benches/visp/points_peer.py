"""Point sets beside ViSP 3.5: the same points as a DISCRETE vpMomentObject (visp_points.cpp)
and through photomoments (MomentEngine.moments_of_points, interaction_of_points,
PointMomentFeatures), every value and interaction matrix row with its largest relative
difference. tests/test_visp.py checks them; docs/visp.md has the table.

    python benches/visp/points_peer.py     # prints the differences as JSON
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from visp_build import build, missing_reason, numbers, run_json

# Nine points of an asymmetric planar object (metres, object frame), seen from a pose tilted
# about both axes, so that A, B and C of the plane are all nonzero; the desired pose faces
# the object at Z* = 0.8 m. The third-order moments are far from zero (α is well defined).
OBJECT = [(-0.1, -0.08), (0.12, -0.05), (0.07, 0.1), (-0.06, 0.09), (0.02, 0.0),
          (0.15, 0.12), (-0.13, 0.02), (0.05, -0.11), (0.0, 0.05)]  # fmt: skip
POSE_T, POSE_R_DEG = (0.03, -0.02, 0.9), (12.0, -9.0, 20.0)
DESIRED_T, Z_STAR = (0.0, 0.0, 0.8), 0.8


def project(t, r_deg) -> tuple[np.ndarray, tuple[float, float, float]]:
    """The object's points in normalized coordinates (N, 2) at pose (t, r_deg), and its plane."""
    from photomoments import sim

    cMo = sim.pose(t, r_deg)
    R, tr = cMo[:3, :3], cMo[:3, 3]
    P = np.array([R @ (x, y, 0.0) + tr for x, y in OBJECT])
    n = R[:, 2]
    d = float(n @ tr)
    return P[:, :2] / P[:, 2:], (n[0] / d, n[1] / d, n[2] / d)


def rel_rows(ours: np.ndarray, theirs: np.ndarray) -> float:
    """max over rows of max |ours - theirs| / max |theirs| in the row."""
    ours, theirs = np.atleast_2d(ours), np.atleast_2d(theirs)
    return float((np.abs(ours - theirs).max(axis=1) / np.abs(theirs).max(axis=1)).max())


def centred_rows(xy: np.ndarray, plane: tuple[float, float, float], Lm: np.ndarray) -> np.ndarray:
    """L[μ_pq], p + q <= 3, of unit-mass points: Σ_k (p dx^(p-1) dy^q (L_x,k - L_xg) + q dx^p
    dy^(q-1) (L_y,k - L_yg)), dx = x - x_g, from the points' own L_x, L_y (a NumPy
    transcription) and L_xg, L_yg of photomoments' L[m00], L[m10], L[m01]."""
    import photomoments as pm

    x, y = xy[:, 0], xy[:, 1]
    m00, xg, yg = len(x), x.mean(), y.mean()
    Lxg, Lyg = (Lm[1] - xg * Lm[0]) / m00, (Lm[2] - yg * Lm[0]) / m00
    zi = plane[0] * x + plane[1] * y + plane[2]
    Lx = np.stack([-zi, 0 * x, x * zi, x * y, -(1 + x * x), y], axis=1)
    Ly = np.stack([0 * x, -zi, y * zi, 1 + y * y, -x * y, -x], axis=1)
    dx, dy = x - xg, y - yg
    rows = []
    for p, q in pm.moment_indices(3):
        r = np.zeros(6)
        if p:
            r += (p * dx ** (p - 1) * dy**q) @ (Lx - Lxg)
        if q:
            r += (q * dx**p * dy ** (q - 1)) @ (Ly - Lyg)
        rows.append(r)
    return np.array(rows)


def compare_points(work: Path) -> dict:
    """Run ViSP's side and ours on the same points; the differences by item."""
    import photomoments as pm

    xy, plane = project(POSE_T, POSE_R_DEG)
    xy_star, _ = project(DESIRED_T, (0.0, 0.0, 0.0))
    job = work / "points_job.txt"
    job.write_text(
        f"plane {numbers(plane)}\nzstar {Z_STAR!r}\ncurrent {numbers(xy.ravel())}\ndesired {numbers(xy_star.ravel())}\n"
    )
    exe = build("visp_points")
    v = run_json([str(exe), str(job)])
    # Issue 18's example: (1, 1) and (2, 2) at Z = 1, ViSP's L[y_g].
    job.write_text("plane 0 0 1\nzstar 1\ncurrent 1 1 2 2\ndesired 1 1 2 2.5\n")
    example = run_json([str(exe), str(job)])
    cam = pm.Camera.default()
    out: dict = {"plane": list(plane), "points": len(xy), "example_L_yg": example["yg"]["L"]}

    m = pm.MomentEngine(cam, 6).moments_of_points(xy)
    mv = np.array(v["m"])
    out["moments_rel_entry"] = float(
        max(abs(m[p, q] - mv[p, q]) / abs(mv[p, q]) for p in range(7) for q in range(7 - p))
    )

    assert [(r["p"], r["q"]) for r in v["basic"]] == pm.moment_indices(3)
    Lm = pm.MomentEngine(cam, 3).interaction_of_points(xy, plane)
    Lm_v = np.array([r["L"] for r in v["basic"]])
    out["basic_rel_row"] = rel_rows(Lm[1:], Lm_v[1:])
    # L[m00] of points: 0 on both sides (ViSP's delta = 0 for DISCRETE objects)
    out["basic_m00_row_max"] = float(max(np.abs(Lm[0]).max(), np.abs(Lm_v[0]).max()))
    Lmu, Lmu_v = centred_rows(xy, plane, Lm), np.array([r["L"] for r in v["centered"]])
    # μ00, μ10, μ01 are constants (N, 0, 0): rows of zeros on both sides, left out of the ratio.
    out["centred_rel_row"] = rel_rows(Lmu[3:], Lmu_v[3:])
    out["centred_low_rows_max"] = float(max(np.abs(Lmu[:3]).max(), np.abs(Lmu_v[:3]).max()))

    m00, xg, yg = m[0, 0], m[1, 0] / m[0, 0], m[0, 1] / m[0, 0]
    out["xg"] = {"rel_s": float(abs(xg - v["xg"]["s"]) / abs(v["xg"]["s"])),
                 "rel_row": rel_rows((Lm[1] - xg * Lm[0]) / m00, np.array(v["xg"]["L"]))}  # fmt: skip
    out["yg"] = {"rel_s": float(abs(yg - v["yg"]["s"]) / abs(v["yg"]["s"])),
                 "rel_row": rel_rows((Lm[2] - yg * Lm[0]) / m00, np.array(v["yg"]["L"]))}  # fmt: skip
    area = m[2, 0] - m[1, 0] ** 2 / m00 + m[0, 2] - m[0, 1] ** 2 / m00
    out["area"] = {"rel_s": float(abs(area - v["area"]["s"]) / abs(v["area"]["s"])),
                   "rel_row": rel_rows(Lmu[3] + Lmu[5], np.array(v["area"]["L"]))}  # fmt: skip

    f = pm.PointMomentFeatures(cam, dof=4, depth=Z_STAR, units="normalized")
    cur = f.measure(xy, reference=f.measure(xy_star))
    L = f.interaction(cur, plane)
    for i, name in enumerate(("xn", "yn", "an", "alpha")):
        ds = cur.s[i] - v[name]["s"]
        if name == "alpha":  # ViSP picks α over a full turn with its μ3 reference; ours is modulo π
            ds = pm.features.wrap_alpha(ds)
        Lv = np.array(v[name]["L"])
        out[name] = {
            "rel_s": float(abs(ds) / abs(v[name]["s"])),
            "rel_row": rel_rows(L[i], Lv),
            "ours": L[i].tolist(),
            "visp": Lv.tolist(),
        }
    return out


def main() -> int:
    if reason := missing_reason():
        print(reason, file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        print(json.dumps(compare_points(Path(tmp)), indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
