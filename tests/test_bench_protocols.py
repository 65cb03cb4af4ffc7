"""The benchmark's protocols (app/bench/protocols.py, protocol_starts.py) against hand-computed
cases: look-at's geometry and dlvs's rule, the V-C grid, the bins, the scaled ViSP start."""

from __future__ import annotations

import math

import numpy as np
import pytest

from photomoments.app.bench import PROTOCOLS, protocol
from photomoments.app.bench.protocol_starts import LOOK_AT_RANGES, RANDOM_BINS, look_at_oTc
from photomoments.app.study.config import StudyConfig
from photomoments.sim import pose
from photomoments.sim.se3 import pose_error, pose_thetau, thetau


def displaced(cdMo: np.ndarray, t: tuple[float, float, float], thetau_rad: tuple[float, float, float]) -> np.ndarray:
    """cMo whose camera sits at c*Mc = (t, θu) from the desired one."""
    M: np.ndarray = np.linalg.inv(pose_thetau(t, thetau_rad)) @ cdMo
    return M


# --- look-at ------------------------------------------------------------------------------


def test_look_at_rotation_by_hand() -> None:
    # At (0.6, 0, 0) looking at the origin: forward (-1, 0, 0); right = forward x (0, -1, 0)
    # = (0, 0, 1); up = forward x right = (0, 1, 0).
    oTc = look_at_oTc(np.array([0.6, 0.0, 0.0]))
    expected = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
    np.testing.assert_allclose(oTc[:3, :3], expected, atol=1e-15)
    np.testing.assert_allclose(oTc[:3, 3], [0.6, 0.0, 0.0])


@pytest.mark.parametrize("position", [(0.0, 0.0, 0.0), (0.0, 0.5, 0.0)])
def test_look_at_degenerate(position: tuple[float, float, float]) -> None:
    with pytest.raises(ValueError, match="must not see"):
        look_at_oTc(np.array(position))


def test_look_at_desired_is_dlvs() -> None:
    p = PROTOCOLS["look-at"]
    np.testing.assert_allclose(np.linalg.inv(look_at_oTc(np.array([0.0, 0.0, -0.6]))), p.cdMo, atol=1e-15)
    assert (p.camera.width, p.camera.px, p.camera.u0, p.camera.v0) == (234, 300.0, 124.0, 114.0)
    assert (p.depth, p.gain, p.iterations, p.plane_width) == (0.6, 0.5, 1500, 0.8)


def test_look_at_optical_axis_through_the_origin() -> None:
    for s in PROTOCOLS["look-at"].starts(50, seed=41):
        origin_in_camera = s.cMo[:3, 3]  # the plane's origin, in the camera frame
        position = np.linalg.inv(s.cMo)[:3, 3]  # the camera, in the scene frame
        np.testing.assert_allclose(origin_in_camera[:2], 0.0, atol=1e-15)
        assert origin_in_camera[2] == pytest.approx(np.linalg.norm(position), rel=1e-14)
        np.testing.assert_allclose(s.cMo[:3, :3] @ s.cMo[:3, :3].T, np.eye(3), atol=1e-15)


def test_look_at_positions_are_dlvs_draws_column_by_column() -> None:
    starts = PROTOCOLS["look-at"].starts(3, seed=41)
    positions = np.array([np.linalg.inv(s.cMo)[:3, 3] for s in starts])
    rng = np.random.RandomState(41)  # dlvs: np.random.seed(41); 3 x, then 3 y, then 3 z
    x, y, z = (rng.uniform(-r, r, 3) for r in LOOK_AT_RANGES)
    np.testing.assert_allclose(positions, np.column_stack([x, y, z - 0.6]), atol=1e-15)
    big = np.array([np.linalg.inv(s.cMo)[:3, 3] for s in PROTOCOLS["look-at"].starts(500, seed=41)])
    assert np.all(np.abs(big[:, :2]) <= 0.6) and np.all(np.abs(big[:, 2] + 0.6) <= 0.15)


@pytest.mark.parametrize(
    "t_start, r_start, t_end, r_end, loose, strict",
    [
        (0.5, 0.5, 0.04, 0.04, True, True),  # both ratios 0.08 < 0.1
        (0.5, 0.5, 0.04, 0.06, False, False),  # r ratio 0.12, t 0.04 >= 0.01
        (0.5, 0.5, 0.005, 0.9, True, False),  # t < 1 cm and r = 0.9 rad < 1 rad (dlvs), not < 1°
        (0.5, 0.5, 0.005, 0.01, True, True),  # 0.01 rad = 0.57° < 1°
        (0.1, 0.0, 0.02, 0.0, False, False),  # t ratio 0.2 and t = 2 cm
    ],
)
def test_look_at_rule_by_hand(
    t_start: float, r_start: float, t_end: float, r_end: float, loose: bool, strict: bool
) -> None:
    p = PROTOCOLS["look-at"]
    start = displaced(p.cdMo, (t_start, 0.0, 0.0), (0.0, r_start, 0.0))
    end = displaced(p.cdMo, (0.0, t_end, 0.0), (r_end, 0.0, 0.0))
    assert p.success(start, end) is loose
    assert PROTOCOLS["look-at-strict"].success(start, end) is strict


# --- v-c ----------------------------------------------------------------------------------


