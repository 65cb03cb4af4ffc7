"""The benchmark's scene registry (app/bench/scenes.py): every scene installed here loads, has
texture and fills the view; each entry has its licence and source; the split is the seeded
draw and balanced. The scikit-image scenes skip without the extra bench, ViSP's without
visp-images-data."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from photomoments import sim
from photomoments.app import bench
from photomoments.app import scenes as bundled
from photomoments.app.bench import scene_entry
from photomoments.app.bench import scenes as bench_scenes
from photomoments.app.study.config import StudyConfig
from photomoments.camera import Camera

HAS_SKIMAGE = importlib.util.find_spec("skimage") is not None
NO_SKIMAGE = "scikit-image is not installed: pip install '.[bench]' to test its scenes"
needs_skimage = pytest.mark.skipif(not HAS_SKIMAGE, reason=NO_SKIMAGE)

#: The desired image's standard deviation (grey levels in [0, 1]) must exceed this. Measured
#: (exact renderer, default camera, 1.8 m): 0.046 for retina, the lowest; 0.09 to 0.29 for the
#: others (tools/bench_scenes_sheet.py prints them).
MIN_STD = 0.03

#: scikit-image's function for each of its scenes (the registry reads the files directly).
SKIMAGE_FUNCTIONS = {
    "astronaut": "astronaut",
    "brick": "brick",
    "camera": "camera",
    "chelsea": "chelsea",
    "clock": "clock",
    "coffee": "coffee",
    "coins": "coins",
    "grass": "grass",
    "gravel": "gravel",
    "hubble": "hubble_deep_field",
    "ihc": "immunohistochemistry",
    "retina": "retina",
    "rocket": "rocket",
}


def scene_params(origin: str | None = None) -> list[object]:
    """The registry's names as parameters, skipped where their source is not installed (a
    scikit-image scene whose file is missing from an installed scikit-image fails instead)."""
    out: list[object] = []
    for entry in bench.SCENES.values():
        if origin is not None and entry.origin != origin:
            continue
        marks: list[pytest.MarkDecorator] = []
        if entry.origin == "scikit-image" and not HAS_SKIMAGE:
            marks.append(pytest.mark.skip(reason=NO_SKIMAGE))
        elif entry.origin == "visp-images-data" and not entry.available:
            marks.append(pytest.mark.skip(reason=f"ViSP's images are not installed: {entry.unavailable()}"))
        out.append(pytest.param(entry.name, marks=marks, id=entry.name))
    return out


def vc_poses(cfg: StudyConfig) -> list[np.ndarray]:
    """The desired pose and the corners of the V-C study's grid (check_scene_fills_view's)."""
    corners = [
        sim.pose((x, y, z), (0, 0, cfg.rotation_deg))
        for z in (max(cfg.depths), cfg.desired_depth)
        for x in (-cfg.span, cfg.span)
        for y in (-cfg.span, cfg.span)
    ]
    return [sim.pose((0, 0, cfg.desired_depth)), *corners]


@pytest.mark.parametrize("name", scene_params())
def test_every_installed_scene_loads_has_texture_and_fills_the_view(name: str) -> None:
    entry = bench.bench_scene(name)
    tex = entry.texture()
    assert tex.ndim == 2 and tex.dtype == np.float32 and min(tex.shape) >= 300, (name, tex.shape, tex.dtype)
    assert np.isfinite(tex).all() and 0.0 <= tex.min() < tex.max() <= 1.0, name
    if entry.kind == "photograph":  # 3.2 m across the shorter side (the module's rule)
        h, w = tex.shape
        assert entry.width_m == round(bench_scenes.SHORTER_SIDE_M * max(1.0, w / h), 2), (name, w, h)
    cam, cfg = Camera.default(), StudyConfig()
    assert cfg.desired_depth == bench_scenes.DESIRED_DEPTH
    scene = bench.build_scene(name)
    assert isinstance(scene, sim.PlanarScene) and scene.width_m == entry.width_m
    desired = scene.render(cam, sim.pose((0, 0, bench_scenes.DESIRED_DEPTH)))
    assert float(desired.std()) > MIN_STD, (name, float(desired.std()))
    probe = sim.PlanarScene(np.ones_like(tex), entry.width_m, background=0.0)
    for cMo in vc_poses(cfg):
        assert probe.render(cam, cMo).min() >= 0.5, (name, cMo[:3, 3])


@needs_skimage
@pytest.mark.parametrize("name", scene_params("scikit-image"))
def test_the_scikit_image_scenes_are_its_offline_samples(name: str) -> None:
    """The file read is the one `skimage.data` loads from its wheel, and its grey levels are
    OpenCV's BT.601 conversion of the RGB that `skimage.data` gives, exactly."""
    import cv2
    import skimage.data

    entry = bench.bench_scene(name)
    assert entry.path().parent == scene_entry._folder("scikit-image")
    rgb = np.asarray(getattr(skimage.data, SKIMAGE_FUNCTIONS[name])())
    grey = rgb if rgb.ndim == 2 else cv2.cvtColor(rgb[..., :3], cv2.COLOR_RGB2GRAY)
    np.testing.assert_array_equal(np.round(entry.texture() * 255).astype(np.uint8), grey)


