"""One run of the V-C study, and the rules that name its outcome."""

from __future__ import annotations

import functools
import math
import warnings
from typing import Any

import numpy as np

from ... import sim
from ...camera import Camera
from ...features import LuminanceFeature, MomentFeatures, VisualFeature
from ...image import load_image
from ...scenes import scene as bundled_scene
from ...servo import Servo, Status
from ...weights import BorderLeakWarning, RadialWeight, UniformWeight
from ..runner import number, ssd
from .config import StudyConfig

#: The keys of one row of the study (rows.jsonl, rows.csv).
ROW_FIELDS = (
    "method",
    "x",
    "y",
    "depth",
    "iterations",
    "converged",
    "outcome",
    "status",
    "final_error_norm",
    "final_ssd",
    "translation_error_m",
    "rotation_error_deg",
)


SceneKey = tuple[str | None, str, float | None, float, str]


def scene_key(cfg: StudyConfig) -> SceneKey:
    """What the study's scene depends on."""
    return (cfg.texture_path, cfg.scene, cfg.plane_width, cfg.blur, cfg.renderer)


@functools.lru_cache(maxsize=4)
def study_scene(key: SceneKey) -> sim.PlanarScene:
    """The study's scene (cached per process: every run of a study renders the same one)."""
    texture_path, scene, plane_width, blur, renderer = key
    if texture_path:
        tex = load_image(texture_path).astype(np.float32)
        tex /= max(float(tex.max()), 1.0)
        assert plane_width is not None  # StudyConfig checks it
        return sim.PlanarScene(tex, plane_width, blur=blur, renderer=renderer)
    return bundled_scene(scene, blur=blur, renderer=renderer)


def scene_of(cfg: StudyConfig) -> sim.PlanarScene:
    return study_scene(scene_key(cfg))


@functools.lru_cache(maxsize=8)
def _desired(key: SceneKey, depth: float, sensor: str) -> np.ndarray:
    img = study_scene(key).render(Camera.default(), sim.pose((0, 0, depth)))
    img = sim.sensor(sensor).capture(img, frame=0)
    img.setflags(write=False)
    return img


def desired_image(cfg: StudyConfig, *, sensed: bool = True) -> np.ndarray:
    """The image at the desired pose (cached per process, read-only), through the study's
    sensor (`sensed`) or exact (the SSD criterion compares exact images)."""
    return _desired(scene_key(cfg), cfg.desired_depth, cfg.sensor if sensed else "exact")


def method_feature(cfg: StudyConfig, method: str, camera: Camera) -> VisualFeature:
    """The feature a study method servos on, at the study's dof and desired depth."""
    z = cfg.desired_depth
    if method == "luminance":
        return LuminanceFeature(camera, dof=4 if cfg.dof == 4 else 6, depth=z)
    weight = RadialWeight(cfg.a) if method == "wpm" else UniformWeight()
    with warnings.catch_warnings():  # a = 650 leaks on the border, and UWPM always does: known
        warnings.simplefilter("ignore", BorderLeakWarning)
        return MomentFeatures(camera, dof=4 if cfg.dof == 4 else 6, weight=weight, depth=z)


def study_run(cfg: StudyConfig, method: str, start_xyz: tuple[float, float, float]) -> dict[str, Any]:
    """One run of the study: from the start (x, y, depth) turned by the rotation about the
    optical axis, with L̂ = L_s(s*, Ẑ*). Returns the row (ROW_FIELDS)."""
    cam = Camera.default()
    scene = scene_of(cfg)
    cdMo = sim.pose((0, 0, cfg.desired_depth))
    x, y, z = start_xyz
    cMo = sim.pose((x, y, z), (0, 0, cfg.rotation_deg))
    servo = Servo(method_feature(cfg, method, cam), desired_image(cfg), interaction="desired", gain=cfg.gain)
    has_features = method != "luminance"
    threshold = cfg.threshold if has_features else 0.0  # luminance: the SSD and pose criteria decide
    limits = sim.VISP_VELOCITY_LIMITS if cfg.velocity_limits else None
    sensor = None if cfg.sensor == "exact" else sim.sensor(cfg.sensor)
    tr = sim.simulate(
        servo,
        scene,
        cMo,
        cdMo,
        iterations=cfg.iterations,
        dt=cfg.dt,
        threshold=threshold,
        true_depth=False,
        sensor=sensor,
        velocity_limits=limits,
    )
    ok_status = tr.status not in (Status.LEFT_SCENE, Status.LOST, None)
    # The SSD criterion compares exact images, whatever the sensor the servo saw.
    final_ssd = ssd(scene.render(cam, tr.poses[-1]), desired_image(cfg, sensed=False)) if ok_status else math.inf
    t_err, r_err = tr.final_translation_error, tr.final_rotation_error_deg
    outcome = classify(
        cfg, ok_status, has_features and tr.converged, final_ssd, t_err, r_err, has_features=has_features
    )
    return dict(
        method=method,
        x=x,
        y=y,
        depth=z,
        iterations=tr.iterations,
        converged=outcome == "converged",
        outcome=outcome,
        status=str(tr.status or "none"),
        final_error_norm=number(tr.error_norms[-1]) if len(tr.error_norms) else None,
        final_ssd=number(final_ssd),
        translation_error_m=number(t_err),
        rotation_error_deg=number(r_err),
    )


def classify(
    cfg: StudyConfig,
    ok_status: bool,
    features_converged: bool,
    final_ssd: float,
    t_err: float,
    r_err: float,
    has_features: bool = True,
) -> str:
    """The outcome of one run: "converged" (the paper's criterion: ‖e‖ below the threshold,
    SSD below ssd_max, and, as the paper reports for its converged runs, the pose within
    t_max_m and r_max_deg); "above-threshold" (at the pose by SSD and pose error, but ‖e‖
    stayed above the threshold); "wrong-equilibrium" (the features, or for luminance the
    images, agree but the pose does not); "failed" (anything else: diverged, left the scene,
    still on its way). Luminance has no feature threshold: the SSD and pose decide."""
    at_pose = ok_status and final_ssd < cfg.ssd_max and t_err < cfg.t_max_m and r_err < cfg.r_max_deg
    if at_pose and (features_converged or not has_features):
        return "converged"
    if at_pose:
        return "above-threshold"
    if ok_status and (features_converged or final_ssd < cfg.ssd_max):
        return "wrong-equilibrium"
    return "failed"


def check_scene_fills_view(cfg: StudyConfig) -> None:
    """A ValueError if the plane does not fill the view at the farthest starts."""
    cam = Camera.default()
    scene = scene_of(cfg)
    probe = sim.PlanarScene(np.ones_like(scene.texture), scene.width_m, background=0.0)
    for z in (max(cfg.depths), cfg.desired_depth):
        for x in (-cfg.span, cfg.span):
            for y in (-cfg.span, cfg.span):
                img = probe.render(cam, sim.pose((x, y, z), (0, 0, cfg.rotation_deg)))
                if img.min() < 0.5:
                    raise ValueError(
                        f"the plane ({scene.width_m:g} m wide) does not fill the view from "
                        f"(x, y, depth) = ({x:g}, {y:g}, {z:g}) m: make it wider, or let its "
                        "black surround in (surround)"
                    )
