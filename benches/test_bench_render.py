"""One 640x480 render: the exact renderer against the OpenCV one (the same poses), a
magnified and a minified view, 30 quads, and a batch. Ratios are to the OpenCV renderer's
magnified view (`python -m pytest benches --benchmark-enable`; one thread for OpenCV, all
cores for the exact renderer's rows unless RAYON_NUM_THREADS says otherwise)."""

from __future__ import annotations

import numpy as np
import pytest

import photomoments as pm
from photomoments import sim
from photomoments.app import scenes

CAM = pm.Camera.default()
GROUP = "render 640x480 (photograph; ratio to the OpenCV renderer, magnified)"
MAGNIFIED = sim.pose((0.01, -0.02, 1.8), (3, -2, 10))  # 0.37 texels per pixel
MINIFIED = sim.pose((0.01, -0.02, 8.0), (3, -2, 10))  # 1.6 texels per pixel


@pytest.fixture(scope="module")
def photo():
    return {r: sim.PlanarScene(scenes.photograph(), 3.2, renderer=r) for r in sim.RENDERERS}


@pytest.mark.benchmark(group=GROUP)
@pytest.mark.parametrize("view", ["magnified", "minified"])
@pytest.mark.parametrize("renderer", sim.RENDERERS)
def test_render(benchmark, photo, renderer, view):
    pose = MAGNIFIED if view == "magnified" else MINIFIED
    scene = photo[renderer]
    scene.render(CAM, pose)  # the mip-map levels this view needs, built once
    benchmark.name = f"render_{renderer}_{view}"
    benchmark(scene.render, CAM, pose)


@pytest.mark.benchmark(group=GROUP)
def test_render_exact_batch_of_8_per_image(benchmark, photo):
    poses = [MAGNIFIED] * 8
    benchmark.name = "render_exact_batch8 (per call of 8)"
    benchmark(photo["exact"].render_batch, CAM, poses)


@pytest.mark.benchmark(group=GROUP)
def test_render_quads(benchmark):
    rng = np.random.default_rng(1)
    quads = [sim.Quad(scenes.bundled_texture(), 2.0)]
    for _ in range(5):
        size = (rng.uniform(0.05, 0.2), rng.uniform(0.05, 0.2), rng.uniform(0.05, 0.3))
        quads += sim.box((rng.uniform(-0.4, 0.4), rng.uniform(-0.3, 0.3)), size, rng.uniform(0.3, 1.0))
    for i in range(4):
        at = (rng.uniform(-0.5, 0.5), -0.5 + 0.1 * i, -0.2)
        quads.append(sim.Quad(scenes.photograph(), 0.3, sim.frame(at, np.eye(3)[0], np.eye(3)[2])))
    assert len(quads) == 30
    scene = sim.Scene3D(quads)
    pose = sim.pose((0.05, 0.1, 1.2), (-20, 5, 10))
    scene.render(CAM, pose)
    benchmark.name = "render_exact_30_quads"
    benchmark(scene.render_with_depth, CAM, pose)
