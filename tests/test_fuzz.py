"""Fuzzing the public surface with hypothesis: random shapes, dtypes, values and parameters.
The only outcomes allowed are a correct result (finite, of the right shape) or a ValueError /
TypeError with a message; never a crash, a panic across the FFI, another exception or a NaN
velocity. CI runs a bounded number of examples; more with

    PHOTOMOMENTS_FUZZ_EXAMPLES=2000 python -m pytest tests/test_fuzz.py
"""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import photomoments as pm

EXAMPLES = int(os.environ.get("PHOTOMOMENTS_FUZZ_EXAMPLES", "40"))
# The same examples in every ordinary run (CI must not pass or fail by the draw); a longer run
# set by the variable draws new ones each time.
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize="PHOTOMOMENTS_FUZZ_EXAMPLES" not in os.environ,
    database=None,
)
CAM = pm.Camera(24, 18, 30.0, 30.0, 11.5, 8.5)  # small: many examples per second

# Numbers from the ordinary to the absurd.
ANY_FLOAT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5e-324, 1e-308, 1e300, -1e300, 1.0, -1.0]),
)
ANY_NUMBER = st.one_of(ANY_FLOAT, st.integers(-(2**70), 2**70), st.booleans(), st.none(), st.text(max_size=3))
DTYPES = st.sampled_from(
    [
        np.uint8,
        np.uint16,
        np.float32,
        np.float64,
        np.bool_,
        np.int8,
        np.int64,
        np.complex128,
        np.float16,
        object,
        np.dtype(">f8"),
        np.dtype(">u2"),
    ]
)


IMAGE = ("image", "stack", "shape", "dtype", "frame", "texture", "pixel")


def allowed(call, names=()):
    """Run `call`; a ValueError or TypeError is an allowed answer when its message names one
    of `names` (the arguments of the call; any message if none are given)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return call(), None
    except (ValueError, TypeError) as e:
        msg = str(e)
        if not msg or (names and not any(n in msg for n in names)):
            pytest.fail(f"{type(e).__name__} that names none of {names}: {msg!r}")
        return None, e


@st.composite
def images(draw, shape=CAM.shape):
    """Arrays of the camera's shape (mostly) or another, any dtype, any values, maybe strided."""
    dtype = draw(DTYPES)
    shp = shape if draw(st.booleans()) else draw(hnp.array_shapes(min_dims=0, max_dims=4, min_side=0, max_side=30))
    if np.dtype(dtype) == np.dtype(object):
        return np.full(shp, draw(ANY_NUMBER), dtype=object)
    elems = None
    if np.dtype(dtype).kind == "f":
        elems = st.floats(allow_nan=True, allow_infinity=True, width=min(64, 8 * np.dtype(dtype).itemsize))
    arr = draw(hnp.arrays(dtype, shp, elements=elems))
    if arr.ndim == 2 and arr.shape == shape and draw(st.booleans()):  # a strided view of a bigger one
        big = np.zeros((shape[0], 2 * shape[1]), dtype=arr.dtype)
        big[:, ::2] = arr
        arr = big[:, ::2]
    return arr


@FUZZ
@given(st.tuples(ANY_NUMBER, ANY_NUMBER, ANY_NUMBER, ANY_NUMBER, ANY_NUMBER, ANY_NUMBER))
def test_camera(params):
    cam, _ = allowed(lambda: pm.Camera(*params), ("width", "height", "px", "py", "u0", "v0"))
    if cam is not None and cam.width * cam.height <= 10**6:  # a valid 16384 x 16384 grid is 2 GiB
        x, y = cam.grid()
        assert x.shape == (cam.height, cam.width) and np.isfinite(x).all() and np.isfinite(y).all()


@FUZZ
@given(ANY_NUMBER, ANY_NUMBER)
def test_radial_weight(a, k):
    w, _ = allowed(lambda: pm.RadialWeight(a, k), ("a ", "a must", "k "))
    if w is not None:
        leak, _ = allowed(lambda: w.border_leak(CAM))
        assert leak is None or 0 <= leak <= 1


@FUZZ
@given(st.dictionaries(st.tuples(st.integers(-2, 9), st.integers(-2, 9)), ANY_FLOAT, max_size=4), ANY_NUMBER)
def test_polynomial_weight(terms, k):
    allowed(lambda: pm.PolynomialWeight(terms, k), ("term", "exponent", "coefficient", "k ", "weight"))


@FUZZ
@given(images())
def test_weight_map(arr):
    w, _ = allowed(lambda: pm.WeightMap(arr), ("weight map",))
    if w is not None:
        allowed(lambda: pm.MomentEngine(CAM, 3, w).moments(np.ones(CAM.shape)))


@FUZZ
@given(images(), st.integers(-2, 14), st.sampled_from(["uniform", "radial", "poly"]))
def test_moments(img, order, kind):
    weight = {
        "uniform": pm.UniformWeight(),
        "radial": pm.RadialWeight(2500.0),
        "poly": pm.PolynomialWeight({(2, 0): 3.0}),
    }
    engine, _ = allowed(lambda: pm.MomentEngine(CAM, order, weight[kind]), ("order",))
    if engine is None:
        return
    m, _ = allowed(lambda: engine.moments(img), IMAGE)
    if m is not None:
        assert m.shape == (order + 1, order + 1) and np.isfinite(m).all()


