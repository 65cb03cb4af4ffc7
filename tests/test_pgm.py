"""PGM-VS (features/pgm.py, rust/pgm.rs): the mixture and L_G against an OpenCV separable
filter and the paper's formula, L_G against finite differences of G through the exact
renderer, bad options, and the closed loop."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

import photomoments as pm
from direct import HALF, fd_error, final_errors, smooth_texture
from photomoments import sim
from photomoments.features import PGMFeature

CAM = pm.Camera.default()


def mixture(img: np.ndarray, spread: float, half: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """G, ∂G/∂u, ∂G/∂v by OpenCV's separable filter, zeros outside (an independent reference)."""
    d = np.arange(-half, half + 1.0)
    g = np.exp(-(d**2) / (2 * spread**2))
    dg = d / spread**2 * g
    f = lambda kx, ky: cv2.sepFilter2D(img, cv2.CV_64F, kx, ky, borderType=cv2.BORDER_CONSTANT)  # noqa: E731
    return f(g, g), f(dg, g), f(g, dg)


def paper_L(G_u: np.ndarray, G_v: np.ndarray, plane, b: int) -> np.ndarray:
    """The paper's L_G = −∇Gᵀ L_x at each grid point, as eq. (11) of the moments paper."""
    ys, xs = np.mgrid[b : CAM.height - b, b : CAM.width - b]
    x, y = (xs - CAM.u0) / CAM.px, (ys - CAM.v0) / CAM.py
    iz = plane[0] * x + plane[1] * y + plane[2]
    gx, gy = CAM.px * G_u[b:-b, b:-b], CAM.py * G_v[b:-b, b:-b]
    rows = [gx * iz, gy * iz, -(x * gx + y * gy) * iz, -gx * x * y - (1 + y * y) * gy, (1 + x * x) * gx + gy * x * y]
    return np.stack([*rows, gy * x - gx * y], axis=-1).reshape(-1, 6)


@pytest.fixture(scope="module")
def view():
    scene = sim.PlanarScene(smooth_texture(), 1.6, antialias=False)
    cMo = sim.pose((0.02, -0.01, 1.0), (4.0, -3.0, 5.0))
    return scene, cMo, scene.render(CAM, cMo)


@pytest.mark.parametrize("spread", [1.0, 4.0, 2.7])
def test_G_and_L_are_the_filtered_image_and_the_papers_formula(view, spread):
    scene, cMo, img = view
    f = PGMFeature(CAM, spread=spread)
    assert f.window == int(3 * spread + 0.5) and f.border == f.window
    G, Gu, Gv = mixture(img, spread, f.window)
    m = f.measure(img)
    assert np.abs(m.s - G).max() / G.max() < 1e-14  # measured 7.5e-16
    plane = scene.plane(cMo)
    L, L_ref = f.interaction(m, plane), paper_L(Gu, Gv, plane, f.border)
    err = (np.abs(L - L_ref).max(axis=0) / np.abs(L_ref).max(axis=0)).max()
    assert err < 1e-13, err  # measured 2e-15


def test_L_against_finite_differences_of_G_through_the_renderer(view):
    # The paper's L_G takes the image motion at the grid point and needs the Gaussian's whole
    # tail (integration by parts); libPeR's window of 3 λ_g cuts it. Measured, per column, the
    # largest difference to central differences of G (motions of 1e-4) over the column's
    # largest entry: 1.85e-2 at λ_g = 4 with that window (the cut tail: with a 6 λ_g window,
    # 4.4e-5 for vx, vy and 2.2e-3 for vz, the motion's variation over the Gaussian).
    scene, cMo, _ = view
    worst = fd_error(PGMFeature(CAM, spread=4.0), scene, CAM, cMo)
    assert worst < 0.025, worst


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(spread=0.0), "spread must be > 0"),
        (dict(spread=float("nan")), "spread"),
        (dict(spread=1e5), "far wider than"),
        (dict(border=-1), "border must be >= 0"),
        (dict(border=240), "leaves nothing"),
        (dict(dof=5), "dof must be one of"),
        (dict(depth=-1.0), "depth"),
    ],
)
def test_bad_options_are_named(kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        PGMFeature(CAM, **kw)


def test_bad_images_and_the_named_factory(view):
    _, _, img = view
    f = PGMFeature(CAM)
    with pytest.raises(ValueError, match="shape"):
        f.measure(img[:-1])
    bad = img.copy()
    bad[3, 200] = np.nan  # in the border: it still enters a Gaussian
    with pytest.raises(ValueError, match=r"row 3, column 200"):
        f.measure(bad)
    with pytest.raises(TypeError, match="PGMMeasurement"):
        f.interaction(pm.LuminanceFeature(CAM).measure(img))
    message = "stencil: an option of the luminance, dct and mi features, not of the pgm feature"
    with pytest.raises(ValueError, match=message):
        pm.Servo.from_name("pgm", CAM, img, stencil="5-point")
    with pytest.raises(ValueError, match="spread: an option of the pgm feature, not of the dct feature"):
        pm.Servo.from_name("dct", CAM, img, spread=2.0)
    servo = pm.Servo(CAM, img, features="pgm", spread=2.0, border=8, depth=1.0)
    assert repr(servo.feature) == "PGMFeature(spread=2, border=8, dof=6, depth=1)"
    step = servo.step(img)
    assert step.status == "ok" and not step.velocity.any()


def test_the_loop_reaches_the_pose_from_ten_seeded_starts():
    # The default spread (4 px, Gauss-Newton, L at the desired image) was chosen on the
    # photograph at 640x480 (docs/methods.md: 11 of 12 for 4, 6 and 8 px; 8 of 12 for 2, 5 of
    # 12 for 1); here on the procedural texture, at 320x240 (the same field of view): 10 starts
    # of up to 5 cm, 4 deg about x and y, 10 deg about z. Measured: all 10 within 1.8e-7 m
    # and 5.8e-6 deg of the pose after 150 iterations (λ = 1, dt = 0.1: e shrinks 0.9x a step).
    from photomoments.app import scenes

    scene = scenes.scene("texture")
    goal = sim.pose((0, 0, 1.8))
    servo = pm.Servo(HALF, scene.render(HALF, goal), features="pgm", depth=1.8)
    t_err, r_err = final_errors(servo, scene, goal)
    assert t_err < 1e-6 and r_err < 5e-5, (t_err, r_err)
