"""The planar simulator and the servo object (first part of the servo layer)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.control import Servo


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pm.BorderLeakWarning)
        yield


def series_exp(v):
    """exp of the 4x4 twist matrix by its power series."""
    T = np.zeros((4, 4))
    T[:3, :3] = sim.skew(v[3:])
    T[:3, 3] = v[:3]
    out, term = np.eye(4), np.eye(4)
    for k in range(1, 30):
        term = term @ T / k
        out = out + term
    return out


@pytest.mark.parametrize("v", [[0.1, -0.2, 0.3, 0.4, -0.5, 0.6], [0.1, 0, 0, 0, 0, 0], [0, 0, 0, 1e-10, 0, 0], [0.2, 0.1, -0.3, 0, 0, 2.5]])
def test_exp_se3_is_the_matrix_exponential(v):
    np.testing.assert_allclose(sim.exp_se3(v), series_exp(np.array(v, float)), atol=1e-12)


def test_plane_parameters_match_back_projected_depth():
    scene = sim.PlanarScene(np.ones((10, 20)), 2.0)
    cMo = sim.pose((0.1, -0.05, 1.5), (12, -20, 30))
    A, B, C = scene.plane(cMo)
    R, t = cMo[:3, :3], cMo[:3, 3]
    for xo, yo in [(0.3, 0.2), (-0.5, 0.1), (0.0, -0.4)]:
        Xc = R @ [xo, yo, 0.0] + t
        x, y = Xc[0] / Xc[2], Xc[1] / Xc[2]
        assert 1 / Xc[2] == pytest.approx(A * x + B * y + C, rel=1e-12)
    with pytest.raises(ValueError, match="behind"):
        scene.plane(sim.pose((0, 0, -1.0)))


def test_render_fronto_parallel_maps_texture_centre_to_principal_point():
    cam = pm.Camera.default()
    tex = np.zeros((101, 101), np.float32)
    tex[50, 50] = 255.0
    scene = sim.PlanarScene(tex, 0.101)  # 1 mm texture pixels
    img = scene.render(cam, sim.pose((0, 0, 0.8)))  # 1 mm = 1 image pixel at Z = 0.8
    r, c = np.unravel_index(np.argmax(img), img.shape)
    assert (r, c) == (240, 320)
    assert sim.pose_error(sim.pose((0, 0, 1)), sim.move(sim.pose((0, 0, 1)), [0, 0, 0, 0, 0, 0.1], 1.0))[1] == pytest.approx(math.degrees(0.1))



def test_render_blur_is_a_gaussian_of_the_image():
    # A bright point seen through blur = 2 px spreads into a Gaussian of that width.
    cam = pm.Camera.default()
    tex = np.zeros((101, 101), np.float32)
    tex[50, 50] = 255.0
    sharp = sim.PlanarScene(tex, 0.101).render(cam, sim.pose((0, 0, 0.8)))
    blurred = sim.PlanarScene(tex, 0.101, blur=2.0).render(cam, sim.pose((0, 0, 0.8)))
    assert blurred.sum() == pytest.approx(sharp.sum(), rel=1e-5)  # energy kept (far from the edge)
    rows, cols = np.mgrid[0:480, 0:640]
    var = (blurred * ((cols - 320.0) ** 2)).sum() / blurred.sum()
    assert var == pytest.approx(4.0, rel=0.02)
    assert np.array_equal(sim.PlanarScene(tex, 0.101, blur=0.0).render(cam, sim.pose((0, 0, 0.8))), sharp)
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="blur"):
            sim.PlanarScene(tex, 0.101, blur=bad)



def _alpha_rate(scene, cam):
    """dα/dθ of the UWPM orientation (eq. 33) for turns of the plane about the optical axis."""
    des = scene.render(cam, sim.pose((0, 0, 1.8)))
    servo = Servo(cam, des, features="uwpm4", depth=1.8, interaction="desired")
    return [servo.step(scene.render(cam, sim.pose((0, 0, 1.8), (0, 0, th)))).error[3] / math.radians(th)
            for th in (0.1, -0.1, 1.0)]


def test_antialiased_render_turns_the_image_rigidly():
    # A photograph minified 1.44x (0.8 m plane at 1.8 m): bilinear sampling alone aliases, and
    # α moves between -0.06 and 2.9 times as fast as the plane turns; mip-mapped, near 1.
    from photomoments import scenes

    cam = pm.Camera.default()
    photo = np.pad(scenes.photograph(), 8)  # a black margin: the target stays inside the view
    aliased = sim.PlanarScene(photo, 0.8 * photo.shape[1] / 512, antialias=False)
    clean = sim.PlanarScene(photo, 0.8 * photo.shape[1] / 512)
    assert clean.texels_per_pixel(cam, sim.pose((0, 0, 1.8))) == pytest.approx(1.8 / 800 / (0.8 / 512), rel=1e-9)
    assert max(abs(r - 1) for r in _alpha_rate(aliased, cam)) > 0.3
    assert max(abs(r - 1) for r in _alpha_rate(clean, cam)) < 0.08


def test_antialiasing_is_continuous_and_off_when_magnified():
    cam = pm.Camera.default()
    tex = (np.random.default_rng(3).random((256, 256)) * 255).astype(np.float32)
    scene = sim.PlanarScene(tex, 0.256)  # 1 mm texture pixels: s = Z / 0.8 m
    z = 0.8 * 2 ** 0.25  # s crosses from level 0 + 1 to level 1 + 2 here
    below = scene.render(cam, sim.pose((0, 0, z * (1 - 1e-7))))
    above = scene.render(cam, sim.pose((0, 0, z * (1 + 1e-7))))
    assert np.abs(above - below).max() < 1e-2  # 0-255 scale: no jump between levels
    near = sim.pose((0, 0, 0.5))  # magnified: bilinear sampling only, as without antialiasing
    assert np.array_equal(scene.render(cam, near), sim.PlanarScene(tex, 0.256, antialias=False).render(cam, near))
    far = sim.pose((0, 0, 0.8 * 50.0))  # beyond the coarsest level: still finite and bounded
    img = scene.render(cam, far)
    assert np.isfinite(img).all() and img.max() <= 255

def test_bundled_photograph_is_a_deterministic_grey_image():
    from photomoments import scenes

    a, b = scenes.photograph(), scenes.photograph()
    assert a.shape == (600, 512) and a.dtype == np.float32 and np.array_equal(a, b)
    assert 0.0 <= a.min() and a.max() <= 1.0 and a.std() > 0.1  # a real, contrasted photograph

def full_texture_scene():
    return sim.PlanarScene(pm.bundled_image(), 1.6)


def test_wpm4_converges_from_25_degrees_and_10_cm():
    cam = pm.Camera.default()
    scene = full_texture_scene()
    cdMo = sim.pose((0, 0, 1.0))
    start = sim.move(cdMo, [0.1, 0, 0, 0, 0, math.radians(25)], 1.0)
    servo = Servo(cam, scene.render(cam, cdMo), features="wpm4", depth=1.0, interaction="current", gain=1.0)
    tr = sim.simulate(servo, scene, start, cdMo, iterations=300, dt=0.1)
    assert tr.converged, (tr.statuses[-1], tr.error_norms[-1])
    assert tr.final_translation_error < 1e-3 and tr.final_rotation_error_deg < 0.1
    big = tr.error_norms[tr.error_norms > 1e-7]  # above the noise of the renderer's interpolation
    rate = np.diff(np.log(big))
    assert np.all(rate < 0), "the error decreases monotonically"
    assert np.median(rate) == pytest.approx(math.log(1 - 0.1), abs=0.01), "exponentially, at 1 - λ dt per step"


def test_bad_images_give_status_or_value_error():
    cam = pm.Camera.default()
    scene = full_texture_scene()
    desired = scene.render(cam, sim.pose((0, 0, 1.0)))
    servo = Servo(cam, desired, features="wpm6", depth=1.0)
    step = servo.step(np.zeros(cam.shape, np.float32))
    assert step.status == "lost" and np.all(step.velocity == 0) and np.all(np.isfinite(step.velocity))
    with pytest.raises(ValueError, match="shape"):
        servo.step(np.zeros((10, 10)))
    bad = desired.copy()
    bad[3, 4] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        servo.step(bad)
    ok = servo.step(desired)
    assert ok.status == "ok" and ok.error_norm < 1e-12 and np.all(np.isfinite(ok.velocity))
    near = scene.render(cam, sim.pose((0.01, 0, 1.0)))
    singular = Servo(cam, desired, features="wpm6", depth=1.0, interaction="desired")
    singular.L_star[:, 3] = singular.L_star[:, 4]  # two equal columns: L̂ has rank 5
    st = singular.step(near)
    assert st.status == "singular" and np.all(st.velocity == 0)
    broken = Servo(cam, desired, features="wpm4", depth=1.0, interaction="desired")
    broken.L_star[0, 0] = np.nan
    st = broken.step(near)
    assert st.status == "non-finite" and np.all(st.velocity == 0)
    with pytest.raises(ValueError, match="unknown features"):
        Servo(cam, desired, features="sift")
    with pytest.raises(ValueError, match="unknown interaction"):
        Servo(cam, desired, interaction="best")
    for bad in [(1.0, 1.0, 5.0), (1.0, 2.0, 5.0), (1.0, 0.5), (1.0, 0.5, float("nan")), "fast"]:
        with pytest.raises(ValueError, match="adaptive_gain"):
            Servo(cam, desired, adaptive_gain=bad)
    assert Servo(cam, desired, adaptive_gain=(4.0, 0.4, 30.0)).step(desired).status == "ok"
    with pytest.raises(ValueError, match="nothing in view"):
        Servo(cam, np.zeros(cam.shape), features="uwpm4")


def numpy_luminance_rows(img, cam, plane, border):
    """Eq. (11) transcribed: L_I rows for the interior pixels, 5-point gradients."""
    I = img.astype(np.float64)
    du = (I[:, :-4] - 8 * I[:, 1:-3] + 8 * I[:, 3:-1] - I[:, 4:]) / 12  # at columns 2..w-3
    dv = (I[:-4, :] - 8 * I[1:-3, :] + 8 * I[3:-1, :] - I[4:, :]) / 12
    b = border
    ix = cam.px * du[b:-b, b - 2 : cam.width - b - 2]
    iy = cam.py * dv[b - 2 : cam.height - b - 2, b:-b]
    x, y = cam.grid()
    x, y = x[b:-b, b:-b], y[b:-b, b:-b]
    A, B, C = plane
    iz = A * x + B * y + C
    cols = [ix * iz, iy * iz, -(x * ix + y * iy) * iz, -x * y * ix - (1 + y**2) * iy, (1 + x**2) * ix + x * y * iy, -y * ix + x * iy]
    return np.stack([c.ravel() for c in cols], axis=1)


def test_luminance_interaction_and_projection_match_numpy():
    cam = pm.Camera(96, 72, 120.0, 118.0, 47.3, 36.1)
    rng = np.random.default_rng(4)
    d = (rng.random(cam.shape) * 255).astype(np.float32)
    plane = (0.1, -0.05, 0.8)
    lum = pm._core.Luminance(cam.width, cam.height, cam.px, cam.py, cam.u0, cam.v0, d, plane, 5)
    L = numpy_luminance_rows(d, cam, plane, 5)
    np.testing.assert_allclose(lum.interaction(), L, rtol=1e-12, atol=1e-9 * np.abs(L).max())
    np.testing.assert_allclose(lum.hessian(), L.T @ L, rtol=1e-10)
    cur = (rng.random(cam.shape) * 255).astype(np.uint8)
    e = (cur.astype(np.float64) - d.astype(np.float64))[5:-5, 5:-5].ravel()
    g, ssd = lum.project(cur)
    np.testing.assert_allclose(g, L.T @ e, rtol=1e-10, atol=1e-10 * np.abs(L.T @ e).max())
    assert ssd == pytest.approx(e @ e, rel=1e-12)
    np.testing.assert_allclose(lum.project(cur[:, ::-1].copy()[:, ::-1])[0], g, rtol=1e-12)  # strided view


def test_luminance_converges_from_a_small_displacement():
    cam = pm.Camera.default()
    scene = full_texture_scene()
    cdMo = sim.pose((0, 0, 1.0))
    start = sim.pose((0.03, -0.02, 0.04), (1.0, -1.5, 3.0)) @ cdMo
    for mu in (0.0, 0.01):  # Gauss-Newton, Levenberg-Marquardt
        servo = Servo(cam, scene.render(cam, cdMo), features="luminance", depth=1.0, gain=1.0, mu=mu)
        tr = sim.simulate(servo, scene, start, cdMo, iterations=300, dt=0.5, threshold=1e-3)
        assert tr.final_translation_error < 1e-4 and tr.final_rotation_error_deg < 0.01, (mu, tr.final_translation_error)
        assert tr.error_norms[-1] < 1e-2 * tr.error_norms[0]


def test_luminance_bad_input():
    cam = pm.Camera.default()
    scene = full_texture_scene()
    desired = scene.render(cam, sim.pose((0, 0, 1.0)))
    with pytest.raises(ValueError, match="texture"):
        Servo(cam, np.full(cam.shape, 100, np.uint8), features="luminance")
    servo = Servo(cam, desired, features="luminance")
    bad = desired.copy()
    bad[100, 200] = np.inf
    with pytest.raises(ValueError, match="NaN or infinite"):
        servo.step(bad)
    with pytest.raises(ValueError, match="shape"):
        servo.step(desired[:, :10])
    with pytest.raises(ValueError, match="desired"):
        Servo(cam, desired, features="luminance", interaction="current")
    with pytest.raises(ValueError, match="weight"):
        Servo(cam, desired, features="luminance", weight=pm.UniformWeight())
    with pytest.raises(ValueError, match="mu"):
        Servo(cam, desired, features="luminance", mu=-1.0)
    with pytest.raises(ValueError, match="border"):
        Servo(cam, desired, features="luminance", border=300)
    step = servo.step(np.zeros(cam.shape, np.uint8))
    assert step.status == "ok" and np.all(np.isfinite(step.velocity))


def black_surround_scene():
    from photomoments.scenes import target_on_black

    return sim.PlanarScene(target_on_black() * 255.0, 0.5)


@pytest.mark.parametrize("features", ["wpm6", "wpm4", "uwpm6", "uwpm4"])
def test_feature_interaction_matches_finite_differences_through_the_simulator(features):
    """L_s = (∂s/∂m) L_m against central differences of s over small camera motions, in the
    cv2 homography simulator: within 3 % of each row's largest entry."""
    from photomoments.features import feature_interaction

    cam = pm.Camera.default()
    if features.startswith("wpm"):
        scene, weight = full_texture_scene(), pm.RadialWeight(a=2500.0)  # vanishes on the border
        cMo = sim.pose((0.02, -0.01, 1.0), (5, -4, 10))
    else:
        scene, weight = black_surround_scene(), pm.UniformWeight()
        cMo = sim.pose((0.01, 0.015, 1.0), (8, -6, 15))
    servo = Servo(cam, scene.render(cam, cMo), features=features, weight=weight, depth=1.0)
    img = scene.render(cam, cMo)
    if features.startswith("uwpm"):
        assert max(img[0].max(), img[-1].max(), img[:, 0].max(), img[:, -1].max()) == 0, "target inside the view"
    m = servo.engine.moments(img)
    f = servo._features(m, servo.m00_star, servo.depth)
    L = feature_interaction(f, m, scene.plane(cMo), weight)
    h = 1e-3
    fd = np.empty_like(L)
    for j in range(6):
        v = np.zeros(6)
        v[j] = 1.0
        sp = servo._features(servo.engine.moments(scene.render(cam, sim.move(cMo, v, h))), servo.m00_star, 1.0).s
        sm = servo._features(servo.engine.moments(scene.render(cam, sim.move(cMo, v, -h))), servo.m00_star, 1.0).s
        d = sp - sm
        d[-1] = (d[-1] + math.pi / 2) % math.pi - math.pi / 2  # α differences modulo π
        fd[:, j] = d / (2 * h)
    err = np.abs(L - fd).max(axis=1) / np.abs(fd).max(axis=1)
    assert err.max() < 0.03, f"{features}: worst row {f.names[int(err.argmax())]} {err.max():.3%}\n{L}\n{fd}"


