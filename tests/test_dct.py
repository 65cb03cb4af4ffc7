"""DCT-VS (features/dct.py, rust/dct.rs): the coefficients and L_s against a NumPy
transcription of ViSP's vpLuminanceDCT, L_s against finite differences of the coefficients
through the exact renderer, bad options, and the closed loop."""

from __future__ import annotations

import numpy as np
import pytest

import photomoments as pm
from direct import fd_error, smooth_texture
from photomoments import sim

CAM = pm.Camera.default()


def dct_matrix(n: int) -> np.ndarray:
    """ViSP's vpLuminanceDCT::computeDCTMatrix: the orthonormal DCT-II."""
    i, j = np.mgrid[0:n, 0:n]
    d = np.sqrt(2.0 / n) * np.cos((2 * j + 1) * i * np.pi / (2.0 * n))
    d[0] = 1.0 / np.sqrt(n)
    return d


def zigzag(h: int, w: int, k: int) -> list[tuple[int, int]]:
    """JPEG's order: anti-diagonals, even ones bottom-left to top-right."""
    out = []
    for s in range(h + w - 1):
        rows = range(max(0, s - w + 1), min(s, h - 1) + 1)
        out += [(r, s - r) for r in (reversed(rows) if s % 2 == 0 else rows)]
    return out[:k]


@pytest.fixture(scope="module")
def view():
    scene = sim.PlanarScene(smooth_texture(), 1.6, antialias=False)
    cMo = sim.pose((0.02, -0.01, 1.0), (4.0, -3.0, 5.0))
    return scene, cMo, scene.render(CAM, cMo)


@pytest.mark.parametrize("stencil", ["5-point", "visp-7-tap"])
def test_coefficients_and_L_are_the_dct_of_the_image_and_of_L_I(view, stencil):
    scene, cMo, img = view
    f = pm.DCTFeature(CAM, components=40, stencil=stencil)
    b = f.border
    X = img[b:-b, b:-b]
    h, w = X.shape
    C = dct_matrix(h) @ X @ dct_matrix(w).T
    order = zigzag(h, w, 40)
    assert f.frequencies == tuple(order)
    m = f.measure(img)
    s_ref = np.array([C[r, c] for r, c in order])
    err_s = np.abs(m.s - s_ref).max() / np.abs(s_ref).max()
    assert err_s < 1e-14, err_s  # measured 1.0e-15
    plane = scene.plane(cMo)
    L_I = pm.LuminanceFeature(CAM, border=b, stencil=stencil).interaction(
        pm.LuminanceFeature(CAM, border=b, stencil=stencil).measure(img), plane
    )
    Dh, Dw = dct_matrix(h), dct_matrix(w)
    planes = [Dh @ L_I[:, d].reshape(h, w) @ Dw.T for d in range(6)]
    L_ref = np.array([[planes[d][r, c] for d in range(6)] for r, c in order])
    L = f.interaction(m, plane)
    err = (np.abs(L - L_ref).max(axis=0) / np.abs(L_ref).max(axis=0)).max()
    assert err < 1e-14, err  # measured 1.6e-15


def test_L_is_the_derivative_of_the_coefficients_through_the_renderer(view):
    # Central differences of s through camera motions of 1e-4 (m, rad) against L_s at the
    # view: measured, per column, at most 2.0e-6 of the column's largest entry (the rest is the
    # 5-point gradient's error on this smooth texture; 1e-5 steps give 7e-6, rounding).
    scene, cMo, _ = view
    worst = fd_error(pm.DCTFeature(CAM, components=32), scene, CAM, cMo)
    assert worst < 1e-5, worst


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(components=0), "components must be >= 1"),
        (dict(components=10**7), "components must be at most"),
        (dict(components=3.0), "components must be an integer"),
        (dict(border=1), "border must be >= 2"),
        (dict(border=1, stencil="visp-7-tap"), "border must be >= 3"),
        (dict(border=240), "leaves nothing"),
        (dict(stencil="sobel"), "stencil must be one of"),
        (dict(dof=5), "dof must be one of"),
        (dict(depth=0.0), "depth"),
    ],
)
def test_bad_options_are_named(kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        pm.DCTFeature(CAM, **kw)


def test_bad_images_and_options_by_name(view):
    _, _, img = view
    f = pm.DCTFeature(CAM)
    with pytest.raises(ValueError, match="shape"):
        f.measure(img[:-1])
    bad = img.copy()
    bad[100, 200] = np.nan
    with pytest.raises(ValueError, match=r"row 100, column 200"):
        f.measure(bad)
    with pytest.raises(TypeError, match="MappingMeasurement"):
        f.interaction(pm.LuminanceFeature(CAM).measure(img))
    with pytest.raises(ValueError, match="weight: options of the moment features, not of the dct feature"):
        pm.Servo.from_name("dct", CAM, img, weight=pm.UniformWeight())
    with pytest.raises(ValueError, match="components: an option of the dct feature"):
        pm.Servo.from_name("luminance", CAM, img, components=8)
    servo = pm.Servo(CAM, img, features="dct", components=8, depth=1.0)
    assert isinstance(servo.feature, pm.DCTFeature) and servo.feature.components == 8
    assert servo.step(img).status == "ok" and not servo.step(img).velocity.any()


def test_the_loop_reaches_the_pose_from_ten_seeded_starts():
    # Defaults chosen on the photograph (docs/methods.md: Gauss-Newton with L at the desired
    # image, k = 32: 12 of 12 starts there); here on the procedural texture, which they were not
    # chosen on: 10 starts of up to 5 cm, 4 deg about x and y, 10 deg about z. Measured: all 10
    # stop (‖e‖ < 1e-4) in 117-130 iterations, at most 2.0e-6 m and 6.7e-5 deg from the pose.
    from photomoments.app import scenes

    scene = scenes.scene("texture")
    goal = sim.pose((0, 0, 1.8))
    servo = pm.Servo.from_name("dct", CAM, scene.render(CAM, goal), depth=1.8)
    rng = np.random.default_rng(1)
    reached = 0
    for _ in range(10):
        t, tilt, turn = rng.uniform(-0.05, 0.05, 3), rng.uniform(-4, 4, 2), rng.uniform(-10, 10)
        start = np.linalg.inv(sim.pose(t, (tilt[0], tilt[1], turn))) @ goal
        tr = sim.simulate(servo, scene, start, goal, iterations=200, dt=0.1, threshold=1e-4, true_depth=False)
        reached += tr.converged and tr.final_translation_error < 1e-5 and tr.final_rotation_error_deg < 5e-4
    assert reached == 10
