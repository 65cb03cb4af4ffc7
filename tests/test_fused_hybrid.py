"""The hybrid law in sim.simulate's fused pass (sim/fused.py): the moments of each image while
they drive, the moments and the luminance sums of one render while luminance drives. The same
trajectories, statuses and phases as the image path."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.app import scenes

CAM = pm.Camera.default()
SCENE = sim.PlanarScene(scenes.photograph(), 1.6)
GOAL = sim.pose((0.0, 0.0, 1.0))
DESIRED = SCENE.render(CAM, GOAL)


def _hybrid(robust=None, photometric="raw", **kw):
    moments = pm.Servo(
        pm.MomentFeatures(CAM, dof=4, depth=1.0, photometric=photometric, warn_border=False), DESIRED, gain=1.0
    )
    luminance = pm.Servo(pm.LuminanceFeature(CAM, dof=4, depth=1.0, robust=robust), DESIRED, gain=1.0, mu=0.0)
    return pm.HybridServo(moments, luminance, **kw)


@pytest.mark.parametrize(
    "kw,sensor",
    [
        (dict(switch_below=2e-3), None),
        (dict(switch_below=2e-3, hand_back="residual"), None),
        # A hand-back threshold the luminance phase crosses: the moments take over again.
        (dict(switch_below=2e-3, switch_back_above=2.1e-3), None),
        (dict(switch_below=2e-3), sim.Sensor(gain=1.02, bits=8)),
    ],
    ids=["moments-rule", "residual-rule", "hands-back", "8-bit-sensor"],
)
def test_a_hybrid_run_is_the_same_on_both_paths(kw, sensor):
    start = sim.pose((0.02, -0.015, 1.06), (0, 0, 6))
    laws = [_hybrid(**kw), _hybrid(**kw)]
    assert sim.fused.fused_step(laws[0], SCENE) is not None
    runs = [
        sim.simulate(law, SCENE, start, GOAL, iterations=40, dt=0.5, threshold=0.0, sensor=sensor, fused=f)
        for law, f in zip(laws, (True, False), strict=True)
    ]
    for field in ("poses", "velocities", "errors", "error_norms"):
        assert np.array_equal(getattr(runs[0], field), getattr(runs[1], field)), field
    assert runs[0].statuses == runs[1].statuses
    assert laws[0].phases == laws[1].phases
    assert 0 in laws[0].phases and 1 in laws[0].phases  # both laws drove


def test_the_hybrid_hands_back_on_the_fused_path_too():
    kw = dict(switch_below=2e-3, switch_back_above=2.1e-3)
    law = _hybrid(**kw)
    sim.simulate(law, SCENE, sim.pose((0.02, -0.015, 1.06), (0, 0, 6)), GOAL, iterations=40, dt=0.5, threshold=0.0)
    phases = law.phases
    assert any(a == 1 and b == 0 for a, b in itertools.pairwise(phases)), phases


def test_hybrids_the_fused_pass_cannot_serve_keep_the_image_path():
    assert sim.fused.fused_step(_hybrid(switch_below=1e-3), SCENE) is not None
    assert sim.fused.fused_step(_hybrid(robust="tukey", switch_below=1e-3), SCENE) is None
    assert sim.fused.fused_step(_hybrid(photometric="affine", switch_below=1e-3), SCENE) is None
    current = pm.Servo(pm.LuminanceFeature(CAM, dof=4, depth=1.0), DESIRED, interaction="current")
    moments = pm.Servo(pm.MomentFeatures(CAM, dof=4, depth=1.0, warn_border=False), DESIRED)
    assert sim.fused.fused_step(pm.HybridServo(moments, current, switch_below=1e-3), SCENE) is None
    masking = pm.OccluderMaskServo(pm.MomentFeatures(CAM, dof=4, depth=1.0), DESIRED)
    assert sim.fused.fused_step(pm.HybridServo(masking, current, switch_below=1e-3), SCENE) is None
    assert sim.fused.fused_step(_hybrid(switch_below=1e-3), sim.PlanarScene(scenes.photograph(), 1.6, blur=0.5)) is None


def test_the_combined_pass_is_the_two_passes():
    law = _hybrid(switch_below=1e-3)
    kernel = law.first.feature.engine._kernel
    native = law.second.feature._native(law.second.desired, law.second.desired_plane)
    for pose in (sim.pose((0.01, 0.02, 1.05), (2, -1, 4)), GOAL):
        src = SCENE.fused_source(CAM, pose)
        m, g, ssd = kernel.plane_moments_and_luminance(native, *src)
        assert np.array_equal(m, kernel.plane_moments(*src))
        g2, ssd2 = native.plane_project(*src)
        assert np.array_equal(g, g2) and ssd == ssd2
    small = pm.LuminanceFeature(pm.Camera(320, 240, 400.0, 400.0, 160.0, 120.0))
    other = small._native(small.measure(np.ones((240, 320)) * np.arange(320)), None)
    with pytest.raises(ValueError, match="luminance feature's camera"):
        kernel.plane_moments_and_luminance(other, *SCENE.fused_source(CAM, GOAL))
