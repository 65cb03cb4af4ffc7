"""Interaction matrices against NumPy transcriptions of eqs. (23) and (28), and the paper's
structural facts."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import photomoments as pm
from reference import L_radial, L_uniform, indices


def moments_of_random_image(order, weight, seed=0):
    cam = pm.Camera.default()
    img = np.random.default_rng(seed).random(cam.shape)
    return pm.MomentEngine(cam, order, weight, warn_border=False).moments(img)


planes = st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(0.1, 5))


def assert_rows_close(L, ref, tol):
    assert L.shape == ref.shape
    scale = np.maximum(np.abs(ref).max(axis=1, keepdims=True), 1e-300)
    err = np.abs(L - ref) / scale
    assert err.max() <= tol, f"worst row {np.unravel_index(err.argmax(), err.shape)}: {err.max():.3g}"


@settings(max_examples=40, deadline=None)
@given(order=st.integers(0, 7), plane=planes, seed=st.integers(0, 1000))
def test_uniform_is_eq23(order, plane, seed):
    m = moments_of_random_image(order + 1, pm.UniformWeight(), seed)
    L = pm.interaction_matrix(m, order, plane, pm.UniformWeight())
    # measured: worst 5.3e-16 of the row's largest entry over 16000 examples (3 x 2000 with
    # moments from the AVX-512, AVX2 and scalar kernels, then 10000 more)
    assert_rows_close(L, L_uniform(m, order, *plane), tol=4e-15)


@settings(max_examples=40, deadline=None)
@given(order=st.integers(0, 7), plane=planes, a=st.floats(0, 5000), seed=st.integers(0, 1000))
def test_radial_is_eq28(order, plane, a, seed):
    w = pm.RadialWeight(a=a)
    m = moments_of_random_image(order + 5, w, seed)
    L = pm.interaction_matrix(m, order, plane, w)
    # measured: worst 3.3e-12 over 16000 examples (as above); larger than eq. (23)'s
    # because the 4a L_w terms (a up to 5000) cancel against each other and against eq. (23)
    assert_rows_close(L, L_radial(m, order, *plane, a), tol=1e-11)


def test_rows_follow_moment_indices():
    assert pm.moment_indices(2) == [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]
    assert pm.moment_indices(3)[6:] == [(3, 0), (2, 1), (1, 2), (0, 3)]
    for order in range(10):
        assert pm.moment_indices(order) == indices(order)
        m = moments_of_random_image(order + 1, pm.UniformWeight())
        assert pm.interaction_matrix(m, order, (0, 0, 1), pm.UniformWeight()).shape == (
            (order + 1) * (order + 2) // 2,
            6,
        )


def test_radial_weight_leaves_wz_column_unchanged():
    w = pm.RadialWeight(a=650)
    m = moments_of_random_image(8, w)
    Lw = pm.interaction_matrix(m, 3, (0.1, -0.2, 0.9), w)
    Lu = pm.interaction_matrix(m, 3, (0.1, -0.2, 0.9), pm.UniformWeight())
    np.testing.assert_array_equal(Lw[:, 5], Lu[:, 5])
    # the other columns do change: measured 0.098 (and >= 87 % of each row's largest entry)
    assert np.abs(Lw[:, :5] - Lu[:, :5]).max() > 0.02
    # Any rotation-symmetric polynomial weight too.
    wp = pm.PolynomialWeight.radial([30.0, 400.0, 1000.0])
    mp = moments_of_random_image(10, wp)
    np.testing.assert_array_equal(
        pm.interaction_matrix(mp, 3, (0.1, -0.2, 0.9), wp)[:, 5],
        pm.interaction_matrix(mp, 3, (0.1, -0.2, 0.9), pm.UniformWeight())[:, 5],
    )


def test_a_zero_is_uwpm_exactly():
    cam = pm.Camera.default()
    img = np.random.default_rng(3).integers(0, 256, cam.shape, dtype=np.uint8)
    mu = pm.MomentEngine(cam, 8, pm.UniformWeight(), warn_border=False).moments(img)
    m0 = pm.MomentEngine(cam, 8, pm.RadialWeight(a=0.0), warn_border=False).moments(img)
    np.testing.assert_array_equal(m0, mu)
    np.testing.assert_array_equal(
        pm.interaction_matrix(m0, 3, (0.2, 0.1, 1.1), pm.RadialWeight(a=0.0)),
        pm.interaction_matrix(mu, 3, (0.2, 0.1, 1.1), pm.UniformWeight()),
    )


def test_polynomial_weight_equals_radial_for_same_polynomial():
    a = 800.0
    wr = pm.RadialWeight(a=a)
    wp = pm.PolynomialWeight.radial([0.0, a])
    m = moments_of_random_image(8, wr)
    # Bit for bit: both weights hand the core the same terms, 800 x^4 + 1600 x^2 y^2 + 800 y^4
    # (the zero r^2 terms are dropped), so the same sums are formed (measured: equal).
    np.testing.assert_array_equal(
        pm.interaction_matrix(m, 3, (0, 0, 1), wp), pm.interaction_matrix(m, 3, (0, 0, 1), wr)
    )


def test_general_polynomial_matches_its_own_transcription():
    """w = exp(-(b x² + c y⁴)): m∇x = -p m_{p-1,q} + 2b m_{p+1,q}, m∇y = -q m_{p,q-1} + 4c m_{p,q+3},
    plugged into eq. (15) by hand."""
    b, c = 7.0, 900.0
    w = pm.PolynomialWeight({(2, 0): b, (0, 4): c})
    m = moments_of_random_image(8, w)  # order 3 + 1 + deg P
    A, B, C = 0.3, -0.1, 1.2
    M = lambda p, q: m[p, q] if p >= 0 and q >= 0 else 0.0  # noqa: E731
    mx = lambda p, q: -p * M(p - 1, q) + 2 * b * M(p + 1, q)  # noqa: E731
    my = lambda p, q: -q * M(p, q - 1) + 4 * c * M(p, q + 3)  # noqa: E731
    ref = np.array(
        [
            [
                A * mx(p + 1, q) + B * mx(p, q + 1) + C * mx(p, q),
                A * my(p + 1, q) + B * my(p, q + 1) + C * my(p, q),
                -A * mx(p + 2, q)
                - B * mx(p + 1, q + 1)
                - C * mx(p + 1, q)
                - A * my(p + 1, q + 1)
                - B * my(p, q + 2)
                - C * my(p, q + 1),
                -mx(p + 1, q + 1) - my(p, q) - my(p, q + 2),
                mx(p, q) + mx(p + 2, q) + my(p + 1, q + 1),
                -mx(p, q + 1) + my(p + 1, q),
            ]
            for p, q in indices(3)
        ]
    )
    # measured 1.8e-14, with the moments of every kernel
    assert_rows_close(pm.interaction_matrix(m, 3, (A, B, C), w), ref, tol=1.5e-13)


@pytest.mark.parametrize(
    "weight,have,order,needed",
    [
        (pm.UniformWeight(), 3, 3, 4),
        (pm.RadialWeight(), 7, 3, 8),
        (pm.RadialWeight(), 8, 4, 9),
        (pm.PolynomialWeight({(2, 0): 1.0}), 4, 3, 6),
    ],
)
def test_missing_orders_name_the_order_needed(weight, have, order, needed):
    m = moments_of_random_image(have, weight)
    with pytest.raises(ValueError, match=f"up to order {needed}"):
        pm.interaction_matrix(m, order, (0, 0, 1), weight)


def test_interaction_order_of_engine():
    cam = pm.Camera.default()
    assert pm.MomentEngine(cam, 8, pm.RadialWeight(a=2500)).interaction_order == 3
    assert pm.MomentEngine(cam, 4, pm.UniformWeight(), warn_border=False).interaction_order == 3
    assert pm.MomentEngine(cam, 4, pm.WeightMap(np.ones(cam.shape))).interaction_order == -1
    assert pm.MomentEngine(cam, 2, pm.RadialWeight(a=2500)).interaction_order == -1


def test_weight_map_has_no_closed_form():
    cam = pm.Camera(8, 6, 10.0, 10.0, 4.0, 3.0)
    wm = pm.WeightMap(np.ones(cam.shape))
    m = pm.MomentEngine(cam, 4, wm).moments(np.ones(cam.shape))
    with pytest.raises(pm.ClosedFormError, match="no closed-form interaction matrix"):
        pm.interaction_matrix(m, 3, (0, 0, 1), wm)


@pytest.mark.parametrize(
    "kwargs,exc,match",
    [
        (dict(m=np.full((5, 5), np.nan)), ValueError, "finite"),
        (dict(m=np.ones((5, 4))), ValueError, "square"),
        (dict(m=np.ones(5)), ValueError, "square"),
        (dict(m=np.array([["a"]])), TypeError, "real numbers"),
        (dict(plane=(0, 0, np.inf)), ValueError, "finite"),
        (dict(plane=(0, 1)), TypeError, "three numbers"),
        (dict(order=-1), ValueError, "order"),
        (dict(order=1.5), TypeError, "integer"),
        (dict(weight="radial"), TypeError, "weight"),
    ],
)
def test_bad_arguments(kwargs, exc, match):
    args = dict(m=np.ones((5, 5)), order=2, plane=(0, 0, 1), weight=pm.UniformWeight())
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        pm.interaction_matrix(**args)
