"""What the tests of the direct methods (test_dct, test_pca, test_pgm) share: a smooth texture
the 5-point gradient differentiates to ~1e-6, finite differences of a feature's error through
camera motions rendered exactly, and the closed loop from seeded small starts."""

from __future__ import annotations

import numpy as np

import photomoments as pm
from photomoments import sim

#: ViSP's example's 320x240, the default camera's field of view: four times cheaper loops.
HALF = pm.Camera(width=320, height=240, px=400.0, py=400.0, u0=160.0, v0=120.0)


def smooth_texture(n: int = 2000) -> np.ndarray:
    """A few low-frequency waves: a texture whose renders the 5-point gradient differentiates
    to ~1e-6 (the bundled one, magnified bilinearly, has kinks at every texel edge)."""
    yy, xx = np.mgrid[0:n, 0:n] / n
    tex = 0.5 + 0.2 * np.sin(2 * np.pi * (3 * xx + yy)) + 0.15 * np.cos(2 * np.pi * (2 * xx - 4 * yy) + 0.3)
    return (tex + 0.1 * np.sin(2 * np.pi * 7 * xx * yy)).astype(np.float32)


def fd_error(feature, scene, camera: pm.Camera, cMo: np.ndarray, h: float = 1e-4) -> float:
    """The largest, over the six columns, of |L − L_fd| / max |L_fd| of the column: L the
    feature's at the view, L_fd central differences of its error through camera motions of h
    (m, rad) rendered exactly."""
    m = feature.measure(scene.render(camera, cMo))
    L = feature.interaction(m, scene.plane(cMo))
    Lfd = np.empty_like(L)
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        plus = feature.measure(scene.render(camera, sim.move(cMo, e, 1.0)))
        minus = feature.measure(scene.render(camera, sim.move(cMo, -e, 1.0)))
        Lfd[:, j] = (feature.error(plus, m) - feature.error(minus, m)) / (2 * h)
    return float((np.abs(L - Lfd).max(axis=0) / np.abs(Lfd).max(axis=0)).max())


def small_starts(goal: np.ndarray, count: int = 10, seed: int = 1) -> list[np.ndarray]:
    """Seeded starts of up to 5 cm, 4 deg about x and y and 10 deg about z from `goal`."""
    rng = np.random.default_rng(seed)
    starts = []
    for _ in range(count):
        t, tilt, turn = rng.uniform(-0.05, 0.05, 3), rng.uniform(-4, 4, 2), rng.uniform(-10, 10)
        starts.append(np.linalg.inv(sim.pose(t, (tilt[0], tilt[1], turn))) @ goal)
    return starts


def final_errors(servo, scene, goal: np.ndarray, iterations: int = 150) -> tuple[float, float]:
    """The largest final translation (m) and rotation (deg) errors from `small_starts`."""
    errors = []
    for start in small_starts(goal):
        tr = sim.simulate(servo, scene, start, goal, iterations=iterations, dt=0.1, threshold=0.0, true_depth=False)
        errors.append((tr.final_translation_error, tr.final_rotation_error_deg))
    t_err, r_err = np.max(errors, axis=0)
    return float(t_err), float(r_err)
