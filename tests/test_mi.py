"""Mutual-information VS (features/mi.py, rust/mi.rs) and the coarse-to-fine law
(staged.py): the histogram and MI against a NumPy transcription, the gradient against finite
differences through the exact renderer, the Hessian against second differences of MI under
the image model it assumes, the optimum's bias against the number of bins, bad options, the
cost-feature protocol in Servo, and the closed loop."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import photomoments as pm
from direct import HALF, small_starts, smooth_texture
from photomoments import sim
from photomoments.features import MutualInformationFeature

CAM = HALF
B = 10


@pytest.fixture(scope="module")
def view():
    scene = sim.PlanarScene(smooth_texture() * 255, 1.6, antialias=False)
    goal = sim.pose((0.0, 0.0, 1.0))
    cMo = np.linalg.inv(sim.pose((0.01, -0.005, 0.02), (1.0, -1.0, 2.0))) @ goal
    return scene, goal, cMo, scene.render(CAM, goal), scene.render(CAM, cMo)


def numpy_mi(desired: np.ndarray, current: np.ndarray, bins: int, lo: float, hi: float):
    """p(r, t) and MI by the formulas of ViSP's tracker, in NumPy (np.add.at, no shared code)."""
    s = (bins - 1) / (hi - lo)

    def spline(e):
        c = np.round(e)
        f = e - c
        return c.astype(int), np.stack([0.5 * (0.5 - f) ** 2, 0.75 - f * f, 0.5 * (0.5 + f) ** 2], -1)

    eps = [np.clip(s * (im[B:-B, B:-B].ravel() - lo), 0, bins - 1) for im in (desired, current)]
    (cr, wr), (ct, wt) = spline(eps[0]), spline(eps[1])
    P = np.zeros((bins + 2, bins + 2))
    for i in range(3):
        for j in range(3):
            np.add.at(P, (cr + i, ct + j), wr[:, i] * wt[:, j])
    P /= len(eps[0])
    outer = np.outer(P.sum(1), P.sum(0))
    m = P > 0
    return P, float((P[m] * np.log(P[m] / outer[m])).sum())


@pytest.mark.parametrize("bins", [8, 16, 5])
def test_histogram_and_MI_are_the_trackers_formulas(view, bins):
    *_, desired, current = view
    f = MutualInformationFeature(CAM, bins=bins)
    d = f.measure(desired)
    lo, hi = d.value_range
    assert (lo, hi) == (desired[B:-B, B:-B].min(), desired[B:-B, B:-B].max())
    P, mi = numpy_mi(desired, current, bins, lo, hi)
    cur = f.measure(current, reference=d)
    assert np.abs(f.joint_histogram(cur, d) - P).max() < 1e-14  # measured 9.6e-16 to 1.7e-15
    assert abs(-f.cost(cur, d, hessian=False).value - mi) < 1e-13  # measured 1.2e-15
    assert abs(P.sum() - 1) < 1e-13


def test_gradient_against_finite_differences_through_the_renderer(view):
    scene, _, cMo, desired, current = view
    f = MutualInformationFeature(CAM, bins=8)
    d = f.measure(desired)
    plane = scene.plane(cMo)
    g = f.cost(f.measure(current, reference=d), d, plane, hessian=False).gradient
    h = 1e-4
    fd = np.empty(6)
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        c = [
            f.cost(f.measure(scene.render(CAM, sim.move(cMo, s * e, 1.0)), reference=d), d, plane, hessian=False)
            for s in (1, -1)
        ]
        fd[j] = (c[0].value - c[1].value) / (2 * h)
    err = np.abs(g - fd).max() / np.abs(fd).max()
    assert err < 2e-5, err  # measured 2.3e-6: the 5-point gradient on this texture (as luminance's)


