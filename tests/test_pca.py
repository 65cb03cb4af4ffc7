"""PCA-VS (features/pca.py, rust/pca.rs, sim/views.py): the learnt basis against NumPy's SVD,
s and L_s against NumPy, L_s against finite differences of s through the exact renderer, bad
input, saving, and the closed loop."""

from __future__ import annotations

import numpy as np
import pytest

import photomoments as pm
from direct import HALF, fd_error, final_errors, smooth_texture
from photomoments import sim

CAM = pm.Camera.default()
SMALL = pm.Camera(width=64, height=48, px=80.0, py=80.0, u0=31.5, v0=23.5)


@pytest.fixture(scope="module")
def learnt():
    scene = sim.PlanarScene(smooth_texture(), 1.6, antialias=False)
    goal = sim.pose((0, 0, 1.0))
    views = sim.learning_views(scene, CAM, goal, 60, seed=3)
    return scene, goal, views, pm.PCAFeature.learn(CAM, views, components=12)


def test_the_basis_is_numpys_svd_of_the_centred_views(learnt):
    _, _, views, f = learnt
    b = f.border
    X = views[:, b:-b, b:-b].reshape(len(views), -1)
    Xc = X - X.mean(axis=0)
    _, sv, vt = np.linalg.svd(Xc, full_matrices=False)
    # Same directions up to sign (ours: largest entry positive), same variances.
    signs = np.sign(np.sum(vt[:12] * f.basis, axis=1))
    err = np.abs(vt[:12] * signs[:, None] - f.basis).max()
    assert err < 5e-14, err  # measured 7.1e-15
    assert np.abs(f.basis @ f.basis.T - np.eye(12)).max() < 1.5e-14  # measured 1.6e-15
    assert np.allclose(f.explained, sv[:12] ** 2 / np.sum(sv**2), rtol=5e-14, atol=0)  # measured 6e-15
    assert np.all(f.basis[np.arange(12), np.abs(f.basis).argmax(axis=1)] > 0)
    assert np.array_equal(f.mean, X.mean(axis=0))


def test_s_and_L_are_the_projections_of_the_image_and_of_L_I(learnt):
    scene, _, _, f = learnt
    cMo = sim.pose((0.01, -0.01, 1.02), (2.0, -1.0, 3.0))
    img = scene.render(CAM, cMo)
    b = f.border
    m = f.measure(img)
    s_ref = f.basis @ (img[b:-b, b:-b].ravel() - f.mean)
    assert np.abs(m.s - s_ref).max() / np.abs(s_ref).max() < 5e-15  # measured 4.8e-16
    lum = pm.LuminanceFeature(CAM, border=b)
    plane = scene.plane(cMo)
    L_ref = f.basis @ lum.interaction(lum.measure(img), plane)
    L = f.interaction(m, plane)
    assert (np.abs(L - L_ref).max(axis=0) / np.abs(L_ref).max(axis=0)).max() < 1.5e-14  # measured 1.4e-15
    # Any dtype the library reads: uint8 gives the projection of its own values.
    u8 = np.round(img * 255).astype(np.uint8)
    assert np.allclose(
        f.measure(u8).s, f.basis @ (u8[b:-b, b:-b].ravel() - f.mean), rtol=0, atol=1.5e-10
    )  # measured 1.6e-11


def test_one_pass_gives_s_and_L_as_the_two_calls_do(learnt):
    # measure_at (what Servo.step calls with L̂ at the current image) sums s and L_s in one
    # read of the basis: the same bits as measure then interaction, at its plane; at another
    # plane interaction computes L_s again; the law's velocity is that of the two calls.
    scene, goal, views, f = learnt
    cMo = sim.pose((0.01, -0.01, 1.02), (2.0, -1.0, 3.0))
    img, plane = scene.render(CAM, cMo), scene.plane(cMo)
    m, two = f.measure_at(img, plane, reference=f.measure(views[0])), f.measure(img, reference=f.measure(views[0]))
    assert np.array_equal(m.s, two.s) and m.at is not None and two.at is None
    assert np.array_equal(f.interaction(m, plane), f.interaction(two, plane))
    other = (0.0, 0.0, 1.0)
    assert np.array_equal(f.interaction(m, other), f.interaction(two, other))
    assert not np.array_equal(f.interaction(m, other), f.interaction(m, plane))
    assert np.array_equal(f.measure_at(img, None, reference=two).at[1], f.interaction(two))
    servo = pm.Servo(f, scene.render(CAM, goal), interaction="current")
    for pl in (None, plane):
        v = servo.step(img, pl).velocity
        assert np.array_equal(v, servo.step_measurement(f.measure(img, reference=servo.desired), pl).velocity)
    with pytest.raises(ValueError, match="finite"):
        f.measure_at(img, (0.0, np.nan, 1.0), reference=two)


def test_L_is_the_derivative_of_s_through_the_renderer(learnt):
    # Central differences of s through camera motions of 1e-4 (m, rad) against L_s: measured,
    # per column, at most 1.2e-6 of the column's largest entry (as the DCT's: the 5-point
    # gradient on this smooth texture).
    scene, _, _, f = learnt
    worst = fd_error(f, scene, CAM, sim.pose((0.02, -0.01, 1.0), (4.0, -3.0, 5.0)))
    assert worst < 1.2e-5, worst


