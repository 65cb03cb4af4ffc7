"""The exact renderer (rust/render.rs): its conventions against a NumPy float64 reference,
determinism, continuity in the pose down to 1e-9 m, and bad input."""

from __future__ import annotations

import math
import multiprocessing as mp
import os

import numpy as np
import pytest

import photomoments as pm
from photomoments import _core, sim
from photomoments.app import scenes

CAM = pm.Camera.default()


def reference_bilinear(texture, G, width, height, background):
    """The header of rust/render.rs in NumPy: pixel (u, v) centred at integers, texel (i, j)
    at integers, (S, T, Q) = G (u, v, 1), s = S/Q, t = T/Q, bilinear weights, background
    outside the texture and where Q <= 0."""
    u, v = np.meshgrid(np.arange(width, dtype=float), np.arange(height, dtype=float))
    S = G[0, 0] * u + G[0, 1] * v + G[0, 2]
    T = G[1, 0] * u + G[1, 1] * v + G[1, 2]
    Q = G[2, 0] * u + G[2, 1] * v + G[2, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        s, t = S / Q, T / Q
    i, j = np.floor(s), np.floor(t)
    a, b = s - i, t - j
    h, w = texture.shape

    def tex(ii, jj):
        ok = (ii >= 0) & (ii < w) & (jj >= 0) & (jj < h) & (Q > 0)
        out = np.full(ii.shape, float(background))
        out[ok] = texture[jj[ok].astype(int), ii[ok].astype(int)]
        return out

    img = (1 - b) * ((1 - a) * tex(i, j) + a * tex(i + 1, j)) + b * ((1 - a) * tex(i, j + 1) + a * tex(i + 1, j + 1))
    return np.where(Q > 0, img, background)


# Views: fronto-parallel, tilted, past the texture's edge (the background shows), and tilted
# by 70 degrees with the horizon in view. Anti-aliasing off: level 0 everywhere.
POSES = [
    sim.pose((0.0, 0.0, 1.0)),
    sim.pose((0.02, -0.03, 1.1), (8, -12, 25)),
    sim.pose((0.6, 0.3, 0.9), (0, 0, -40)),
    sim.pose((0.0, 0.1, 0.5), (70, 0, 0)),
]


@pytest.mark.parametrize("k", range(len(POSES)))
def test_the_renderer_is_the_documented_bilinear_sampling(k):
    texture = (np.random.default_rng(2).random((90, 120)) * 255).astype(np.float32)
    scene = sim.PlanarScene(texture, 1.2, background=17.0, antialias=False)
    img = scene.render(CAM, POSES[k])
    G = np.linalg.inv(scene.homography(CAM, POSES[k]))
    ref = reference_bilinear(texture.astype(np.float64), G, CAM.width, CAM.height, 17.0)
    assert img.dtype == np.float64
    # measured: at most 1.1e-11 on the 0-255 scale, 4e-14 of it (s = (G00 u + (G01 v + G02)) / Q
    # in the renderer, ((G00 u + G01 v) + G02) / Q here: an ulp of s times texel gradients of 255)
    np.testing.assert_allclose(img, ref, rtol=0, atol=5e-11)
    assert (img == 17.0).any() == (k > 0)  # the background shows in all but the first view


def test_the_same_pose_renders_bit_identically_twice_and_in_a_batch():
    scene = scenes.scene("photo")
    poses = [sim.pose((0.01 * k, -0.02, 1.8 + 0.3 * k), (3, -2, 10 * k)) for k in range(6)]  # magnified to minified
    single = [scene.render(CAM, p) for p in poses]
    again = [scene.render(CAM, p) for p in poses]
    batch = scene.render_batch(CAM, poses)
    for a, b, c in zip(single, again, batch, strict=True):
        assert np.array_equal(a, b) and np.array_equal(a, c)
    assert np.array_equal(scene.render(CAM, poses[2], dtype=np.float32), single[2].astype(np.float32))


def test_the_level_blend_is_continuous_in_the_pose():
    # 1 mm texels: a pixel spans Z / 0.8 m texels, so at Z = 0.8 * 2^(1/4) the filter passes a
    # quarter-octave level. The image changes in proportion to the step, down to 1e-11 (the
    # OpenCV renderer's change stops shrinking at 1.5e-5, its float32 resolution).
    tex = (np.random.default_rng(3).random((256, 256)) * 255).astype(np.float32)
    scene = sim.PlanarScene(tex, 0.256)
    z = 0.8 * 2**0.25

    def change(h):
        return np.abs(
            scene.render(CAM, sim.pose((0, 0, z * (1 + h)))) - scene.render(CAM, sim.pose((0, 0, z * (1 - h))))
        ).max()

    big, small, tiny = change(1e-7), change(1e-9), change(1e-11)
    assert big == pytest.approx(3.36e-3, rel=1e-2)  # measured 3.3626e-3
    assert small == pytest.approx(big / 100, rel=1e-5) and tiny == pytest.approx(big / 1e4, rel=1e-4)  # 1e-8, 1e-5


def weighted_centroid_check(scene, cMo, h):
    """(measured, predicted) change of the WPM feature x_n over a camera shift of h m along x."""
    feat = pm.MomentFeatures(CAM, dof=4, weight=pm.RadialWeight(a=2500.0), depth=1.0)
    ref = feat.measure(scene.render(CAM, cMo))
    L = feat.interaction(ref, scene.plane(cMo))
    v = np.array([1.0, 0, 0, 0, 0, 0])
    plus = feat.measure(scene.render(CAM, sim.move(cMo, v, h)), reference=ref)
    minus = feat.measure(scene.render(CAM, sim.move(cMo, v, -h)), reference=ref)
    return (plus.s[0] - minus.s[0]) / (2 * h), L[0] @ v


TILTED = sim.pose((0.02, -0.01, 1.0), (5, -4, 10))
FRONTAL = sim.pose((0.0, 0.0, 1.0))


@pytest.mark.parametrize("h", [1e-3, 1e-5, 1e-7, 1e-9, 1e-10])
@pytest.mark.parametrize("cMo", [TILTED, FRONTAL], ids=["tilted", "frontal"])
def test_moments_of_rendered_images_follow_the_interaction_matrix_at_every_scale(h, cMo):
    # The finite difference of x_n (WPM) of rendered images against L·v, for camera steps from
    # 1 mm down to 0.1 nm. Measured with the exact renderer: within 2.5e-4 (tilted) and 1.0e-4
    # (frontal) at every step: the Riemann sum over the pixels, not the step. The OpenCV
    # renderer at 1e-9 m: +2.6 % (tilted) and -100 % (frontal: the image does not change).
    scene = sim.PlanarScene(pm.bundled_image(), 1.6)
    fd, model = weighted_centroid_check(scene, cMo, h)
    assert fd == pytest.approx(model, rel=2.5e-3)


def test_the_opencv_renderer_is_not_smooth_at_a_nanometre():
    scene = sim.PlanarScene(pm.bundled_image(), 1.6, renderer="opencv")
    fd, model = weighted_centroid_check(scene, FRONTAL, 1e-9)
    # 1/32-pixel coordinates: a nanometre changes 43 pixels by a float32 rounding (<= 3.8e-6
    # grey levels), so the difference quotient is 0 or -2.2e-10 (as the kernel rounds) against
    # L·v = 0.077.
    assert model != 0.0 and abs(fd) <= 1e-8 * abs(model)


def test_the_mip_map_follows_each_pixel():
    # A noise texture on a plane tilted 60 degrees: the far rows are minified and filtered,
    # the near rows (magnified) are plain bilinear samples, bit for bit.
    tex = (np.random.default_rng(5).random((400, 400)) * 255).astype(np.float32)
    cMo = sim.pose((0.0, 0.0, 0.6), (-60, 0, 0))
    a = sim.PlanarScene(tex, 1.6).render(CAM, cMo)
    b = sim.PlanarScene(tex, 1.6, antialias=False).render(CAM, cMo)
    assert np.array_equal(a[27:], b[27:]) and not np.array_equal(a[26], b[26])  # filtered down to row 26
    contrast = [float(np.abs(np.diff(img[:5], axis=1)).mean()) for img in (a, b)]
    assert contrast[0] < 0.5 * contrast[1]  # measured 9.1 against 23.7 (0-255 scale)


def test_bad_input_to_the_renderer():
    mip = _core.MipTexture(np.ones((4, 5), np.float32))
    assert (mip.width, mip.height) == (5, 4) and mip.levels >= 1
    with pytest.raises(ValueError, match="3x3"):
        _core.render_plane(mip, np.eye(2), 8, 6)
    with pytest.raises(ValueError, match="finite"):
        _core.render_plane(mip, np.full((3, 3), np.nan), 8, 6)
    with pytest.raises(ValueError, match="positive"):
        _core.render_plane(mip, np.eye(3), 0, 6)
    with pytest.raises(ValueError, match="finite"):
        _core.MipTexture(np.full((4, 5), np.inf, np.float32))
    with pytest.raises(ValueError, match="clamped"):
        _core.render_quads([mip], np.eye(3)[None], 8, 6)
    with pytest.raises(ValueError, match="renderer"):
        sim.PlanarScene(np.ones((4, 5)), 1.0, renderer="raytracer")
    with pytest.raises(ValueError, match="at least one pose"):
        scenes.scene("photo").render_batch(CAM, [])


@pytest.mark.filterwarnings("ignore::photomoments.BorderLeakWarning")  # UWPM on a black surround
def test_antialiased_render_turns_the_image_rigidly():
    # A photograph minified 1.44x (0.8 m plane at 1.8 m): bilinear sampling alone aliases, and
    # α moves between -0.06 and 2.9 times as fast as the plane turns; filtered, near 1.
    photo = np.pad(scenes.photograph(), 8)  # a black margin: the target stays inside the view
    width = 0.8 * photo.shape[1] / 512
    feat = pm.MomentFeatures(CAM, dof=4, weight=pm.UniformWeight(), depth=1.8)

    def worst(scene):
        des = feat.measure(scene.render(CAM, sim.pose((0, 0, 1.8))))
        rates = []
        for th in (0.1, -0.1, 1.0):
            cur = feat.measure(scene.render(CAM, sim.pose((0, 0, 1.8), (0, 0, th))), reference=des)
            rates.append(feat.error(cur, des)[3] / math.radians(th))
        return max(abs(r - 1) for r in rates)

    assert worst(sim.PlanarScene(photo, width, antialias=False)) > 0.3  # measured 1.92
    assert worst(sim.PlanarScene(photo, width)) < 0.05  # measured 0.045 (OpenCV's mip-map: 0.041)


def _render_checksum() -> float:
    return float(scenes.scene("photo").render(CAM, sim.pose((0, 0, 1.8))).sum())


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_forked_process_renders_after_its_parent():
    # The parent's thread pool does not survive fork; the core builds one in the child
    # (rust/pool.rs). Without that the child's first render waits forever.
    expected = _render_checksum()
    with mp.get_context("fork").Pool(1) as pool:
        assert pool.apply_async(_render_checksum).get(timeout=60) == expected
