"""The values of benches/visp/peer.py: the set-up both sides get (images, camera, plane), the
NumPy reference for L_I, ViSP's job and photomoments' side of every row, and their comparison."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from luminance_reference import luminance_reference
from visp_build import numbers, read_pgm, run_json, write_pgm

# The set-up of the table: the project's default camera, the bundled texture on a 0.6 m plane
# (ViSP's example plane width), seen tilted so that A, B and C of the plane are all nonzero.
CAMERA = (640, 480, 800.0, 800.0, 320.0, 240.0)
PLANE_WIDTH = 0.6
POSE_T = (0.02, -0.015, 1.05)
POSE_R_DEG = (8.0, -12.0, 10.0)
DESIRED_T = (0.0, 0.0, 1.0)
# One luminance step: ViSP's example camera, λ = 30, Z = 1, current L.
STEP_CAMERA = (320, 240, 870.0, 870.0, 160.0, 120.0)
STEP_POSE_T = (0.01, -0.01, 1.02)
STEP_POSE_R_DEG = (1.0, -1.0, 2.0)
LAMBDA = 30.0
BORDER = 10  # vpFeatureLuminance's border


# --------------------------------------------------------------------------------------------
# The comparison


def rel_by_group(ours: np.ndarray, theirs: np.ndarray, axis: int) -> float:
    """max |ours - theirs| / max |theirs| within each slice along `axis` (a row of L, a column
    of L_I), the largest over the slices."""
    num = np.abs(ours - theirs).max(axis=axis)
    den = np.abs(theirs).max(axis=axis)
    return float((num / den).max())


@dataclass
class Setup:
    """The images and objects both sides get."""

    work: Path
    camera: object
    step_camera: object
    image: np.ndarray  # uint8, the tilted view (640x480)
    desired: np.ndarray  # uint8, the fronto-parallel view at 1 m
    plane: tuple[float, float, float]
    cMo: np.ndarray
    texture: np.ndarray
    step_current: np.ndarray  # uint8, 320x240
    step_desired: np.ndarray
    corners: list[float] = field(default_factory=list)


def make_setup(work: Path, texture: np.ndarray | None = None) -> Setup:
    import photomoments as pm
    from photomoments import sim

    tex = pm.bundled_image() if texture is None else texture
    cam = pm.Camera(*CAMERA)
    step_cam = pm.Camera(*STEP_CAMERA)
    scene = sim.PlanarScene(tex, PLANE_WIDTH)
    cMo = sim.pose(POSE_T, POSE_R_DEG)
    image = np.clip(np.round(scene.render(cam, cMo)), 0, 255).astype(np.uint8)
    desired = np.clip(np.round(scene.render(cam, sim.pose(DESIRED_T))), 0, 255).astype(np.uint8)
    step_current = np.clip(np.round(scene.render(step_cam, sim.pose(STEP_POSE_T, STEP_POSE_R_DEG))), 0, 255)
    step_desired = np.clip(np.round(scene.render(step_cam, sim.pose(DESIRED_T))), 0, 255)
    # vpImageSimulator maps texel centres 0 and W-1 to the quad's corners: put the corners on
    # the first and last texel centres of our plane, so that both sample the same texels.
    h, w = tex.shape
    hx, hy = scene.pixel_m * (w - 1) / 2, scene.pixel_m * (h - 1) / 2
    corners = [-hx, -hy, hx, -hy, hx, hy, -hx, hy]
    s = Setup(
        work, cam, step_cam, image, desired, scene.plane(cMo), cMo, np.asarray(tex, np.uint8),
        step_current.astype(np.uint8), step_desired.astype(np.uint8), corners,
    )  # fmt: skip
    write_pgm(work / "image.pgm", s.image)
    write_pgm(work / "desired.pgm", s.desired)
    write_pgm(work / "texture.pgm", s.texture)
    write_pgm(work / "step_current.pgm", s.step_current)
    write_pgm(work / "step_desired.pgm", s.step_desired)
    return s


def visp_job(s: Setup, reps: dict[str, int]) -> list[str]:
    w = s.work
    A, B, C = s.plane
    return [
        f"camera {' '.join(str(v) for v in CAMERA)}",
        f"reps {reps['moments']}",
        f"moments {w / 'image.pgm'} 8",
        f"reps {reps['L']}",
        f"basic {w / 'image.pgm'} 3 {numbers(s.plane)}",
        f"xn {w / 'image.pgm'} {w / 'desired.pgm'} 1.0 {A!r} {B!r} {C!r}",
        f"reps {reps['L_I']}",
        f"luminance {w / 'image.pgm'} 1.0 {w / 'LI_visp.bin'}",
        f"reps {reps['render']}",
        *(
            f"render {w / 'texture.pgm'} {w / f'render_{mode}.pgm'} {mode} {numbers(s.corners)} "
            f"{numbers(s.cMo[:3, :4].ravel())}"
            for mode in ("color", "gray")
        ),
        f"camera {' '.join(str(v) for v in STEP_CAMERA)}",
        f"reps {reps['step']}",
        f"step {w / 'step_current.pgm'} {w / 'step_desired.pgm'} 1.0 {LAMBDA!r}",
    ]


def run_visp(exe: Path, s: Setup, reps: dict[str, int]) -> dict:
    job = s.work / "job.txt"
    job.write_text("\n".join(visp_job(s, reps)) + "\n")
    return run_json([str(exe), str(job)])


class Ours:
    """photomoments' side of every row, with callables to time."""

    def __init__(self, s: Setup) -> None:
        import photomoments as pm
        from photomoments import sim

        self.s = s
        w = pm.UniformWeight()
        self.weight = w
        import warnings

        warnings.simplefilter("ignore", pm.BorderLeakWarning)  # UWPM on purpose: ViSP has no weight
        self.engine8 = pm.MomentEngine(s.camera, 8, w)
        self.engine4 = pm.MomentEngine(s.camera, 4, w)
        self.m4 = self.engine4.moments(s.image)
        self.lum = pm.LuminanceFeature(s.camera, border=BORDER, depth=1.0)
        self.scene_exact = sim.PlanarScene(s.texture, PLANE_WIDTH)
        self.scene_bilinear = sim.PlanarScene(s.texture, PLANE_WIDTH, antialias=False)
        step_feature = pm.LuminanceFeature(s.step_camera, border=BORDER, depth=1.0)
        self.servo = pm.Servo(step_feature, s.step_desired, interaction="current", gain=LAMBDA, mu=0.0)

    def moments(self) -> np.ndarray:
        return self.engine8.moments(self.s.image)

    def L(self) -> np.ndarray:
        import photomoments as pm

        return pm.interaction_matrix(self.m4, 3, self.s.plane, self.weight)

    def L_I(self) -> np.ndarray:
        return self.lum.interaction(self.lum.measure(self.s.image), (0.0, 0.0, 1.0))

    def render(self) -> np.ndarray:
        return self.scene_exact.render(self.s.camera, self.s.cMo)

    def render_bilinear(self) -> np.ndarray:
        return self.scene_bilinear.render(self.s.camera, self.s.cMo)

    def step(self):
        return self.servo.step(self.s.step_current)

    def xn(self) -> tuple[np.ndarray, np.ndarray]:
        import photomoments as pm

        m00_star = float(self.engine4.moments(self.s.desired)[0, 0])
        f = pm.scara_features(self.m4, m00_star, 1.0)
        return f.s[:3], pm.feature_interaction(f, self.m4, self.s.plane, self.weight)[:3]