def test_hessian_against_second_differences_of_MI_under_its_image_model(view):
    # The Hessian neglects ∂²I/∂v² and keeps L_I fixed: it is the exact Hessian of MI for the
    # image model I(v) = I0 + L_I(I0) v. Second differences of MI under that model (Rust's MI
    # value only, L_I from LuminanceFeature) check all its terms, ours not ViSP's HESSIAN_0.
    scene, _, cMo, desired, current = view
    plane = scene.plane(cMo)
    f = MutualInformationFeature(CAM, bins=8)
    second = MutualInformationFeature(CAM, bins=8, hessian="second-order")
    d = f.measure(desired)
    L = pm.LuminanceFeature(CAM, border=B).interaction(pm.LuminanceFeature(CAM, border=B).measure(current), plane)
    H = f.cost(f.measure(current, reference=d), d, plane).hessian

    def c(v):
        img = current.copy()
        img[B:-B, B:-B] += (L @ v).reshape(CAM.height - 2 * B, CAM.width - 2 * B)
        return f.cost(f.measure(img, reference=d), d, plane, hessian=False).value

    h = 1e-4
    Hfd = np.empty((6, 6))
    for j in range(6):
        for k in range(6):
            ej, ek = np.eye(6)[j] * h, np.eye(6)[k] * h
            Hfd[j, k] = (c(ej + ek) - c(ej - ek) - c(ek - ej) + c(-ej - ek)) / (4 * h * h)
    err = np.abs(H - Hfd).max() / np.abs(Hfd).max()
    assert err < 1e-3, err  # measured 1.2e-4 (1.2e-3 at h = 1e-3: the differences' own error)
    H2 = second.cost(second.measure(current, reference=d), d, plane).hessian
    assert np.abs(H2 - Hfd).max() / np.abs(Hfd).max() > 0.3  # the φ'' term alone: 0.49 off


def test_the_optimum_leaves_the_goal_less_with_more_bins():
    # Parzen MI's maximum is not at I = I*: the Newton step at the goal image is its offset.
    # Measured on the bundled photograph (translation norm, m): 8 bins 2.1e-2, 16 6.1e-3,
    # 32 1.8e-3, 64 4.1e-4: 3.5x to 4.3x smaller per doubling here.
    scene = sim.PlanarScene(pm.bundled_image(), 1.6)
    desired = scene.render(CAM, sim.pose((0, 0, 1.0)))
    offsets = []
    for bins in (8, 16, 32, 64):
        f = MutualInformationFeature(CAM, bins=bins)
        d = f.measure(desired)
        c = f.cost(d, d)
        assert c.hessian is not None and np.linalg.eigvalsh(c.hessian)[0] > 0  # a minimum of −MI near it
        offsets.append(np.linalg.norm(np.linalg.solve(c.hessian, c.gradient)[:3]))
    assert all(a > 3 * b for a, b in itertools.pairwise(offsets)), offsets
    assert 0.01 < offsets[0] < 0.04 and offsets[-1] < 1e-3, offsets


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(bins=1), "bins must be"),
        (dict(bins=257), "bins must be at most 256"),
        (dict(value_range=(1.0, 1.0)), "value_range must be"),
        (dict(value_range=(0.0, float("nan"))), "value_range"),
        (dict(hessian="exact"), "hessian must be one of full, second-order"),
        (dict(border=1), "border must be"),
    ],
)
def test_bad_options_are_named(kw, match):
    with pytest.raises(ValueError, match=match):
        MutualInformationFeature(CAM, **kw)