def test_the_scenes_shared_with_the_bundled_registry_have_its_pixels() -> None:
    """hopper's grey is OpenCV's BT.601 of the decoded RGB; the study's photo is libjpeg's Y
    (cv2.IMREAD_GRAYSCALE): measured, they differ by up to 13 levels on 1.7 % of the pixels."""
    levels = np.abs(bench.bench_scene("hopper").texture() - bundled.photograph()) * 255
    assert levels.max() < 13.5 and (levels > 0.5).mean() < 0.02, (levels.max(), (levels > 0.5).mean())
    np.testing.assert_array_equal(bench.bench_scene("blocks").texture(), bundled.polygon_blocks())
    if bench.bench_scene("klimt").available:
        np.testing.assert_array_equal(bench.bench_scene("klimt").texture(), bundled.visp_klimt())


@needs_skimage
def test_at_least_12_photographs_are_available_with_the_extra() -> None:
    photos = [s.name for s in bench.available_scenes("photograph")]
    assert len(photos) >= 12, (photos, bench.unavailable_scenes())
    assert {s.name for s in bench.available_scenes("procedural")} == {"blocks", "texture"}


def test_every_entry_has_a_licence_a_source_and_its_texture() -> None:
    assert len(bench.SCENES) >= 14
    for entry in bench.SCENES.values():
        assert entry.licence.strip() and entry.source.strip(), entry.name
        assert entry.kind in bench_scenes.KIND.choices and entry.origin in bench_scenes.ORIGIN.choices
        assert entry.width_m > 0
        assert (entry.kind == "procedural") == (entry.origin == "photomoments") == (entry.make is not None)
        assert (entry.file != "") == (entry.make is None), entry.name


def test_the_split_is_the_seeded_draw_and_balanced() -> None:
    drawn = bench.draw_split(bench.SPLIT_SEED)
    assert drawn == {"tuning": bench.TUNING, "held-out": bench.HELD_OUT}
    assert bench.split("tuning") == bench.TUNING and bench.split("held-out") == bench.HELD_OUT
    tuning, held = set(bench.TUNING), set(bench.HELD_OUT)
    assert not tuning & held and tuning | held == set(bench.SCENES)
    assert abs(len(tuning) - len(held)) <= 1
    for origin in bench_scenes.ORIGIN.choices:
        names = {s.name for s in bench.SCENES.values() if s.origin == origin}
        assert abs(len(names & tuning) - len(names & held)) <= 1, origin
    assert bench.draw_split(1) != drawn  # the seed decides it
    with pytest.raises(ValueError, match="half must be one of tuning, held-out"):
        bench.split("test")  # type: ignore[arg-type]


def test_bad_names_and_missing_sources_say_what_to_do(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"scene must be one of hopper, astronaut, .*, texture, got 'lena'"):
        bench.bench_scene("lena")
    assert bench.bench_scene("photo").name == "hopper"  # the study's name for it
    with pytest.raises(ValueError, match="kind must be one of photograph, procedural"):
        bench.available_scenes("photo")  # type: ignore[arg-type]
    monkeypatch.setenv("PHOTOMOMENTS_VISP_IMAGES", str(tmp_path))
    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda n, *a: None if n == "skimage" else find_spec(n, *a))
    missing = bench.unavailable_scenes()
    assert set(missing) == {s.name for s in bench.SCENES.values() if s.origin in ("scikit-image", "visp-images-data")}
    assert "pip install 'photomoments[bench]'" in missing["camera"]
    assert "apt-get install visp-images-data" in missing["solvay"]
    with pytest.raises(bench.SceneUnavailable, match=r"scikit-image is not installed: install the extra bench"):
        bench.build_scene("astronaut")
    with pytest.raises(bench.SceneUnavailable, match=r"needs .*Klimt.pgm, which is not there"):
        bench.bench_scene("klimt").texture()
    assert [s.name for s in bench.available_scenes()] == ["hopper", "blocks", "texture"]


def test_a_users_file_is_a_scene(tmp_path):
    import cv2

    from photomoments.app.bench.scenes import file_scene

    image = (np.arange(48 * 64).reshape(48, 64) % 251).astype(np.uint8)
    cv2.imwrite(str(tmp_path / "wall.png"), image)
    name = file_scene(tmp_path / "wall.png", 2.5)
    assert name == f"file:{(tmp_path / 'wall.png').resolve()}@2.5"
    entry = bench_scenes.bench_scene(name)
    assert entry.width_m == 2.5 and entry.origin == "file" and entry.name == name
    np.testing.assert_array_equal(entry.texture(), image.astype(np.float32) / np.float32(255.0))
    assert entry.build().width_m == 2.5
    assert name not in bench_scenes.TUNING + bench_scenes.HELD_OUT


def test_a_users_bad_file_is_named(tmp_path):
    from photomoments.app.bench.scenes import file_scene

    (tmp_path / "notes.png").write_text("not an image")
    with pytest.raises(ValueError, match="plane_width"):
        file_scene(tmp_path / "notes.png", -1.0)
    with pytest.raises(ValueError, match="there is no file"):
        file_scene(tmp_path / "missing.png", 1.0)
    with pytest.raises(bench_scenes.SceneUnavailable, match="cannot decode"):
        file_scene(tmp_path / "notes.png", 1.0)
    for bad in ("file:wall.png", "file:@2", "file:wall.png@nan", "file:wall.png@-2"):
        with pytest.raises(ValueError, match="file:PATH@WIDTH"):
            bench_scenes.bench_scene(bad)
