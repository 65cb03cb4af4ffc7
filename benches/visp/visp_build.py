"""Building and running the ViSP side of benches/visp/peer.py: ViSP's availability (pkg-config,
a C++ compiler), the build of each C++ program (once per source, flags and compiler), its JSON
output, and the 8-bit PGM files both sides read."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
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


#: Where benches/visp/build_visp_current.sh installs ViSP's current source (outside the repo);
#: PHOTOMOMENTS_VISP_CURRENT overrides it.
CURRENT_PREFIX = Path(os.environ.get("PHOTOMOMENTS_VISP_CURRENT", "/work/visp-current"))


def current_pkgconfig() -> Path | None:
    """The visp.pc of the current-source build, or None."""
    for lib in ("lib", "lib64", "lib/x86_64-linux-gnu"):
        pc = CURRENT_PREFIX / lib / "pkgconfig" / "visp.pc"
        if pc.is_file():
            return pc
    return None


def current_missing_reason() -> str | None:
    """Why the programs cannot be built against ViSP's current source here (None if they can)."""
    if current_pkgconfig() is None:
        return (
            f"ViSP's current source is not built in {CURRENT_PREFIX} (no lib/pkgconfig/visp.pc): "
            "run benches/visp/build_visp_current.sh (10 minutes on 2 busy cores here), or set PHOTOMOMENTS_VISP_CURRENT"
        )
    if shutil.which("pkg-config") is None or compiler() is None:
        return "pkg-config and a C++ compiler are needed to build against ViSP's current source"
    return None


def current_flags() -> list[str]:
    """Compiler and linker flags for the current-source build, with its lib directory as rpath."""
    pc = current_pkgconfig()
    if pc is None:
        raise RuntimeError(current_missing_reason())
    env = dict(os.environ, PKG_CONFIG_PATH=str(pc.parent))
    out = subprocess.run(
        ["pkg-config", "--cflags", "--libs", "visp"], capture_output=True, text=True, check=True, env=env
    )
    return ["-std=c++17", *out.stdout.split(), f"-Wl,-rpath,{pc.parent.parent}"]


def build(name: str, *, current: bool = False) -> Path:
    """Build benches/visp/NAME.cpp with `g++ -O2 ... $(pkg-config --cflags --libs visp)`, once:
    the binary's name carries a hash of the source, the flags and the compiler. `current`:
    against the build of ViSP's current source (CURRENT_PREFIX), not the system's ViSP 3.5."""
    cxx = compiler()
    reason = current_missing_reason() if current else missing_reason()
    if cxx is None or reason:
        raise RuntimeError(reason or "no C++ compiler")
    src = HERE / f"{name}.cpp"
    flags = current_flags() if current else visp_flags()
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
