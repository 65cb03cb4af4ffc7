"""A camera written from scratch for tests/test_physics.py: SE(3), poses, plane parameters,
back-projection, an analytic texture on the object plane rendered by point sampling, and the
finite differences of moments through camera motions. Nothing here uses the library's
formulas (the library is called only for its moments and the matrix under test)."""

from __future__ import annotations

import math
import warnings

import numpy as np

import photomoments as pm

CAM = pm.Camera.default()
ORDER = 3  # rows checked: every moment with p + q <= 3
# Row check: max_j |L_analytic - L_fd| <= tol * max_j |L_fd|, row by row, with one tol per test
# (TOL_UWPM here, the others in WEIGHTED): about 5x the worst row error measured. The errors do
# not depend on the SIMD kernel (the same to 3 digits with the AVX-512, AVX2 and scalar ones).
TOL_UWPM = 5e-4  # eq. (23), PATCH at POSE_PATCH: measured 1.11e-4 (row m30)

# Finite-difference step (metres for vx, vy, vz; radians for wx, wy, wz). At Z ~ 1 m and
# px = 800, h = 1e-3 moves the image by ~0.8 px. Truncation error of the central difference is
# ~ (h / l)^2 / 6 relative, l >= 3 cm being the smallest texture scale (and the weight's
# fall-off is no steeper): ~1e-4, which is what the row checks measure (1.1e-4 to 2.2e-4) and
# what sets their tolerances (~5x that). Rounding: the moments are float64 sums of 3e5 terms,
# relative error ~1e-13, divided by 2h: ~1e-10. Measured: the worst row error falls exactly as
# h^2 (1.1 % at h = 1e-2, 0.011 % at 1e-3, 1e-4 % at 1e-4) down to h ~ 1e-6, where rounding and
# the Riemann sum take over; 1e-2 (8 px) would be far outside the tolerances.
H = 1e-3

COLUMNS = ("vx", "vy", "vz", "wx", "wy", "wz")
ROWS = pm.moment_indices(ORDER)


# --------------------------------------------------------------------------- geometry


