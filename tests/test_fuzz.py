"""Fuzzing the public surface with hypothesis: random shapes, dtypes, values and parameters.
The only outcomes allowed are a correct result (finite, of the right shape) or a ValueError /
TypeError with a message; never a crash, a panic across the FFI, another exception or a NaN
velocity. CI runs a bounded number of examples; more with

    PHOTOMOMENTS_FUZZ_EXAMPLES=2000 python -m pytest tests/test_fuzz.py tests/test_fuzz_sim.py
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import photomoments as pm
from fuzzing import ANY_FLOAT, ANY_NUMBER, CAM, FUZZ, IMAGE, allowed, images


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


POINT_DTYPES = st.sampled_from([np.float64, np.float32, np.int64, np.bool_, np.complex128, object])


@st.composite
def point_arrays(draw):
    """Arrays meant as (N, 2) points, of any shape, dtype and value."""
    dtype = draw(POINT_DTYPES)
    shape = draw(
        st.one_of(st.tuples(st.integers(0, 6), st.just(2)), hnp.array_shapes(min_dims=0, max_dims=3, max_side=4))
    )
    if dtype is object:
        return np.full(shape, draw(ANY_NUMBER), dtype=object)
    return draw(hnp.arrays(dtype, shape, elements=ANY_FLOAT if dtype == np.float64 else None))


@FUZZ
@given(point_arrays(), st.one_of(st.none(), point_arrays()), st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT))
def test_points(xy, masses, plane):
    masses = None if masses is None else masses.reshape(-1)[: len(np.atleast_1d(xy))]
    engine = pm.MomentEngine(CAM, 3, pm.RadialWeight(2500.0))
    names = ("xy", "masses", "overflow", "plane", "finite at every point")
    m, _ = allowed(lambda: engine.moments_of_points(xy, masses), names)
    assert m is None or (m.shape == (4, 4) and np.isfinite(m).all())
    L, _ = allowed(lambda: engine.interaction_of_points(xy, plane, masses), names)
    assert L is None or (L.shape == (10, 6) and np.isfinite(L).all())
    feature = pm.PointMomentFeatures(CAM, units="normalized")
    # TargetLost (no mass or no extent) is a ValueError that says so: allowed
    d, _ = allowed(lambda: feature.measure(xy), (*names, "features are undefined", "no extent"))
    if d is not None:
        assert np.isfinite(d.s).all()
        L, _ = allowed(lambda: feature.interaction(d, plane), names)
        assert L is None or (L.shape == (6, 6) and np.isfinite(L).all())
