"""Peer benchmark against ViSP 3.5: the same images through ViSP and photomoments, one table.

    python benches/visp/peer.py                 # values and times, one table (docs/visp.md)
    python benches/visp/peer.py --quick         # fewer repetitions, for a smoke run
    python benches/visp/peer.py servo           # ViSP's photometric servoing example, measured

Values: moments to order 8 (vpMomentObject::fromImage, BLACK), L of every m_pq up to order 3
on a tilted plane (vpFeatureMomentBasic), L[x_n], L[y_n], L[a_n] (vpFeatureMomentCommon),
L_I (vpFeatureLuminance), a render (vpImageSimulator) and one luminance control step
(vpServo, current L), each with the largest relative difference. Times: the median of each
operation, ViSP's in C++ (visp_peer.cpp, std::chrono) and ours in Python (time.perf_counter),
in interleaved rounds, one thread everywhere.

The C++ programs (visp_peer.cpp, photometric_servo.cpp) are built with
`g++ -O2 SRC $(pkg-config --cflags --libs visp)` into benches/visp/build/ (ignored by git),
once per source and ViSP version. Without ViSP the script says how to install it and exits 2.
"""

# ruff: noqa: E402
from __future__ import annotations

import os

# One thread everywhere, before NumPy, OpenCV and the Rust core start their pools.
for _var in ("RAYON_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import datetime
import hashlib
import json
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
BUILD = HERE / "build"
KLIMT = Path("/usr/share/visp-images-data/ViSP-images/Klimt/Klimt.pgm")
INSTALL = "install it with: sudo apt-get update && sudo apt-get install -y libvisp-dev g++"
INSTALL_MORE = (
    "(Debian 12 has ViSP 3.5; the servo example also needs its images: sudo apt-get install -y visp-images-data.\n"
    "Elsewhere: https://visp.inria.fr/install/)"
)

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
# ViSP: availability and the build


def compiler() -> str | None:
    """The C++ compiler: $CXX if set, else g++."""
    cxx = os.environ.get("CXX", "g++")
    return shutil.which(cxx)


def missing_reason() -> str | None:
    """Why the ViSP programs cannot be built here, in one line (None if they can)."""
    if shutil.which("pkg-config") is None:
        return f"pkg-config is not installed, so ViSP (pkg-config name `visp`) cannot be found; {INSTALL}"
    if subprocess.run(["pkg-config", "--exists", "visp"], check=False).returncode != 0:
        return f"ViSP is not installed (pkg-config finds no `visp`); {INSTALL}"
    if compiler() is None:
        return "no C++ compiler (g++, or $CXX) to build the ViSP programs; install it with: sudo apt-get install -y g++"
    return None


def visp_version() -> str:
    return subprocess.run(
        ["pkg-config", "--modversion", "visp"], capture_output=True, text=True, check=True
    ).stdout.strip()


def visp_flags() -> list[str]:
    out = subprocess.run(["pkg-config", "--cflags", "--libs", "visp"], capture_output=True, text=True, check=True)
    return out.stdout.split()


def build(name: str) -> Path:
    """Build benches/visp/NAME.cpp with `g++ -O2 ... $(pkg-config --cflags --libs visp)`, once:
    the binary's name carries a hash of the source, the flags and the compiler."""
    cxx = compiler()
    if cxx is None or (reason := missing_reason()):
        raise RuntimeError(reason or "no C++ compiler")
    src = HERE / f"{name}.cpp"
    flags = visp_flags()
    version = subprocess.run([cxx, "--version"], capture_output=True, text=True, check=True).stdout
    key = hashlib.sha256(src.read_bytes() + " ".join(flags).encode() + version.encode()).hexdigest()[:12]
    exe = BUILD / f"{name}-{key}"
    if exe.exists():
        return exe
    BUILD.mkdir(exist_ok=True)
    tmp = exe.with_suffix(f".tmp{os.getpid()}")
    cmd = [cxx, "-O2", "-o", str(tmp), str(src), *flags]
    res = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"building {src.name} failed:\n{' '.join(cmd)}\n{res.stderr}")
    tmp.replace(exe)
    return exe