def hat(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def exp_se3(xi):
    """SE(3) exponential of the twist xi = (v, w): Rodrigues for R, V for the translation."""
    xi = np.asarray(xi, dtype=np.float64)
    v, w = xi[:3], xi[3:]
    th = float(np.linalg.norm(w))
    W = hat(w)
    if th < 1e-8:  # series to second order: exact to ~th^3 ~ 1e-24
        a, b, c = 1.0 - th**2 / 6, 0.5 - th**2 / 24, 1.0 / 6 - th**2 / 120
    else:
        a, b, c = math.sin(th) / th, (1 - math.cos(th)) / th**2, (th - math.sin(th)) / th**3
    R = np.eye(3) + a * W + b * W @ W
    V = np.eye(3) + b * W + c * W @ W
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = V @ v
    return T


def rot(rx_deg, ry_deg, rz_deg):
    """R = Rx @ Ry @ Rz, angles in degrees."""
    rx, ry, rz = np.radians([rx_deg, ry_deg, rz_deg])
    Rx = np.array([[1, 0, 0], [0, math.cos(rx), -math.sin(rx)], [0, math.sin(rx), math.cos(rx)]])
    Ry = np.array([[math.cos(ry), 0, math.sin(ry)], [0, 1, 0], [-math.sin(ry), 0, math.cos(ry)]])
    Rz = np.array([[math.cos(rz), -math.sin(rz), 0], [math.sin(rz), math.cos(rz), 0], [0, 0, 1]])
    return Rx @ Ry @ Rz


def pose(rx_deg, ry_deg, rz_deg, t):
    M = np.eye(4)
    M[:3, :3] = rot(rx_deg, ry_deg, rz_deg)
    M[:3, 3] = t
    return M


def moved(cMo, xi, h):
    """Pose of the object in the camera frame after the camera moved with twist xi (camera
    frame) during h: c'Mo = c'Mc cMo = inv(expSE3(xi h)) cMo."""
    return np.linalg.inv(exp_se3(np.asarray(xi, dtype=np.float64) * h)) @ cMo


def plane_params(cMo):
    """(A, B, C) with 1/Z = A x + B y + C for the plane z_o = 0 of the object frame."""
    R, t = cMo[:3, :3], cMo[:3, 3]
    n = R[:, 2]
    d = float(n @ t)
    return n[0] / d, n[1] / d, n[2] / d


def back_project(cMo, x, y):
    """Depth Z and object-plane coordinates (X_o, Y_o) of the rays through (x, y)."""
    R, t = cMo[:3, :3], cMo[:3, 3]
    n = R[:, 2]
    # z_o = n . (s (x, y, 1) - t) = 0
    s = (n @ t) / (n[0] * x + n[1] * y + n[2])
    P = (s * x - t[0], s * y - t[1], s - t[2])
    Xo = R[0, 0] * P[0] + R[1, 0] * P[1] + R[2, 0] * P[2]
    Yo = R[0, 1] * P[0] + R[1, 1] * P[1] + R[2, 1] * P[2]
    return s, Xo, Yo


# --------------------------------------------------------------------------- scene


class Texture:
    """f(X, Y) = window(X, Y) * (c0 + Σ a_i exp(-|X - X_i|² / (2 s_i²))) on the object plane.

    window = exp(-((X² + Y²) / r²)²) when `window_radius` is given (a patch that fades to 0
    smoothly: a black surround), 1 otherwise (a texture covering the whole view).
    """

    def __init__(self, seed, n, half_x, half_y, sigma=(0.03, 0.10), c0=0.3, window_radius=None):
        rng = np.random.default_rng(seed)
        self.cx = rng.uniform(-half_x, half_x, n)
        self.cy = rng.uniform(-half_y, half_y, n)
        self.k = 1.0 / (2.0 * rng.uniform(*sigma, n) ** 2)
        self.amp = rng.uniform(0.2, 1.0, n)
        self.c0 = c0
        self.window_radius = window_radius

    def __call__(self, X, Y):
        f = np.full(X.shape, self.c0)
        for cx, cy, k, a in zip(self.cx, self.cy, self.k, self.amp, strict=True):
            f += a * np.exp(-k * ((X - cx) ** 2 + (Y - cy) ** 2))
        if self.window_radius is not None:
            f *= np.exp(-(((X * X + Y * Y) / self.window_radius**2) ** 2))
        return f


_GRID = CAM.grid()


def render(cMo, texture):
    Z, Xo, Yo = back_project(cMo, *_GRID)
    assert np.all(Z > 0), "the plane must be in front of the camera"
    return texture(Xo, Yo)


def render_stack(cMo, texture, h=H):
    """Image at cMo, then at +h e_j and -h e_j for j = 0..5: a (13, H, W) float64 stack."""
    imgs = [render(cMo, texture)]
    for j in range(6):
        e = np.zeros(6)
        e[j] = 1.0
        imgs.append(render(moved(cMo, e, +h), texture))
        imgs.append(render(moved(cMo, e, -h), texture))
    return np.stack(imgs)


def fd_interaction(engine, stack, h=H):
    """(m at the pose, L_fd of shape (len(ROWS), 6)) from a stack made by render_stack."""
    ms = engine.moments_batch(stack)
    L = np.empty((len(ROWS), 6))
    for j in range(6):
        d = (ms[1 + 2 * j] - ms[2 + 2 * j]) / (2 * h)
        L[:, j] = [d[p, q] for p, q in ROWS]
    return ms[0], L


def row_errors(La, Lfd):
    """Per row: max_j |La - Lfd| / max_j |Lfd|."""
    return np.max(np.abs(La - Lfd), axis=1) / np.max(np.abs(Lfd), axis=1)


def report(La, Lfd, title, tol):
    rel = row_errors(La, Lfd)
    lines = [f"{title}: worst row m{ROWS[int(np.argmax(rel))]} at {100 * rel.max():.3g} % (tol {100 * tol:g} %)"]
    for k in np.argsort(rel)[::-1][:3]:
        j = int(np.argmax(np.abs(La[k] - Lfd[k])))
        lines.append(
            f"  m{ROWS[k]}: rel {100 * rel[k]:.3g} %, worst column {COLUMNS[j]}: "
            f"analytic {La[k, j]:.6g} vs finite difference {Lfd[k, j]:.6g}\n"
            f"    analytic  {np.array2string(La[k], precision=5)}\n"
            f"    fin.diff. {np.array2string(Lfd[k], precision=5)}"
        )
    return "\n".join(lines)


# Poses: tilted planes at ~1 m (A and B clearly non-zero).
POSE_PATCH = pose(15.0, -18.0, 10.0, [0.02, -0.015, 1.0])
POSE_FULL = pose(-12.0, 16.0, 25.0, [-0.03, 0.02, 1.05])

# A textured patch fading to black inside the view (UWPM, information persistence).
PATCH = Texture(seed=1, n=30, half_x=0.14, half_y=0.14, sigma=(0.03, 0.08), c0=0.5, window_radius=0.12)
# A texture covering the whole view and beyond (content crosses the border).
FULL = Texture(seed=2, n=60, half_x=0.6, half_y=0.5, sigma=(0.03, 0.10), c0=0.3)


def engine_for(weight, order):
    """A MomentEngine that must not warn: the weights used with it vanish on the border
    (the uniform one is used on a black surround, which the warning cannot know about)."""
    if isinstance(weight, pm.UniformWeight):
        return pm.MomentEngine(CAM, order, weight, warn_border=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error", pm.BorderLeakWarning)
        return pm.MomentEngine(CAM, order, weight)


def analytic_and_fd(weight, stack, cMo, engine_order):
    engine = engine_for(weight, engine_order)
    m, Lfd = fd_interaction(engine, stack)
    La = pm.interaction_matrix(m, ORDER, plane_params(cMo), weight)
    assert La.shape == Lfd.shape == (len(ROWS), 6)
    return La, Lfd


def gradient_moment_row_matrix(cMo, texture, weight, delta=1e-5):
    """Eq. (15) before Green's theorem, straight from brightness constancy: at a fixed pixel
    dI/dt = -(I_x xdot + I_y ydot), xdot = L_x v, so
    L_pq = -Σ x^p y^q w (I_x L_x + I_y L_y) dA, with the image gradient of the analytic
    texture (central differences of the renderer over delta in normalized coordinates) and
    1/Z = A x + B y + C. No contour integral is dropped: it holds whatever w is on the border."""
    x, y = _GRID
    _, Xo, Yo = back_project(cMo, x, y)
    img = texture(Xo, Yo)
    Ix = (texture(*back_project(cMo, x + delta, y)[1:]) - texture(*back_project(cMo, x - delta, y)[1:])) / (2 * delta)
    Iy = (texture(*back_project(cMo, x, y + delta)[1:]) - texture(*back_project(cMo, x, y - delta)[1:])) / (2 * delta)
    A, B, C = plane_params(cMo)
    iz = A * x + B * y + C
    Lx = (-iz, 0.0, x * iz, x * y, -(1 + x * x), y)
    Ly = (0.0, -iz, y * iz, 1 + y * y, -x * y, -x)
    w = weight.weight_map(CAM)
    w = np.ones_like(x) if w is None else w
    L = np.empty((len(ROWS), 6))
    for k, (p, q) in enumerate(ROWS):
        xw = x**p * y**q * w * CAM.pixel_area
        for j in range(6):
            L[k, j] = -np.sum(xw * (Ix * Lx[j] + Iy * Ly[j]))
    return img, L


def check_dense_normal_equations(f, desired, current, where, tol=1e-13):
    """A dense feature's (H, g, ‖e‖) from normal_equations against L from f.interaction,
    multiplied in NumPy, with L at the "desired", "current" or "mean" (half of each) image,
    for the plane of POSE_FULL: relative `tol` on H and g, and on the norm."""
    pl = plane_params(POSE_FULL)
    terms = {"desired": [(1.0, desired, pl)], "current": [(1.0, current, pl)]}.get(
        where, [(0.5, current, pl), (0.5, desired, pl)]
    )
    Hm, g, norm = f.normal_equations(current, desired, terms)
    L = sum(c * f.interaction(m, p) for c, m, p in terms)
    e = f.error(current, desired)
    np.testing.assert_allclose(Hm, L.T @ L, rtol=0, atol=tol * np.abs(L.T @ L).max())
    np.testing.assert_allclose(g, L.T @ e, rtol=0, atol=tol * np.abs(L.T @ e).max())
    assert abs(norm / np.linalg.norm(e) - 1) <= tol


def dense_fd_column_errors(f, stack, h=H):
    """A dense feature's L at stack[0] (for the plane of POSE_FULL) against the central
    differences of its error through the stack made by render_stack: per velocity column,
    max_pixels |L - L_fd| / max_pixels |L_fd|."""
    desired = f.measure(stack[0])
    L = f.interaction(desired, plane_params(POSE_FULL))
    cols = []
    for j in range(6):
        up, down = f.measure(stack[1 + 2 * j], reference=desired), f.measure(stack[2 + 2 * j], reference=desired)
        cols.append((f.error(up, desired) - f.error(down, desired)) / (2 * h))
    Lfd = np.stack(cols, axis=1)
    return np.max(np.abs(L - Lfd), axis=0) / np.max(np.abs(Lfd), axis=0)