def test_bad_images_and_the_named_factory(view):
    *_, desired, current = view
    f = MutualInformationFeature(CAM)
    with pytest.raises(ValueError, match="flat"):
        f.measure(np.full(CAM.shape, 7.0))
    bad = desired.copy()
    bad[5, 5] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        f.measure(bad)
    with pytest.raises(TypeError, match="desired MIMeasurement"):
        f.cost(f.measure(current, reference=f.measure(desired)), pm.LuminanceFeature(CAM).measure(desired))
    with pytest.raises(ValueError, match="bins: an option of the mi feature, not of the pgm feature"):
        pm.Servo.from_name("pgm", CAM, desired, bins=8)
    servo = pm.Servo(CAM, desired, features="mi", bins=8, depth=1.0)
    assert repr(servo.feature) == "MutualInformationFeature(bins=8, border=10, dof=6, depth=1)"
    step = servo.step(current)
    assert step.status == "ok" and step.error_norm > 0 and step.features.shape == (1,)
    # δ is the Newton decrement of the law's H*: δ² = −∇cᵀ v / λ.
    d = servo.desired
    g = servo.feature.cost(servo.feature.measure(current, reference=d), d, hessian=False).gradient
    assert abs(step.error_norm**2 + g @ step.velocity) < 1e-12 * step.error_norm**2
    nan = current.copy()
    nan[50, 50] = np.inf
    with pytest.raises(ValueError, match="infinite"):
        servo.step(nan)


def test_cost_feature_protocol_error_and_interaction(view):
    *_, desired, current = view
    f = MutualInformationFeature(CAM, bins=8)
    d = f.measure(desired)
    cur = f.measure(current, reference=d)
    e = f.error(cur, d)
    assert e.shape == (1,) and e[0] > 0  # the current image shares less information
    assert np.array_equal(f.interaction(cur)[0], f.cost(cur, d, hessian=False).gradient)


def test_interaction_current_and_mean_step_too(view):
    *_, desired, current = view
    for interaction in ("current", "mean"):
        step = pm.Servo(CAM, desired, features="mi", bins=8, interaction=interaction).step(current)
        assert step.status == "ok" and np.isfinite(step.velocity).all() and step.velocity.any()
    # At 16 bins the full Hessian of this current image is indefinite (smallest eigenvalue
    # measured -425): no Newton descent, so an explicit status and no velocity.
    step = pm.Servo(CAM, desired, features="mi", bins=16, interaction="current").step(current)
    assert step.status == "singular" and not step.velocity.any()
    assert pm.Servo(CAM, desired, features="mi", bins=16, interaction="mean").step(current).status == "ok"


def test_staged_servo_hands_over_one_way():
    scene = sim.PlanarScene(smooth_texture() * 255, 1.6, antialias=False)
    goal = sim.pose((0, 0, 1.0))
    law = pm.StagedServo.coarse_to_fine("mi", CAM, scene.render(CAM, goal), stages={"bins": (8, 64)})
    assert [s.feature.bins for s in law.stages] == [8, 64] and law.switch_below == [0.01]
    tr = sim.simulate(law, scene, small_starts(goal, 1)[0], goal, iterations=120, dt=0.1, threshold=0.0)
    used = law.stages_used
    assert used[0] == 0 and used[-1] == 1 and used == sorted(used), used  # 0s then 1s, never back
    assert tr.final_translation_error < 2e-3
    desired = scene.render(CAM, goal)
    with pytest.raises(ValueError, match=r"stages\['bins'\] must be a sequence"):
        pm.StagedServo.coarse_to_fine("mi", CAM, desired, stages={"bins": 8})
    with pytest.raises(ValueError, match="exactly one option"):
        pm.StagedServo.coarse_to_fine("mi", CAM, desired, stages={"bins": (8,), "border": (10,)})
    with pytest.raises(ValueError, match="bins is given both"):
        pm.StagedServo.coarse_to_fine("mi", CAM, desired, stages={"bins": (8,)}, bins=8)
    staged = pm.StagedServo.coarse_to_fine("mi", CAM, desired, stages={"bins": (8, 16)}, value_range=(0.0, 255.0))
    assert [s.feature.value_range for s in staged.stages] == [(0.0, 255.0)] * 2
    with pytest.raises(ValueError, match="one threshold per stage but the last"):
        pm.StagedServo(law.stages, switch_below=[0.1, 0.2])
    with pytest.raises(TypeError, match="sequence of Servo"):
        pm.StagedServo([], switch_below=0.1)