@FUZZ
@given(
    hnp.arrays(np.float64, st.tuples(st.integers(0, 12), st.integers(0, 12)), elements=ANY_FLOAT),
    st.integers(-1, 6),
    st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT),
)
def test_interaction_matrix(m, order, plane):
    L, _ = allowed(
        lambda: pm.interaction_matrix(m, order, plane, pm.RadialWeight(650.0)),
        ("moments", "order", "plane", "overflows"),
    )
    if L is not None:
        assert L.ndim == 2 and L.shape[1] == 6 and np.isfinite(L).all()


@FUZZ
@given(images(), images(), st.sampled_from(["wpm4", "wpm6", "uwpm4", "uwpm6", "luminance"]), ANY_NUMBER)
def test_servo_step(desired, current, features, depth):
    servo, _ = allowed(
        lambda: pm.Servo(CAM, desired, features=features, depth=depth, border=2 if features == "luminance" else None)
    )
    if servo is None:
        return
    step, _ = allowed(lambda: servo.step(current), IMAGE)
    if step is not None:
        assert step.velocity.shape == (6,) and np.isfinite(step.velocity).all()  # never a NaN velocity
        assert step.status in set(pm.Status)
        assert step.status == "ok" or not step.velocity.any()  # a failed step commands no motion


@FUZZ
@given(images(), st.sampled_from([4, 6]), ANY_NUMBER, st.sampled_from(["auto", "paper", 0.3, -1.0, "far"]))
def test_moment_features(img, dof, depth, shift):
    feat, _ = allowed(lambda: pm.MomentFeatures(CAM, dof=dof, depth=depth, shift=shift, weight=pm.RadialWeight(2500.0)))
    if feat is None:
        return
    try:
        meas, _ = allowed(lambda: feat.measure(img))
    except pm.TargetLost:  # nothing in view: an explicit, documented outcome
        return
    if meas is not None:
        assert meas.s.shape == (dof,) and np.isfinite(meas.s).all()
        L, _ = allowed(lambda: feat.interaction(meas))
        assert L is None or (L.shape == (dof, 6) and np.isfinite(L).all())


@pytest.mark.parametrize("bad", [np.zeros((0, 0)), np.zeros(CAM.shape, dtype=complex), np.zeros((*CAM.shape, 3))])
def test_a_few_fixed_bad_images_name_the_problem(bad):
    _, err = allowed(lambda: pm.MomentEngine(CAM, 3, pm.UniformWeight()).moments(bad))
    assert err is not None and any(w in str(err) for w in ("image", "dtype", "colour", "empty"))


def test_what_the_fuzzing_found_stays_fixed():
    # Each was a silent wrong answer or a numpy crash before the check that now names it.
    with pytest.raises(ValueError, match="width must be at most 16384"):
        pm.Camera(2**60, 1, 1.0, 1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"depth \(Z\*\) must be between"):
        pm.MomentFeatures(CAM, depth=1.75e249)  # its L overflowed to inf
    img = np.zeros(CAM.shape)
    img[0, 1], img[9, 6] = 1.0, 5e-324  # a bright pixel and a denormal: r_P1 = 0/0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pm.BorderLeakWarning)
        feature = pm.MomentFeatures(CAM, dof=6, weight=pm.RadialWeight(2500.0))
    with pytest.raises(ValueError, match=r"desired image's features are undefined \(rP1\)"):
        feature.measure(img)
    m = np.full((6, 6), 3.15e130)
    with pytest.raises(ValueError, match="overflows"):
        pm.interaction_matrix(m, 0, (1e180, 1e180, 1e180), pm.RadialWeight(650.0))


@FUZZ
@given(st.lists(images(), min_size=0, max_size=3), st.sampled_from([0, 2, 8]))
def test_moments_batch(imgs, order):
    engine = pm.MomentEngine(CAM, order, pm.RadialWeight(2500.0))
    stack = np.array(imgs) if imgs and len({(a.shape, a.dtype) for a in imgs}) == 1 else np.zeros((0, *CAM.shape))
    ms, _ = allowed(lambda: engine.moments_batch(stack), IMAGE)
    if ms is not None:
        assert ms.shape == (len(stack), order + 1, order + 1) and np.isfinite(ms).all()


@FUZZ
@given(
    hnp.arrays(np.float64, st.tuples(st.integers(0, 6), st.integers(0, 6)), elements=ANY_FLOAT), ANY_NUMBER, ANY_NUMBER
)
def test_feature_functions(m, m00_star, z_star):
    for fn in (pm.scara_features, pm.six_dof_features):
        f, _ = allowed(lambda fn=fn: fn(m, m00_star, z_star))
        if f is not None:
            assert f.s.shape == (len(f.names),) and f.ds_dm.shape == (len(f.names), 10)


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