def test_vc_starts_are_the_study_grid() -> None:
    cfg, p = StudyConfig(), PROTOCOLS["v-c"]
    starts = p.starts()
    grid = list(cfg.start_poses())
    assert len(starts) == len(grid) == 243
    for s, g in zip(starts, grid, strict=True):
        np.testing.assert_array_equal(s.cMo, cfg.start_pose(g))
    # The first: x = y = -0.2, depth 1.8, turned 25°: 0.2 √2 m and 25° from the goal.
    assert starts[0].translation_m == pytest.approx(0.2 * math.sqrt(2), rel=1e-12)
    assert starts[0].rotation_deg == pytest.approx(25.0, rel=1e-12)
    with pytest.raises(ValueError, match="count must be 243 for v-c"):
        p.starts(10)


@pytest.mark.parametrize(
    "t, r_deg, final_ssd, ok",
    [(9e-4, 0.9, 0.5, True), (9e-4, 0.9, None, True), (9e-4, 0.9, 1.0, False), (1.1e-3, 0.9, 0.5, False)],
)
def test_vc_rule(t: float, r_deg: float, final_ssd: float | None, ok: bool) -> None:
    p = PROTOCOLS["v-c"]
    end = displaced(p.cdMo, (0.0, 0.0, t), (0.0, 0.0, math.radians(r_deg)))
    assert p.success(p.starts()[0].cMo, end, final_ssd) is ok


# --- random-6dof --------------------------------------------------------------------------


def test_random_bins() -> None:
    p = PROTOCOLS["random-6dof"]
    starts = p.starts(40, seed=3)
    for i, (lo, hi) in enumerate(RANDOM_BINS):
        for s in starts[10 * i : 10 * (i + 1)]:
            assert s.label == f"{lo * 100:g}-{hi * 100:g} cm"
            t, r = pose_error(s.cMo, p.cdMo)
            assert lo <= t < hi and s.translation_m == t
            assert lo * 100 <= r < hi * 100 + 1e-9
    with pytest.raises(ValueError, match="multiple of 4"):
        p.starts(6)


# --- visp ---------------------------------------------------------------------------------


def test_visp_starts_scale_the_example() -> None:
    p = PROTOCOLS["visp"]
    base = p.cdMo @ np.linalg.inv(pose_thetau((0.0, 0.0, 1.2), np.radians((15.0, -5.0, 20.0))))
    for s in p.starts(30, seed=5):
        # |θu| = √(15² + 5² + 20²) = √650 = 25.495° for the example's start
        f = s.rotation_deg / math.sqrt(650.0)
        assert 0.5 <= f <= 2.0 and s.label == f"x{f:.3f}"
        cdMc = p.cdMo @ np.linalg.inv(s.cMo)  # measured: 3.3e-16 and 2.2e-16 absolute
        np.testing.assert_allclose(cdMc[:3, 3], f * base[:3, 3], rtol=0, atol=3e-15)
        np.testing.assert_allclose(thetau(cdMc[:3, :3]), f * thetau(base[:3, :3]), rtol=0, atol=3e-15)


def test_visp_rule() -> None:
    p = PROTOCOLS["visp"]
    start, end = p.starts(1)[0].cMo, displaced(p.cdMo, (2.9e-4, 0.0, 0.0), (0.0, 0.0, math.radians(0.016)))
    assert p.success(start, end) and p.success(start, end, 0.15)  # 1e4 / 66000 = 0.1515
    assert not p.success(start, end, 0.16)
    assert not p.success(start, displaced(p.cdMo, (1.2e-3, 0.0, 0.0), (0.0, 0.0, 0.0)))


# --- v-d ----------------------------------------------------------------------------------


def test_vd_starts_in_the_box() -> None:
    p = PROTOCOLS["v-d"]
    assert (p.scene, p.depth, p.dof, p.gain, p.dt) == ("table", 0.5, 4, 0.4, 0.25)
    for s in p.starts(30, seed=2):
        cdMc = p.cdMo @ np.linalg.inv(s.cMo)
        assert np.all(np.abs(cdMc[:3, 3]) <= [0.015, 0.01, 0.08])
        assert cdMc[2, 2] == pytest.approx(1.0) and s.rotation_deg <= 10.0  # about z only


# --- all ----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["look-at", "visp", "random-6dof", "v-d"])
def test_seeded(name: str) -> None:
    p = protocol(name)
    a, b, c = p.starts(8, seed=7), p.starts(8, seed=7), p.starts(8, seed=8)
    assert all(np.array_equal(x.cMo, y.cMo) and x.label == y.label for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x.cMo, y.cMo) for x, y in zip(a, c, strict=True))


def test_errors() -> None:
    with pytest.raises(ValueError, match="protocol must be one of"):
        protocol("look_at")
    p = PROTOCOLS["look-at"]
    with pytest.raises(ValueError, match="count must be >= 1"):
        p.starts(0)
    with pytest.raises(TypeError, match="count must be an integer"):
        p.starts(2.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="seed must be >= 0"):
        p.starts(2, seed=-1)
    with pytest.raises(ValueError, match="cMo_end must be a finite 4x4 pose"):
        p.success(p.cdMo, np.eye(3))
    with pytest.raises(ValueError, match="final_ssd must be >= 0"):
        p.success(p.cdMo, p.cdMo, -1.0)


def test_registry_names() -> None:
    assert set(PROTOCOLS) == {"v-c", "look-at", "look-at-strict", "visp", "random-6dof", "v-d"}
    assert all(p.name == n for n, p in PROTOCOLS.items())
    assert pose_error(PROTOCOLS["v-c"].cdMo, pose((0, 0, 1.8))) == (0.0, 0.0)