def test_bad_views_and_options_are_named():
    rng = np.random.default_rng(0)
    views = rng.uniform(0, 1, (10, 48, 64))
    with pytest.raises(ValueError, match=r"more views than components \(10\), got 10"):
        pm.PCAFeature.learn(SMALL, views, components=10, border=4)
    with pytest.raises(ValueError, match="span only 0 directions"):
        pm.PCAFeature.learn(SMALL, np.repeat(views[:1], 5, axis=0), components=2, border=4)
    with pytest.raises(ValueError, match="span only 1 directions"):
        pm.PCAFeature.learn(SMALL, [views[0], views[1], views[0]], components=2, border=4)
    bad = views.copy()
    bad[3, 20, 30] = np.inf
    with pytest.raises(ValueError, match=r"images\[3\]: .*row 20, column 30"):
        pm.PCAFeature.learn(SMALL, bad, components=2, border=4)
    with pytest.raises(ValueError, match=r"images\[0\].*shape"):
        pm.PCAFeature.learn(SMALL, views[:, :-1], components=2, border=4)
    with pytest.raises(ValueError, match="stack"):
        pm.PCAFeature.learn(SMALL, views[0], components=2, border=4)
    with pytest.raises(ValueError, match="at least one view"):
        pm.PCAFeature.learn(SMALL, [], components=2, border=4)
    with pytest.raises(ValueError, match="border must be >= 2"):
        pm.PCAFeature.learn(SMALL, views, components=2, border=1)
    with pytest.raises(ValueError, match="components must be >= 1"):
        pm.PCAFeature.learn(SMALL, views, components=0, border=4)
    d = 56 * 40
    with pytest.raises(ValueError, match=rf"basis must have shape \(k, {d}\)"):
        pm.PCAFeature(SMALL, np.ones((3, d + 1)), np.zeros(d), border=4)
    with pytest.raises(ValueError, match=f"mean must hold the {d} interior pixels"):
        pm.PCAFeature(SMALL, np.ones((3, d)), np.zeros(d - 1), border=4)
    with pytest.raises(ValueError, match="finite"):
        pm.PCAFeature(SMALL, np.full((3, d), np.nan), np.zeros(d), border=4)
    with pytest.raises(ValueError, match="learnt from views"):
        pm.Servo.from_name("pca", SMALL, views[0])
    with pytest.raises(ValueError, match="max_tilt_deg must be >= 0"):
        sim.view_poses(np.eye(4), 3, seed=0, max_tilt_deg=-1.0)
    with pytest.raises(ValueError, match="cdMo must be a finite 4x4 pose"):
        sim.view_poses(np.eye(3), 3, seed=0)


def test_save_and_load_give_the_same_feature(tmp_path):
    rng = np.random.default_rng(1)
    views = rng.uniform(0, 1, (8, 48, 64))
    f = pm.PCAFeature.learn(SMALL, views, components=3, border=4, depth=2.0)
    f.save(tmp_path / "basis.npz")
    g = pm.PCAFeature.load(SMALL, tmp_path / "basis.npz", depth=2.0)
    assert np.array_equal(g.basis, f.basis) and np.array_equal(g.mean, f.mean)
    assert np.array_equal(g.explained, f.explained) and g.border == 4 and repr(g) == repr(f)
    assert np.array_equal(g.measure(views[0]).s, f.measure(views[0]).s)
    other = pm.Camera(width=65, height=48, px=80.0, py=80.0, u0=32.0, v0=23.5)
    with pytest.raises(ValueError, match=r"learnt on \(48, 64\) images, the camera's are \(48, 65\)"):
        pm.PCAFeature.load(other, tmp_path / "basis.npz")


def test_views_are_seeded_and_within_their_ranges():
    goal = sim.pose((0, 0, 1.8))
    a = sim.view_poses(goal, 50, seed=4, max_offset_m=0.1, max_tilt_deg=8.0, max_turn_deg=20.0)
    b = sim.view_poses(goal, 50, seed=4, max_offset_m=0.1, max_tilt_deg=8.0, max_turn_deg=20.0)
    assert all(np.array_equal(p, q) for p, q in zip(a, b, strict=True))
    assert not np.array_equal(a[0], sim.view_poses(goal, 1, seed=5)[0])
    for cMo in a:
        cdMc = goal @ np.linalg.inv(cMo)
        assert np.abs(cdMc[:3, 3]).max() <= 0.1
        _, r_err = sim.pose_error(cMo, goal)
        assert r_err <= np.sqrt(2 * 8.0**2 + 20.0**2) + 1e-9


def test_the_loop_reaches_the_pose_from_ten_seeded_starts():
    # The defaults (200 views over twice the starts' range, 32 components, L at the current
    # image) were chosen on the photograph at 640x480 (docs/methods.md: 12 of 12); here on the
    # procedural texture, which they were not chosen on, at ViSP's example's 320x240 (the same
    # field of view, four times cheaper), views seeded apart from the starts: 10 starts of up
    # to 5 cm, 4 deg about x and y, 10 deg about z. Measured: after 150 iterations all 10 are
    # within 1.4e-7 m and 4.8e-6 deg of the pose (at 640x480: 1.5e-7 m; on the blocks, 8 of 10
    # reach it and 2 diverge, docs/methods.md).
    from photomoments.app import scenes

    scene = scenes.scene("texture")
    goal = sim.pose((0, 0, 1.8))
    f = pm.PCAFeature.learn(HALF, sim.learning_views(scene, HALF, goal, seed=11), depth=1.8)
    servo = pm.Servo(f, scene.render(HALF, goal))
    assert servo.interaction == "current"
    t_err, r_err = final_errors(servo, scene, goal)
    assert t_err < 1e-6 and r_err < 5e-5, (t_err, r_err)