def iv_a_scene():
    """The bundled target on a black surround (intensities in [0, 1]), 0.8 m wide."""
    from photomoments.scenes import target_on_black

    return sim.PlanarScene(target_on_black(), 0.8)


def test_uwpm6_converges_from_the_papers_iv_a_displacement():
    """Section IV-A: UWPM, 6 dof, L̂ = L_s(s(t), Z(t)), λ = 1, from a displacement of
    |t| = (1, 1, 1) m and R = (25°, 10°, 55°) to a fronto-parallel goal at 1.5 m. The paper
    gives no signs; t = (-1, 1, -1) keeps the target inside the view all along (as IV-A needs)."""
    cam = pm.Camera.default()
    scene = iv_a_scene()
    cdMo = sim.pose((0, 0, 1.5))
    cdMc = sim.pose((-1.0, 1.0, -1.0), (25, 10, 55))  # the start camera in the desired frame
    start = np.linalg.inv(cdMc) @ cdMo
    servo = Servo(cam, scene.render(cam, cdMo), features="uwpm6", depth=1.5, interaction="current", gain=1.0)
    tr = sim.simulate(servo, scene, start, cdMo, iterations=400, dt=0.1)
    assert tr.converged, (tr.statuses[-1], tr.error_norms[-1])
    assert tr.final_translation_error < 1e-3 and tr.final_rotation_error_deg < 0.1
    for pose in tr.poses[::10]:  # information persistence: the target never touches the border
        img = scene.render(cam, pose)
        assert max(img[0].max(), img[-1].max(), img[:, 0].max(), img[:, -1].max()) == 0
    rate = np.diff(np.log(tr.error_norms[tr.error_norms > 1e-7]))
    assert np.all(rate < 0) and np.median(rate) == pytest.approx(math.log(0.9), abs=0.01)
