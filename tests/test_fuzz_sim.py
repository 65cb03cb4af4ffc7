"""Fuzzing the luminance feature, the sensor, the scenes, the calibration, the hybrid law and
the closed loop (tests/test_fuzz.py has the rest, and says how to draw more examples)."""

from __future__ import annotations

import warnings

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import photomoments as pm
from fuzzing import ANY_FLOAT, ANY_NUMBER, CAM, FUZZ, IMAGE, allowed, images


@FUZZ
@given(images(), images(), ANY_NUMBER, st.sampled_from(["5-point", "visp-7-tap", "sobel"]), st.integers(-1, 12))
def test_luminance_feature(desired, current, depth, stencil, border):
    feat, _ = allowed(
        lambda: pm.LuminanceFeature(CAM, depth=depth, stencil=stencil, border=border), ("depth", "stencil", "border")
    )
    if feat is None:
        return
    d, _ = allowed(lambda: feat.measure(desired), IMAGE)
    if d is None:
        return
    c, _ = allowed(lambda: feat.measure(current, reference=d), IMAGE)
    if c is not None:
        out, _ = allowed(lambda: feat.normal_equations(c, d, [(1.0, d, None)]))
        if out is not None:
            H, g, norm = out
            assert np.isfinite(norm) and norm >= 0
            assert H.shape == (6, 6) and g.shape == (6,) and np.isfinite(H).all() and np.isfinite(g).all()


@FUZZ
@given(
    st.dictionaries(
        st.sampled_from(["bits", "noise", "gain", "offset", "flicker", "full_scale", "seed", "occlusion"]),
        ANY_NUMBER,
        max_size=3,
    ),
    images(),
)
def test_sensor(params, img):
    sensor, _ = allowed(lambda: pm.sim.Sensor(**params))
    if sensor is not None:
        out, _ = allowed(lambda: sensor.capture(img, frame=1))
        if out is not None:
            assert out.shape == np.shape(img)


@FUZZ
@given(images(shape=(8, 10)), ANY_NUMBER, st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT))
def test_planar_scene(texture, width, t):
    scene, _ = allowed(lambda: pm.sim.PlanarScene(texture, width), ("texture", "width_m"))
    if scene is None:
        return
    pose, _ = allowed(lambda: pm.sim.pose(t), ("t", "pose", "translation"))
    if pose is not None:
        img, _ = allowed(lambda: scene.render(CAM, pose))
        assert img is None or (img.shape == CAM.shape and np.isfinite(img).all())


@FUZZ
@given(
    hnp.arrays(np.float64, st.tuples(st.integers(1, 4), st.integers(1, 4)), elements=ANY_FLOAT),
    st.tuples(ANY_NUMBER, ANY_NUMBER),
    st.one_of(st.none(), hnp.arrays(np.float64, st.integers(0, 15), elements=ANY_FLOAT)),
)
def test_calibration(K, size, dist):
    calib, _ = allowed(
        lambda: pm.Calibration.from_opencv(K, size, dist),
        ("camera matrix", "image_size", "width", "height", "distortion"),
    )
    if calib is not None:
        assert calib.camera.width >= 1 and (calib.distortion is None or np.isfinite(calib.distortion).all())


@FUZZ
@given(images(), ANY_NUMBER, ANY_NUMBER)
def test_hybrid_servo(current, below, above):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        desired = np.random.default_rng(0).random(CAM.shape)
        moments = pm.Servo(CAM, desired, features="wpm4")
        luminance = pm.Servo(CAM, desired, features="luminance", border=2, dof=4)
    law, _ = allowed(
        lambda: pm.HybridServo(moments, luminance, switch_below=below, switch_back_above=above), ("switch",)
    )
    if law is not None:
        step, _ = allowed(lambda: law.step(current), IMAGE)
        assert step is None or (np.isfinite(step.velocity).all() and (step.status == "ok" or not step.velocity.any()))


@FUZZ
@given(images(shape=(6, 6)), ANY_NUMBER, st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT), ANY_NUMBER)
def test_scene3d(texture, width, t, edge_samples):
    quad, _ = allowed(lambda: pm.sim.Quad(texture, width, pm.sim.pose(t)), ("texture", "width_m", "t", "pose", "oMq"))
    if quad is None:
        return
    scene, _ = allowed(lambda: pm.sim.Scene3D([quad], edge_samples=edge_samples), ("edge_samples", "quad"))
    if scene is not None:
        out, _ = allowed(lambda: scene.render_with_depth(CAM, pm.sim.pose((0, 0, 1.0))))
        if out is not None:
            img, depth = out
            assert img.shape == CAM.shape and np.isfinite(img).all() and not np.isnan(depth).any()


@FUZZ
@given(
    st.one_of(st.integers(-3, 20), ANY_NUMBER.filter(lambda v: not isinstance(v, int) or isinstance(v, bool))),
    ANY_NUMBER,
    ANY_NUMBER,
    st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT),
)
def test_simulate(iterations, dt, threshold, t):
    scene = pm.sim.PlanarScene(np.random.default_rng(1).random((12, 16)), 1.0)
    goal = pm.sim.pose((0, 0, 1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        servo = pm.Servo(CAM, scene.render(CAM, goal), features="wpm4")
    start, _ = allowed(lambda: pm.sim.pose(t), ("t", "pose", "translation"))
    if start is None:
        return
    tr, _ = allowed(
        lambda: pm.sim.simulate(servo, scene, start, goal, iterations=iterations, dt=dt, threshold=threshold),
        ("iterations", "dt", "threshold", "pose", "cMo"),
    )
    if tr is not None:
        assert np.isfinite(tr.velocities).all() and len(tr.velocities) == tr.iterations <= iterations