def compare_values(s: Setup, v: dict, ours: Ours) -> dict:
    """Every value row: the measured differences."""
    import photomoments as pm

    out: dict = {}
    # Moments: ViSP divides intensities by 255.
    mv = np.array(v["moments"]["m"])
    mo = ours.moments() / 255.0
    by_order = []
    for n in range(9):
        idx = [(p, n - p) for p in range(n + 1)]
        d = max(abs(mo[i] - mv[i]) for i in idx)
        by_order.append(d / max(abs(mv[i]) for i in idx))
    entry = max(abs(mo[p, q] - mv[p, q]) / abs(mv[p, q]) for p in range(9) for q in range(9 - p) if mv[p, q] != 0)
    out["moments"] = {"rel_by_order": max(by_order), "rel_entry": entry}

    # L of m_pq, p + q <= 3, on the tilted plane (both from moments scaled alike).
    Lv = np.array([r["L"] for r in v["basic"]["rows"]])
    assert [(r["p"], r["q"]) for r in v["basic"]["rows"]] == pm.moment_indices(3)
    Lo = ours.L() / 255.0
    out["L"] = {"rel_row": rel_by_group(Lo, Lv, axis=1), "plane": s.plane}

    # x_n, y_n, a_n and their L (scale-free).
    sv, Lxv = np.array(v["xn"]["s"]), np.array(v["xn"]["L"])
    so, Lxo = ours.xn()
    diff = np.abs(Lxo - Lxv) / np.abs(Lxv).max(axis=1, keepdims=True)
    A = s.plane[0]
    others = diff.copy()
    others[0, 0] = 0.0  # the vx entry of L[x_n], where ViSP drops a term (below)
    out["xn"] = {
        "rel_s": float(np.max(np.abs(so - sv) / np.abs(sv))),
        "rel_row_all": float(diff.max()),
        "worst_entry": [int(i) for i in np.unravel_index(np.argmax(diff), diff.shape)],
        "rel_row_others": float(others.max()),
        "L_xn_vx": {"ours": float(Lxo[0, 0]), "visp": float(Lxv[0, 0]), "A_xn_over_2": A * float(so[0]) / 2},
        # |(ours - ViSP) - A x_n / 2| / |A x_n / 2|: how exactly the gap is ViSP's extra term
        "gap_vs_A_xn_over_2": abs((Lxo[0, 0] - Lxv[0, 0]) - A * so[0] / 2) / abs(A * so[0] / 2),
    }

    # L_I: ours (5-point) and ViSP's (7-tap), and each against a NumPy L_I with its own filter.
    LIv = np.fromfile(s.work / "LI_visp.bin", np.float64).reshape(-1, 6)
    LIo = ours.L_I()
    ref7 = luminance_reference(s.image, s.camera, (0.0, 0.0, 1.0), BORDER, "7-tap")
    ref5 = luminance_reference(s.image, s.camera, (0.0, 0.0, 1.0), BORDER, "5-point")
    out["L_I"] = {
        "rows": LIv.shape[0],
        "rel_raw": rel_by_group(LIo, LIv, axis=0),
        "rel_raw_frobenius": float(np.linalg.norm(LIo - LIv) / np.linalg.norm(LIv)),
        "rel_visp_vs_numpy7": rel_by_group(LIv, ref7, axis=0),
        "rel_ours_vs_numpy5": rel_by_group(LIo, ref5, axis=0),
    }

    # Render, against our float64 bilinear render (no anti-aliasing here). ViSP's GRAY_SCALED
    # mode samples in 16-bit fixed point and truncates: floor(ours). Its default, COLORED (the
    # photometric example's), samples RGBa in float64, rounds each channel, and converts to grey
    # as (unsigned char)(0.2126 R + 0.7152 G + 0.0722 B), which loses 1 on 62 of the 256 levels.
    ro = ours.render_bilinear()
    grey = np.array([int(0.2126 * g + 0.7152 * g + 0.0722 * g) for g in range(256)])
    models = {"color": grey[np.floor(ro + 0.5).astype(int)], "gray": np.floor(ro + 1e-9)}
    for mode, model in models.items():
        rv = read_pgm(s.work / f"render_{mode}.pgm").astype(np.float64)
        inside = (rv > 0) & (ro > 0)
        for _ in range(2):  # two pixels in from the quad's edge, where the two differ by design
            inside[1:-1, 1:-1] &= inside[:-2, 1:-1] & inside[2:, 1:-1] & inside[1:-1, :-2] & inside[1:-1, 2:]
        d = (rv - model)[inside]
        out[f"render_{mode}"] = {
            "interior_pixels": int(inside.sum()),
            "frac_equal_model": float((d == 0).mean()),
            "pixels_off_model": int((d != 0).sum()),
            "max_abs_minus_model": float(np.abs(d).max()),
            "max_abs_minus_ours": float(np.abs(rv - ro)[inside].max()),
            "mean_minus_ours": float((rv - ro)[inside].mean()),
        }
    out["grey_levels_lost"] = int((grey != np.arange(256)).sum())

    # One luminance step: the velocities differ by the gradient filter.
    # Each side against v = -λ L⁺ (I - I*) in NumPy with its own filter (the law agrees).
    vv = np.array(v["step"]["v"])
    vo = ours.step().velocity
    b = BORDER
    e = (s.step_current.astype(np.float64) - s.step_desired)[b:-b, b:-b].ravel()
    law = {
        f: -LAMBDA * (np.linalg.pinv(luminance_reference(s.step_current, s.step_camera, (0.0, 0.0, 1.0), b, f)) @ e)
        for f in ("7-tap", "5-point")
    }

    def rel(a: np.ndarray, ref: np.ndarray) -> float:
        return float(np.linalg.norm(a - ref) / np.linalg.norm(ref))

    out["step"] = {
        "rel": rel(vo, vv),
        "rel_visp_vs_numpy7": rel(vv, law["7-tap"]),
        "rel_ours_vs_numpy5": rel(vo, law["5-point"]),
        "ours": vo.tolist(),
        "visp": vv.tolist(),
    }
    return out
