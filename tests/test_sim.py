"""The simulator: SE(3) motions, plane parameters, and the planar renderer (blur, mip-map)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.app import scenes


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


@pytest.mark.parametrize(
    "v", [[0.1, -0.2, 0.3, 0.4, -0.5, 0.6], [0.1, 0, 0, 0, 0, 0], [0, 0, 0, 1e-10, 0, 0], [0.2, 0.1, -0.3, 0, 0, 2.5]]
)
def test_exp_se3_is_the_matrix_exponential(v):
    # measured: at most 2.2e-16 (one ulp of the entries near 1)
    np.testing.assert_allclose(sim.exp_se3(v), series_exp(np.array(v, float)), rtol=0, atol=2e-15)


def test_move_and_pose_error_agree_on_a_turn():
    turned = sim.move(sim.pose((0, 0, 1)), [0, 0, 0, 0, 0, 0.1], 1.0)
    t, r = sim.pose_error(sim.pose((0, 0, 1)), turned)
    assert t == pytest.approx(0.0, abs=1e-15)  # a pure rotation about the camera centre
    assert r == pytest.approx(math.degrees(0.1), rel=0, abs=3e-13)  # measured 3.1e-14 deg


@pytest.mark.parametrize("deg", [1e-9, 1e-6, 0.1, 90.0, 179.9])
def test_pose_error_is_accurate_at_every_angle(deg):
    # atan2 of sine and cosine: acos alone would read 1e-9 degrees as 8.5e-7
    axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    turned = sim.move(sim.pose((0, 0, 1)), [0, 0, 0, *(math.radians(deg) * axis)], 1.0)
    assert sim.pose_error(sim.pose((0, 0, 1)), turned)[1] == pytest.approx(deg, rel=1e-12)  # measured 3e-16


def test_plane_parameters_match_back_projected_depth():
    scene = sim.PlanarScene(np.ones((10, 20)), 2.0)
    cMo = sim.pose((0.1, -0.05, 1.5), (12, -20, 30))
    A, B, C = scene.plane(cMo)
    R, t = cMo[:3, :3], cMo[:3, 3]
    for xo, yo in [(0.3, 0.2), (-0.5, 0.1), (0.0, -0.4)]:
        Xc = R @ [xo, yo, 0.0] + t
        x, y = Xc[0] / Xc[2], Xc[1] / Xc[2]
        assert 1 / Xc[2] == pytest.approx(A * x + B * y + C, rel=2e-15)  # measured 1.8e-16
    with pytest.raises(ValueError, match="behind"):
        scene.plane(sim.pose((0, 0, -1.0)))


def point_texture():
    tex = np.zeros((101, 101), np.float32)
    tex[50, 50] = 255.0
    return tex


def test_render_fronto_parallel_maps_texture_centre_to_principal_point():
    cam = pm.Camera.default()
    img = sim.PlanarScene(point_texture(), 0.101).render(cam, sim.pose((0, 0, 0.8)))  # 1 mm = 1 px at 0.8 m
    assert np.unravel_index(np.argmax(img), img.shape) == (240, 320)
    assert img.max() == 255.0
    # The rest is 0 but for cv2's rounding of the homography: measured 1.3e-11 on two neighbours.
    assert img.sum() - 255.0 < 1e-10


def test_render_blur_is_a_gaussian_of_the_image():
    # A bright point seen through blur = 2 px spreads into a Gaussian of that width.
    cam = pm.Camera.default()
    sharp = sim.PlanarScene(point_texture(), 0.101).render(cam, sim.pose((0, 0, 0.8)))
    blurred = sim.PlanarScene(point_texture(), 0.101, blur=2.0).render(cam, sim.pose((0, 0, 0.8)))
    assert blurred.sum() == pytest.approx(sharp.sum(), rel=1e-6)  # energy kept; measured 6.0e-8 (float32)
    cols = np.arange(640)[None, :]
    var = (blurred * ((cols - 320.0) ** 2)).sum() / blurred.sum()
    assert var == pytest.approx(4.0, rel=2e-3)  # measured 3.9986 (OpenCV truncates the kernel)
    assert np.array_equal(sim.PlanarScene(point_texture(), 0.101, blur=0.0).render(cam, sim.pose((0, 0, 0.8))), sharp)
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="blur"):
            sim.PlanarScene(point_texture(), 0.101, blur=bad)


@pytest.mark.parametrize(
    "kw,exc,match",
    [
        (dict(texture=np.ones((3, 3, 3)), width_m=1.0), ValueError, "2-D"),
        (dict(texture=np.ones((3, 3), bool), width_m=1.0), TypeError, "real numbers"),
        (dict(texture=np.full((3, 3), np.nan), width_m=1.0), ValueError, "finite"),
        (dict(texture=np.ones((3, 3)), width_m=0.0), ValueError, "width_m"),
        (dict(texture=np.ones((3, 3)), width_m="1"), TypeError, "width_m"),
    ],
)
def test_bad_scenes_are_refused(kw, exc, match):
    with pytest.raises(exc, match=match):
        sim.PlanarScene(**kw)


def test_antialiasing_is_off_when_magnified_and_bounded_when_far():
    cam = pm.Camera.default()
    tex = (np.random.default_rng(3).random((256, 256)) * 255).astype(np.float32)
    scene = sim.PlanarScene(tex, 0.256)  # 1 mm texture pixels: s = Z / 0.8 m
    near = sim.pose((0, 0, 0.5))  # magnified: bilinear sampling only, as without antialiasing
    assert np.array_equal(scene.render(cam, near), sim.PlanarScene(tex, 0.256, antialias=False).render(cam, near))
    far = sim.pose((0, 0, 0.8 * 50.0))  # beyond the coarsest level: still finite and bounded
    img = scene.render(cam, far)
    assert np.isfinite(img).all() and img.min() >= 0 and img.max() <= 255


def test_bundled_photograph_is_a_deterministic_grey_image():
    a, b = scenes.photograph(), scenes.photograph()
    assert a.shape == (600, 512) and a.dtype == np.float32 and np.array_equal(a, b)
    assert a.min() >= 0.0 and a.max() <= 1.0 and a.std() > 0.1  # a real, contrasted photograph


def test_scene_registry_is_the_one_source_of_widths():
    assert {k: v.width_m for k, v in scenes.SCENES.items()} == {
        "blocks": 3.0,
        "photo": 3.2,
        "texture": 3.2,
        "target": 0.8,
        "target-dark": 0.25,
        "table": 1.2,
        "klimt": 0.6,
    }
    assert scenes.SCENES["klimt"].height_m == 0.43  # ViSP's quad: the texture stretched to it
    assert scenes.scene("photo").width_m == 3.2 and scenes.scene("photo", width_m=1.6).width_m == 1.6
    with pytest.raises(ValueError, match="scene must be one of blocks"):
        scenes.scene("moon")


def test_a_plane_of_its_own_height_stretches_the_texture():
    tex = np.zeros((40, 80), np.float32)
    tex[:, 40:] = 1.0  # right half white
    cam = pm.Camera(200, 200, 400.0, 400.0, 99.5, 99.5)
    at = sim.pose((0, 0, 1.0))
    free = sim.PlanarScene(tex, 0.4)  # 0.4 x 0.2 m
    tall = sim.PlanarScene(tex, 0.4, height_m=0.4)  # 0.4 x 0.4 m
    assert free.height_m == pytest.approx(0.2) and tall.height_m == pytest.approx(0.4)
    rows_free = np.flatnonzero(free.render(cam, at)[:, 150] > 0.5)
    rows_tall = np.flatnonzero(tall.render(cam, at)[:, 150] > 0.5)
    # 0.2 m and 0.4 m tall at 1 m with px = 400: 80 and 160 image rows of white
    assert abs(len(rows_free) - 80) <= 2 and abs(len(rows_tall) - 160) <= 2
    with pytest.raises(ValueError, match="height_m"):
        sim.PlanarScene(tex, 0.4, height_m=-1.0)


@pytest.mark.parametrize("angle", [0.0, 1e-12, 1e-5, 0.3, 2.0, math.pi - 1e-3, math.pi - 1e-7, math.pi - 1e-9, math.pi])
def test_thetau_inverts_the_rotation_of_pose_thetau(angle):
    rng = np.random.default_rng(int(angle * 1e3))
    for _ in range(5):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        tu = angle * axis
        M = sim.pose_thetau((0.1, -0.2, 0.3), tu)
        assert np.allclose(M[:3, 3], (0.1, -0.2, 0.3)) and np.allclose(M[:3, :3] @ M[:3, :3].T, np.eye(3))
        got = sim.thetau(M[:3, :3])
        if angle == math.pi:  # θu and -θu are the same rotation
            got = got if got @ tu > 0 else -got
        # measured over 200 axes: 3.5e-13 at π - 1e-3, 1.7e-10 at π - 2e-6 (the antisymmetric
        # part's digits), 9e-15 from there to π (the axis from the symmetric part), 4e-16 below 2
        assert np.allclose(got, tu, rtol=0, atol=2e-12 if angle > 3 else 1e-15)


def test_the_arm_without_its_extra_says_how_to_install_it(monkeypatch, tmp_path, capsys):
    # The package imports and runs without roboticstoolbox; only the arm asks for it.
    import sys

    from photomoments.app import cli

    monkeypatch.setitem(sys.modules, "roboticstoolbox", None)  # import fails as if absent
    with pytest.raises(ImportError, match=r'pip install "photomoments\[robot\]"'):
        sim.viper850()
    assert cli.main(["experiment", "v-a", "--arm", "--iterations", "2", "--out", str(tmp_path)]) == 2
    assert 'pip install "photomoments[robot]"' in capsys.readouterr().err
