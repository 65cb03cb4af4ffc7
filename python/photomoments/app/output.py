"""What the application writes, shared by the experiments and the study: the SSD criterion,
JSON numbers, an output folder checked writable, and files written atomically."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure


def ssd(image: np.ndarray, desired: np.ndarray) -> float:
    """Σ (I - I*)² / N_pix on the 0-255 scale (images in [0, 1])."""
    d = (np.asarray(image, np.float64) - np.asarray(desired, np.float64)) * 255.0
    return float(np.mean(d * d))


def number(v: float) -> float | None:
    """A float for JSON: None for NaN or infinity."""
    v = float(v)
    return v if math.isfinite(v) else None


def output_dir(out: Path | str) -> Path:
    """`out`, created and checked writable (an OSError that names it otherwise)."""
    path = Path(out)
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise OSError(f"cannot write to the output folder {path}: {e.strerror or e}") from None
    return path


def atomic_write_text(path: Path, text: str) -> None:
    """Write `text` to `path` through a temporary file and a rename: a kill at any moment
    leaves the old file or the new one."""
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def save_png(fig: Figure, path: Path) -> str:
    """Write the figure as a PNG atomically: a temporary file beside it, then a rename, so that
    a kill leaves the old figure or the new one, never half of one."""
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)
    return str(path)
