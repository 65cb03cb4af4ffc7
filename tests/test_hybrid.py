"""The hybrid law: photometric moments far from the goal, pure luminance near it, with a
hysteresis switch on the moment error."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.app import scenes

CAM = pm.Camera.default()
Z = 1.8


@pytest.fixture(scope="module")
def photo():
    return scenes.scene("photo")


def servos(desired):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pm.BorderLeakWarning)  # the paper's a = 650
        moments = pm.Servo(pm.MomentFeatures(CAM, dof=4, depth=Z), desired, interaction="desired")
    luminance = pm.Servo(pm.LuminanceFeature(CAM, dof=4, depth=Z), desired, interaction="desired", mu=0.0)
    return moments, luminance


def test_the_hybrid_hands_over_once_and_ends_closer_than_the_moments(photo):
    # An 8-bit camera with noise: the moments stall where the noise sets their floor; the
    # luminance law, handed the run once ‖e_m‖ < 1e-2, goes on to the pose.
    cdMo = sim.pose((0, 0, Z))
    sensor = sim.sensor("8bit+noise")
    desired = sensor.capture(photo.render(CAM, cdMo), frame=0)
    start = np.linalg.inv(sim.pose((0.05, -0.04, 0.06), (0, 0, 12))) @ cdMo
    moments, _ = servos(desired)
    hybrid = pm.HybridServo(*servos(desired), switch_below=1e-2)
    runs = {}
    for name, law in (("moments", moments), ("hybrid", hybrid)):
        runs[name] = sim.simulate(law, photo, start, cdMo, iterations=300, dt=0.1, sensor=sensor, true_depth=False)
        assert runs[name].status == "ok"
    phases = np.array(hybrid.phases)
    switch = int(np.argmax(phases == 1))
    # One hand-over, at the first step whose moment error is below the bound, and no way back.
    assert 0 < switch < 100 and np.all(phases[:switch] == 0) and np.all(phases[switch:] == 1)
    norms = runs["hybrid"].error_norms
    assert norms[switch] < 1e-2 and np.all(norms[:switch] >= 1e-2)
    t_mom, t_hyb = runs["moments"].final_translation_error, runs["hybrid"].final_translation_error
    assert t_mom == pytest.approx(1.07e-4, rel=0.02)  # measured 1.070e-4 m
    assert t_hyb < 4e-6  # measured 2.3e-6 m: 46x closer
    assert runs["hybrid"].final_rotation_error_deg < runs["moments"].final_rotation_error_deg / 5  # 8.5e-5 vs 1.0e-3


def test_the_switch_has_a_hysteresis(photo):
    cdMo = sim.pose((0, 0, Z))
    desired = photo.render(CAM, cdMo)
    moments, _ = servos(desired)

    def view(dx):  # an image whose moment error grows with dx
        return photo.render(CAM, np.linalg.inv(sim.pose((dx, 0, 0))) @ cdMo)

    near, mid, far = view(0.002), view(0.02), view(0.2)
    n_near, n_mid, n_far = (moments.step(img).error_norm for img in (near, mid, far))
    assert 2 * n_near < n_mid < 20 * n_near < n_far  # measured 6.8e-3, 6.6e-2, 0.46
    # switch_below between near and mid; switch_back_above (10x) between mid and far
    hybrid = pm.HybridServo(*servos(desired), switch_below=2 * n_near)
    assert hybrid.switch_back_above == pytest.approx(20 * n_near) and n_mid < hybrid.switch_back_above < n_far
    for img in (mid, near, mid, mid, far, mid, near):
        hybrid.step(img)
    # mid: moments; near: luminance; mid twice: still luminance (within the gap); far: back to
    # the moments; mid: still moments; near: luminance again.
    assert hybrid.phases == [0, 1, 1, 1, 0, 0, 1]


def test_hybrid_options_are_checked(photo):
    desired = photo.render(CAM, sim.pose((0, 0, Z)))
    moments, luminance = servos(desired)
    with pytest.raises(ValueError, match="must exceed"):
        pm.HybridServo(moments, luminance, switch_below=1e-2, switch_back_above=1e-2)
    with pytest.raises(ValueError, match="switch_below"):
        pm.HybridServo(moments, luminance, switch_below=-1.0)
    with pytest.raises(TypeError, match="two Servo"):
        pm.HybridServo(moments, "luminance", switch_below=1e-2)  # type: ignore[arg-type]
    other = pm.Camera(width=320, height=240, px=400.0, py=400.0, u0=160.0, v0=120.0)
    small = pm.Servo(pm.LuminanceFeature(other, depth=Z), desired[::2, ::2])
    with pytest.raises(ValueError, match="same camera"):
        pm.HybridServo(moments, small, switch_below=1e-2)


def _scripted(servo, norms):
    """Make `servo.step` return, step by step, a Step with these error norms (status ok)."""
    it = iter(norms)

    def step(image, plane=None):
        n = next(it)
        return pm.Step(np.full(6, n), np.array([n]), n, pm.Status.OK, np.array([n]))

    servo.step = step
    return servo


@pytest.mark.parametrize(
    "hand_back,phases",
    [
        # the moments' error rising above 10 x switch_below hands back at once (step 2)
        ("moments", [0, 1, 0, 0, 0]),
        # the luminance residual's: kept while it falls (10, 8, 6), back when it passes 2 x 6
        ("residual", [0, 1, 1, 1, 0]),
    ],
)
def test_the_hand_back_rules(photo, hand_back, phases):
    desired = photo.render(CAM, sim.pose((0, 0, Z)))
    moments, luminance = servos(desired)
    _scripted(moments, [1.0, 1e-3, 5e-2, 5e-1, 2.0])  # biased: e_m grows as luminance goes on
    _scripted(luminance, [10.0, 8.0, 6.0, 15.0])
    hybrid = pm.HybridServo(moments, luminance, switch_below=2e-3, hand_back=hand_back)
    for _ in phases:
        hybrid.step(desired)
    assert hybrid.phases == phases


def test_the_residual_rule_is_checked(photo):
    desired = photo.render(CAM, sim.pose((0, 0, Z)))
    with pytest.raises(ValueError, match="hand_back must be one of moments, residual"):
        pm.HybridServo(*servos(desired), switch_below=1e-2, hand_back="never")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="residual_factor must exceed 1"):
        pm.HybridServo(*servos(desired), switch_below=1e-2, hand_back="residual", residual_factor=0.5)