def test_the_loop_reaches_the_pose_from_ten_seeded_starts():
    # The schedule (8 to 128 bins, switching at δ < 0.01) was chosen on the bundled photograph
    # (12 seeded starts, 300 iterations: 12/12 within 0.40 mm up to 64 bins, 0.095 mm up to 128;
    # docs/methods.md); here on the procedural texture at 320x240, where 64 bins still peak
    # 2.2 mm away (that is why the schedule ends at 128): 10 starts of up to 5 cm, 4 deg about
    # x and y, 10 deg about z. Measured: all 10 within 5.6e-4 m and 0.016 deg.
    from photomoments.app import scenes

    scene = scenes.scene("texture")
    goal = sim.pose((0, 0, 1.8))
    desired = scene.render(CAM, goal)
    errors = []
    for start in small_starts(goal):
        law = pm.StagedServo.coarse_to_fine("mi", CAM, desired, stages={"bins": (8, 16, 32, 64, 128)}, depth=1.8)
        tr = sim.simulate(law, scene, start, goal, iterations=250, dt=0.1, threshold=0.0, true_depth=False)
        errors.append((tr.final_translation_error, tr.final_rotation_error_deg))
    t_err, r_err = np.max(errors, axis=0)
    assert t_err < 1e-3 and r_err < 0.05, (t_err, r_err)


def test_one_level_servo_settles_at_its_own_optimum():
    # pm.Servo(camera, desired, features="mi") alone, 16 bins: all ten starts settle where the
    # 16-bin MI peaks, 1.59 cm from the pose (measured; the Newton step at the goal image
    # predicts 3.6 cm) and within 3.6e-5 m of each other: the optimum's bias, not a failure to converge.
    from photomoments.app import scenes

    scene = scenes.scene("texture")
    goal = sim.pose((0, 0, 1.8))
    servo = pm.Servo(CAM, scene.render(CAM, goal), features="mi", depth=1.8)
    finals = []
    for start in small_starts(goal):
        tr = sim.simulate(servo, scene, start, goal, iterations=150, dt=0.1, threshold=0.0, true_depth=False)
        finals.append(tr.poses[-1][:3, 3])
    finals = np.array(finals)
    assert np.ptp(finals, axis=0).max() < 2e-4, np.ptp(finals, axis=0)
    assert 1.2e-2 < np.linalg.norm(finals[0] - goal[:3, 3]) < 2e-2


@pytest.mark.slow
@pytest.mark.parametrize("gain,offset", [(1.2, 0.0), (0.8, 0.05)])
def test_the_staged_law_reaches_the_pose_under_other_light(gain, offset):
    # What MI is the field's anchor for: the current images brighter (or darker and offset)
    # than the desired one, which no other law of the library survives (docs/features.md).
    # The procedural texture (intensities 0-1), four of the seeded starts. Measured: within
    # 0.92 mm and 0.030 deg (1.2 I), 0.89 mm and 0.026 deg (0.8 I + 0.05); 0.56 mm under the
    # same light.
    from photomoments.app import scenes

    scene = scenes.scene("texture")
    goal = sim.pose((0, 0, 1.8))
    desired = scene.render(CAM, goal)
    sensor = sim.Sensor(gain=gain, offset=offset)
    errors = []
    for start in small_starts(goal, count=4):
        law = pm.StagedServo.coarse_to_fine("mi", CAM, desired, stages={"bins": (8, 16, 32, 64, 128)}, depth=1.8)
        tr = sim.simulate(
            law, scene, start, goal, iterations=250, dt=0.1, threshold=0.0, true_depth=False, sensor=sensor
        )
        errors.append((tr.final_translation_error, tr.final_rotation_error_deg))
    t_err, r_err = np.max(errors, axis=0)
    assert t_err < 1e-3 and r_err < 0.05, (t_err, r_err)