def run_json(cmd: list[str]) -> dict:
    """Run a ViSP program and parse the JSON object it prints last (ViSP prints notices, such
    as vpRobot's "Excess velocity", on stdout too)."""
    res = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({res.returncode}):\n{res.stderr}{res.stdout[-2000:]}")
    start = res.stdout.find("\n{")
    text = res.stdout if res.stdout.startswith("{") else res.stdout[start + 1 :]
    return json.loads(text)


# --------------------------------------------------------------------------------------------
# Files the C++ side reads


def write_pgm(path: Path, img: np.ndarray) -> None:
    a = np.ascontiguousarray(img, dtype=np.uint8)
    path.write_bytes(b"P5\n%d %d\n255\n" % (a.shape[1], a.shape[0]) + a.tobytes())


def read_pgm(path: Path) -> np.ndarray:
    data = path.read_bytes()
    fields: list[bytes] = []
    pos = 0
    while len(fields) < 4:  # magic, width, height, maxval; comments start with '#'
        while data[pos : pos + 1].isspace():
            pos += 1
        if data[pos : pos + 1] == b"#":
            pos = data.index(b"\n", pos)
            continue
        end = pos
        while not data[end : end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    if fields[0] != b"P5" or fields[3] != b"255":
        raise ValueError(f"{path}: not an 8-bit binary PGM")
    w, h = int(fields[1]), int(fields[2])
    return np.frombuffer(data, np.uint8, w * h, pos + 1).reshape(h, w).copy()


def numbers(values) -> str:
    return " ".join(repr(float(v)) for v in values)


# --------------------------------------------------------------------------------------------
# NumPy references for L_I


def luminance_reference(img: np.ndarray, camera, plane, border: int, stencil: str) -> np.ndarray:
    """L_I = -∇Iᵀ L_x, one row per interior pixel, row by row, with ViSP's 7-tap derivative
    filter or photomoments' 5-point one."""
    a = img.astype(np.float64)
    h, w = a.shape
    r, c = slice(border, h - border), slice(border, w - border)

    def d(k: int, axis: int) -> np.ndarray:  # I[· + k] - I[· - k] along the axis, at the interior
        plus = np.roll(a, -k, axis=axis)[r, c]
        minus = np.roll(a, k, axis=axis)[r, c]
        return plus - minus

    if stencil == "7-tap":  # vpImageFilter::derivativeFilterX/Y
        gx = (2047.0 * d(1, 1) + 913.0 * d(2, 1) + 112.0 * d(3, 1)) / 8418.0
        gy = (2047.0 * d(1, 0) + 913.0 * d(2, 0) + 112.0 * d(3, 0)) / 8418.0
    else:  # (I[-2] - 8 I[-1] + 8 I[+1] - I[+2]) / 12
        gx = (8.0 * d(1, 1) - d(2, 1)) / 12.0
        gy = (8.0 * d(1, 0) - d(2, 0)) / 12.0
    ix, iy = camera.px * gx, camera.py * gy
    u, v = np.meshgrid(np.arange(border, w - border), np.arange(border, h - border))
    x, y = (u - camera.u0) / camera.px, (v - camera.v0) / camera.py
    A, B, C = plane
    zi = A * x + B * y + C
    L = np.stack(
        [
            ix * zi,
            iy * zi,
            -(x * ix + y * iy) * zi,
            -x * y * ix - (1 + y * y) * iy,
            (1 + x * x) * ix + x * y * iy,
            -y * ix + x * iy,
        ],
        axis=-1,
    )
    return L.reshape(-1, 6)


# --------------------------------------------------------------------------------------------
# The comparison


def rel_by_group(ours: np.ndarray, theirs: np.ndarray, axis: int) -> float:
    """max |ours - theirs| / max |theirs| within each slice along `axis` (a row of L, a column
    of L_I), the largest over the slices."""
    num = np.abs(ours - theirs).max(axis=axis)
    den = np.abs(theirs).max(axis=axis)
    return float((num / den).max())


def median_time(fn: Callable[[], object], reps: int) -> tuple[float, float]:
    """(median, min) of `reps` timed calls in µs, after one untimed call."""
    fn()
    t = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return statistics.median(t) * 1e6, min(t) * 1e6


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


REPS = {"moments": 30, "L": 2000, "L_I": 20, "render": 20, "step": 20}
QUICK_REPS = {"moments": 3, "L": 20, "L_I": 3, "render": 3, "step": 3}

# The timed operations: (key, photomoments' callable, ViSP's JSON member, repetitions key).
TIMED = (
    ("moments", "moments", "moments", "moments"),
    ("L", "L", "basic", "L"),
    ("L_I", "L_I", "luminance", "L_I"),
    ("step", "step", "step", "step"),
    ("render", "render", "render_color", "render"),
    ("render_gray", "render_bilinear", "render_gray", "render"),
)


def compare(work: Path, *, rounds: int = 5, reps: dict[str, int] | None = None, timing: bool = True) -> dict:
    """Build, run both sides, compare. `rounds` interleaved timing rounds (ViSP's program,
    then ours); each side's time is the median over the rounds of each round's median."""
    import cv2

    cv2.setNumThreads(1)
    reps = reps or REPS
    exe = build("visp_peer")
    s = make_setup(work)
    ours = Ours(s)
    v = run_visp(exe, s, reps if timing else {k: 1 for k in reps})
    result: dict = {"values": compare_values(s, v, ours), "plane": list(s.plane)}
    if not timing:
        return result
    visp_t: dict[str, list[float]] = {k: [] for k, *_ in TIMED}
    ours_t: dict[str, list[float]] = {k: [] for k, *_ in TIMED}
    for r in range(rounds):
        if r > 0:
            v = run_visp(exe, s, reps)
        for key, _fn, member, _rep in TIMED:
            visp_t[key].append(v[member]["time"]["median_us"])
        for key, fn, _member, rep in TIMED:
            ours_t[key].append(median_time(getattr(ours, fn), reps[rep])[0])
    result["times_us"] = {
        k: {"visp": statistics.median(visp_t[k]), "ours": statistics.median(ours_t[k])} for k, *_ in TIMED
    }
    result["times_by_round_us"] = {"visp": visp_t, "ours": ours_t}
    result["reps"] = reps
    result["rounds"] = rounds
    return result


# --------------------------------------------------------------------------------------------
# Reporting


def machine() -> str:
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import photomoments as pm

    cxx = compiler()
    gxx = subprocess.run([cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0] if cxx else "?"
    return (
        f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}; ViSP {visp_version()} "
        f"(pkg-config), {gxx}; Python {platform.python_version()}, NumPy {np.__version__}, "
        f"photomoments {pm.__version__} (SIMD {pm.simd_level()}); one thread; "
        f"{datetime.date.today().isoformat()}"
    )


def fmt(x: float) -> str:
    return f"{x:.1e}"


def fmt_us(t: float) -> str:
    return f"{t / 1000:.2f} ms" if t >= 1000 else f"{t:.2f} µs"


def agreement(r: dict, model: str) -> str:
    n, off = r["interior_pixels"], r["pixels_off_model"]
    if off == 0:
        return f"ViSP = {model} at every one of {n} interior pixels"
    return f"ViSP = {model} at all but {off} of {n} interior pixels (there by {r['max_abs_minus_model']:.0f})"


def table(res: dict) -> str:
    v = res["values"]
    A, B, C = res["plane"]
    w, h = CAMERA[:2]
    sw, sh = STEP_CAMERA[:2]
    x = v["xn"]
    xv = x["L_xn_vx"]
    rc, rg = v["render_color"], v["render_gray"]
    lines = [
        "| values | photomoments | ViSP 3.5 | largest relative difference |",
        "|---|---|---|---|",
        f"| moments m_pq, p + q <= 8, {w}x{h} | `MomentEngine(cam, 8, UniformWeight()).moments(I) / 255` "
        f"| `vpMomentObject(8).fromImage(I, cam, BLACK)` | {fmt(v['moments']['rel_by_order'])} "
        f"(entry by entry: {fmt(v['moments']['rel_entry'])}) |",
        f"| L[m_pq], p + q <= 3, plane (A, B, C) = ({A:.3f}, {B:.3f}, {C:.3f}) "
        f"| `interaction_matrix(m, 3, plane, UniformWeight())` | `vpFeatureMomentBasic::update(A, B, C)` "
        f"| {fmt(v['L']['rel_row'])} |",
        f"| x_n, y_n, a_n and their L, same plane | `scara_features`, `feature_interaction` (chain rule) "
        f"| `vpFeatureMomentCommon` | s: {fmt(x['rel_s'])}; L: {fmt(x['rel_row_others'])} in 17 of 18 entries; "
        f"the vx entry of L[x_n]: {fmt(x['rel_row_all'])}, ours - ViSP = {xv['ours'] - xv['visp']:.6f} "
        f"= A·x_n/2 ({xv['A_xn_over_2']:.6f}) |",
        f"| L_I, {w}x{h}, border 10, Z = 1, raw | 5-point gradient | 7-tap filter | {fmt(v['L_I']['rel_raw'])} "
        f"(‖ΔL‖/‖L‖: {fmt(v['L_I']['rel_raw_frobenius'])}): the filters differ |",
        f"| L_I, the formula, each against NumPy with its own filter | 5-point: {fmt(v['L_I']['rel_ours_vs_numpy5'])} "
        f"| 7-tap: {fmt(v['L_I']['rel_visp_vs_numpy7'])} | |",
        f"| render, {w}x{h}, bilinear, ViSP COLORED (its default; the example's) "
        f"| `PlanarScene(..., antialias=False).render` (float64) | `vpImageSimulator` "
        f"| {agreement(rc, 'grey(round(ours))')}; max abs(ViSP - ours) {rc['max_abs_minus_ours']:.2f} |",
        f"| render, same, ViSP GRAY_SCALED | same | `vpImageSimulator(GRAY_SCALED)` "
        f"| {agreement(rg, 'floor(ours)')}; mean ViSP - ours {rg['mean_minus_ours']:+.3f} |",
        f"| one luminance step, {sw}x{sh}, λ = 30, current L: velocity | `Servo(..., interaction='current', mu=0)` "
        f"| `vpServo::computeControlLaw()` | {fmt(v['step']['rel'])} (‖Δv‖/‖v‖): the filters differ |",
        f"| the step, the law: -λ L⁺ (I - I*) in NumPy with each side's filter "
        f"| 5-point: {fmt(v['step']['rel_ours_vs_numpy5'])} | 7-tap: {fmt(v['step']['rel_visp_vs_numpy7'])} | |",
    ]
    if "times_us" in res:
        t = res["times_us"]
        names = {
            "moments": f"moments to order 8, {w}x{h} uint8",
            "L": "L of the 10 m_pq, p + q <= 3, from the moments",
            "L_I": f"L_I ({w}x{h}: N x 6) from the image",
            "step": f"one luminance step ({sw}x{sh}, current L)",
            "render": f"one render, {w}x{h}: ours exact (anti-aliased), ViSP COLORED",
            "render_gray": f"one render, {w}x{h}: ours antialias=False, ViSP GRAY_SCALED",
        }
        lines += [
            "",
            "| times (median, one thread) | photomoments | ViSP 3.5 | ViSP time / photomoments time |",
            "|---|---|---|---|",
        ]
        for k, name in names.items():
            lines.append(
                f"| {name} | {fmt_us(t[k]['ours'])} | {fmt_us(t[k]['visp'])} | {t[k]['visp'] / t[k]['ours']:.1f}x |"
            )
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# ViSP's photometric servoing example


def servo_example(texture: Path, steps: int) -> dict:
    exe = build("photometric_servo")
    runs = {}
    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "trace.csv"
        runs["example"] = run_json([str(exe), str(texture), str(steps)])
        runs["run_through"] = run_json([str(exe), str(texture), str(steps), "--run-through", "--trace", str(trace)])
        rows = np.loadtxt(trace, delimiter=",", ndmin=2)
    tail = rows[rows[:, 0] > steps - 50]
    runs["last_50"] = {
        "t_m": [float(tail[:, 3].min()), float(tail[:, 3].max())],
        "r_deg": [float(tail[:, 4].min()), float(tail[:, 4].max())],
    }
    runs["after_399"] = {"t_m": float(rows[398, 3]), "r_deg": float(rows[398, 4])} if len(rows) >= 399 else None
    return runs


def servo_table(res: dict) -> str:
    ex, rt = res["example"], res["run_through"]
    st, end, t = rt["stop_test"], rt["end"], rt["time_us"]
    last, a399 = res["last_50"], res["after_399"]
    n = end["steps"]
    lines = [
        "| ViSP's photometric servoing example (equivalent, no display) | ViSP 3.5 |",
        "|---|---|",
        f"| start | {rt['start']['t_m']:.3f} m, {rt['start']['r_deg']:.2f}° from the goal |",
        f"| stop test ‖e‖² <= 10⁴ first met at step | {st['step']} "
        f"(the example stops there: step {ex['end']['steps']}) |",
        f"| pose error there | {st['t_m']:.1e} m, {st['r_deg']:.1e}° |",
    ]
    if a399:
        lines.append(
            f"| after 399 steps (the example's `iter < 400` bound) | {a399['t_m']:.1e} m, {a399['r_deg']:.1e}° |"
        )
    lines += [
        f"| after {n} steps | {end['t_m']:.1e} m, {end['r_deg']:.1e}° (‖e‖² = {end['e2']:.0f}) |",
        f"| steps {n - 49} to {n}: range | {last['t_m'][0]:.1e} to {last['t_m'][1]:.1e} m, "
        f"{last['r_deg'][0]:.1e} to {last['r_deg'][1]:.1e}° |",
        f"| time per step, median (mean), one thread "
        f"| {t['step_median'] / 1000:.1f} ms ({t['step_mean'] / 1000:.1f} ms): "
        f"render {t['render_median'] / 1000:.1f}, `buildFrom` {t['feature_median'] / 1000:.2f}, "
        f"`computeControlLaw` {t['law_median'] / 1000:.1f} ms |",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("what", nargs="?", choices=("table", "servo"), default="table")
    ap.add_argument("--rounds", type=int, default=5, help="interleaved timing rounds (table)")
    ap.add_argument("--quick", action="store_true", help="few repetitions, one round (table)")
    ap.add_argument("--json", type=Path, help="also write the raw results here")
    ap.add_argument("--texture", type=Path, default=KLIMT, help="servo: the texture (default: %(default)s)")
    ap.add_argument("--steps", type=int, default=400, help="servo: steps at most (default: %(default)s)")
    args = ap.parse_args(argv)

    if reason := missing_reason():
        print(f"{reason}\n{INSTALL_MORE}", file=sys.stderr)
        return 2
    if args.what == "servo":
        if not args.texture.is_file():
            print(
                f"{args.texture} not found: sudo apt-get install visp-images-data (or --texture PATH)", file=sys.stderr
            )
            return 2
        res = servo_example(args.texture, args.steps)
        print(f"Machine: {machine()}\n")
        print(servo_table(res))
    else:
        with tempfile.TemporaryDirectory() as tmp:
            res = compare(Path(tmp), rounds=1 if args.quick else args.rounds, reps=QUICK_REPS if args.quick else REPS)
        print(f"Machine: {machine()}\n")
        print(table(res))
    if args.json:
        args.json.write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
