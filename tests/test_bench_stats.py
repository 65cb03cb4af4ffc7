"""The benchmark's statistics (app/bench/stats.py) against hand-computed cases, with SciPy as a
cross-check where it is installed (it is no dependency)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from photomoments.app.bench.stats import (
    bootstrap_pooled_rate,
    bootstrap_rate_difference,
    discordant,
    holm,
    mcnemar_exact,
    mcnemar_paired,
    normal_quantile,
    wilson_interval,
)

Z = 1.959963984540054  # Φ⁻¹(0.975)
Z2 = Z * Z  # 3.841458820694124


# --- the normal quantile ------------------------------------------------------------------


@pytest.mark.parametrize(
    "p, x",
    [
        (0.975, 1.959963984540054),
        (0.995, 2.5758293035489004),
        (0.95, 1.6448536269514722),
        (0.999, 3.090232306167813),
        (0.8413447460685429, 1.0),  # Φ(1)
        (0.5, 0.0),
        (0.025, -1.959963984540054),
    ],
)
def test_normal_quantile_known_values(p, x):
    # Measured: within 1.7e-16 relative of these (one ulp); Acklam alone is off by 1e-9.
    assert normal_quantile(p) == pytest.approx(x, rel=1e-15, abs=1e-15)


def test_normal_quantile_is_odd_about_one_half():
    for p in (0.6, 0.9, 0.975, 1 - 1e-12):
        assert normal_quantile(p) == -normal_quantile(1.0 - p)


def test_normal_quantile_against_scipy():
    stats = pytest.importorskip("scipy.stats")
    ps = np.concatenate([np.logspace(-300, -1, 300), np.linspace(0.01, 0.99, 197), 1 - np.logspace(-15, -1, 100)])
    mine = np.array([normal_quantile(p) for p in ps])
    # Measured: 6.4e-16 relative (beyond |x| = 1), absolute below.
    assert np.all(np.abs(mine - stats.norm.ppf(ps)) <= 4e-15 * np.maximum(1.0, np.abs(mine)))


@pytest.mark.parametrize("p", [0.0, 1.0, -0.1, 1.5, math.nan, math.inf])
def test_normal_quantile_refuses_what_is_not_a_probability(p):
    with pytest.raises(ValueError, match="p must"):
        normal_quantile(p)


def test_normal_quantile_refuses_a_bool():
    with pytest.raises(TypeError, match="p must be a real number"):
        normal_quantile(True)


# --- Wilson ---------------------------------------------------------------------------------


def test_wilson_eight_of_ten_by_hand():
    # n = 10, p̂ = 0.8, z²/n = 0.38414588: centre = (0.8 + 0.19207294) / 1.38414588 = 0.71674,
    # half = (1.95996398 / 1.38414588) √(0.8·0.2/10 + 0.38414588/40) = 1.41600 · 0.160011 = 0.22658,
    # so (0.49016, 0.94332).
    low, high = wilson_interval(8, 10)
    assert low == pytest.approx(0.49016, abs=1e-5) and high == pytest.approx(0.94332, abs=1e-5)


def test_wilson_at_the_ends_by_hand():
    # At k = 0 the bounds are 0 and z²/(n + z²); at k = n, n/(n + z²) and 1.
    assert wilson_interval(0, 10) == (0.0, pytest.approx(Z2 / (10 + Z2), rel=1e-14))  # 0.27753
    assert wilson_interval(10, 10) == (pytest.approx(10 / (10 + Z2), rel=1e-14), 1.0)  # 0.72247
    assert wilson_interval(1, 1) == (pytest.approx(1 / (1 + Z2), rel=1e-14), 1.0)  # 0.20655
    assert wilson_interval(0, 1) == (0.0, pytest.approx(Z2 / (1 + Z2), rel=1e-14))  # 0.79345


def test_wilson_other_levels_and_symmetry():
    # 99 %: z = 2.5758293, z² = 6.6348966; 10/10: 10/16.6348966 = 0.60115.
    assert wilson_interval(10, 10, confidence=0.99)[0] == pytest.approx(10 / (10 + 2.5758293035489004**2))
    for k in range(8):
        low, high = wilson_interval(k, 7)
        assert wilson_interval(7 - k, 7) == (pytest.approx(1 - high, abs=1e-15), pytest.approx(1 - low, abs=1e-15))


def test_wilson_against_scipy():
    stats = pytest.importorskip("scipy.stats")
    for n in (1, 2, 5, 13, 40):
        for k in range(n + 1):
            ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
            # Measured: 3.3e-16.
            assert wilson_interval(k, n) == (pytest.approx(ci.low, abs=3e-15), pytest.approx(ci.high, abs=3e-15))


@given(st.integers(1, 5000), st.data())
def test_wilson_holds_the_rate_shrinks_with_n_and_grows_with_k(n, data):
    k = data.draw(st.integers(0, n))
    low, high = wilson_interval(k, n)
    assert 0.0 <= low <= k / n <= high <= 1.0 and low < high
    low2, high2 = wilson_interval(2 * k, 2 * n)  # the same rate, twice the runs
    assert high2 - low2 < high - low
    if k < n:
        up = wilson_interval(k + 1, n)
        assert up[0] > low and up[1] > high


def test_wilson_covers_about_95_percent_where_wald_does_not():
    # The exact coverage P(p ∈ interval(K, n)), K ~ Binomial(n, p), averaged over p in
    # [0.01, 0.99]. Measured: Wilson 0.9543, 0.9527, 0.9511; Wald 0.78, 0.89, 0.93.
    ps = np.linspace(0.01, 0.99, 99)
    for n in (10, 30, 100):
        ks = np.arange(n + 1)
        pmf = np.array([[math.comb(n, k) * p**k * (1 - p) ** (n - k) for k in ks] for p in ps])
        wilson = np.array([wilson_interval(k, n) for k in ks])
        half = Z * np.sqrt(ks / n * (1 - ks / n) / n)
        wald = np.stack([ks / n - half, ks / n + half], axis=1)
        for bounds, near in ((wilson, True), (wald, False)):
            inside = (bounds[None, :, 0] <= ps[:, None]) & (ps[:, None] <= bounds[None, :, 1])
            mean = float(np.mean(np.sum(pmf * inside, axis=1)))
            assert (abs(mean - 0.95) < 0.006) == near, (n, near, mean)


@pytest.mark.parametrize(
    "args, error, message",
    [
        ((0, 0), ValueError, "runs must be >= 1"),
        ((11, 10), ValueError, "converged must be at most runs"),
        ((-1, 10), ValueError, "converged must be >= 0"),
        ((1.0, 10), TypeError, "converged must be an integer"),
        ((1, True), TypeError, "runs must be an integer"),
        ((1, 10, 1.0), ValueError, "confidence must be strictly between"),
        ((1, 10, 0), ValueError, "confidence must be strictly between"),
    ],
)
def test_wilson_refuses_bad_counts(args, error, message):
    with pytest.raises(error, match=message):
        wilson_interval(*args)


def test_wilson_takes_numpy_integers():
    assert wilson_interval(np.int64(8), np.int32(10)) == wilson_interval(8, 10)


# --- McNemar --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "a_only, b_only, p",
    [
        (0, 6, 2 * 0.5**6),  # 0.03125
        (6, 0, 0.03125),
        (3, 3, 1.0),  # 2 · (1 + 6 + 15 + 20)/64 = 84/64, capped
        (1, 5, 2 * (1 + 6) / 64),  # 0.21875
        (2, 10, 2 * (1 + 12 + 66) / 4096),  # 0.0385742...
        (0, 1, 1.0),
        (0, 0, 1.0),  # no discordant pair: nothing against the null
        (0, 5, 0.0625),  # the fewest discordant pairs that can reach 5 %: six
    ],
)
def test_mcnemar_exact_by_hand(a_only, b_only, p):
    assert mcnemar_exact(a_only, b_only) == p


def test_mcnemar_exact_against_scipy_and_far_out():
    stats = pytest.importorskip("scipy.stats")
    for a in range(30):
        for b in range(30):
            if a + b:
                # Measured: 5.6e-16.
                assert mcnemar_exact(a, b) == pytest.approx(stats.binomtest(a, a + b, 0.5).pvalue, abs=5e-15)
    assert mcnemar_exact(0, 3000) == 0.0 and mcnemar_exact(1500, 1500) == 1.0  # no overflow


def test_mcnemar_refuses_negative_counts():
    with pytest.raises(ValueError, match="b_only must be >= 0"):
        mcnemar_exact(1, -1)


def test_paired_outcomes():
    a = [True, True, True, True, True, True, False, False]
    b = [False, False, False, False, False, False, False, True]
    assert discordant(a, b) == (6, 1)
    assert mcnemar_paired(a, b) == 2 * (1 + 7) / 128  # 0.125
    assert mcnemar_paired(np.array(a), np.array(a)) == 1.0
    assert discordant([], []) == (0, 0)


def test_paired_outcomes_refuse_unaligned_or_non_boolean():
    with pytest.raises(ValueError, match="the same starts"):
        discordant([True, False], [True])
    with pytest.raises(TypeError, match="a must be a one-dimensional sequence of booleans"):
        discordant([1, 0], [True, False])
    with pytest.raises(TypeError, match="b must be"):
        discordant([True], [[True]])


# --- Holm -----------------------------------------------------------------------------------


def test_holm_by_hand():
    # Sorted: 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1: 0.02, 0.03, 0.06, 0.04, then the
    # running maximum: 0.02, 0.03, 0.06, 0.06; back in the given order:
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02], abs=1e-17)
    assert holm([0.5, 0.6]) == [1.0, 1.0]  # 2 · 0.5 = 1, and 0.6 raised to it: capped, monotone
    assert holm([0.2]) == [0.2]
    assert holm([]) == []
    assert holm([0.01, 0.01, 0.01]) == pytest.approx([0.03, 0.03, 0.03])


@given(st.lists(st.floats(0.0, 1.0), max_size=30))
def test_holm_is_monotone_at_least_the_raw_value_and_at_most_one(ps):
    adjusted = holm(ps)
    for p, q in zip(ps, adjusted, strict=True):
        assert p <= q <= min(1.0, len(ps) * p)
    order = np.argsort(ps, kind="stable")
    assert all(adjusted[i] <= adjusted[j] for i, j in itertools.pairwise(order))


def test_holm_refuses_what_is_not_a_p_value():
    with pytest.raises(ValueError, match=r"pvalues\[1\] = 1.5"):
        holm([0.1, 1.5])
    with pytest.raises(ValueError, match=r"pvalues\[0\] must be finite"):
        holm([math.nan])


# --- the bootstraps over scenes -------------------------------------------------------------


def test_bootstrap_is_deterministic_for_a_seed():
    scenes = [(3, 11), (9, 13), (5, 7), (10, 17), (0, 9), (4, 5)]  # unequal runs: many rates
    first = bootstrap_pooled_rate(scenes, seed=7, resamples=2000)
    assert bootstrap_pooled_rate(scenes, seed=7, resamples=2000) == first
    assert bootstrap_pooled_rate(scenes, seed=8, resamples=2000) != first
    assert first[0] == 31 / 62


def test_bootstrap_collapses_when_every_scene_has_the_same_rate():
    assert bootstrap_pooled_rate([(5, 10), (5, 10), (5, 10)]) == (0.5, 0.5, 0.5)
    assert bootstrap_pooled_rate([(1, 2), (9, 18)]) == (0.5, 0.5, 0.5)  # unequal runs, one rate


def test_bootstrap_pools_runs_not_rates_and_two_scenes_by_hand():
    # (0, 10) and (10, 10): a resample has 0, 1 or 2 of the good scene (1/4, 1/2, 1/4), rate 0,
    # 1/2 or 1, so the 2.5 % and 97.5 % percentiles are 0 and 1.
    assert bootstrap_pooled_rate([(0, 10), (10, 10)]) == (0.5, 0.0, 1.0)
    assert bootstrap_pooled_rate([(0, 10), (30, 30)])[0] == 0.75  # 30/40, not the mean rate 0.5


def test_bootstrap_is_wider_than_a_pooled_wilson_when_scenes_differ():
    # Ten scenes of 20 starts, all or nothing in turn: 100 of 200. Pooled Wilson: (0.431, 0.569),
    # as if the 200 starts were independent; the scenes' rate is Binomial(10, 1/2)/10, whose
    # 95 % range is (0.2, 0.8).
    rate, low, high = bootstrap_pooled_rate([(0, 20), (20, 20)] * 5)
    wl, wh = wilson_interval(100, 200)
    assert rate == 0.5 and (low, high) == (0.2, 0.8)
    assert high - low > 4 * (wh - wl)


def test_bootstrap_of_a_paired_difference():
    # A 4 of 10 ahead in each scene: the difference cannot vary with the scenes drawn.
    assert bootstrap_rate_difference([(8, 4, 10), (6, 2, 10), (5, 1, 10)]) == pytest.approx((0.4, 0.4, 0.4))
    diff, low, high = bootstrap_rate_difference([(10, 0, 10), (0, 10, 10)])  # as the two-scene case
    assert (diff, low, high) == (0.0, -1.0, 1.0)
    d, lo, hi = bootstrap_rate_difference([(9, 2, 10), (8, 3, 10), (10, 6, 10), (7, 7, 10)], seed=3)
    assert d == pytest.approx(0.4) and lo < d < hi and lo >= 0.0  # every scene A >= B


@pytest.mark.parametrize(
    "scenes, message",
    [
        ([(5, 10)], "at least 2 scenes, got 1"),
        ([], "per_scene must be a sequence of 2-tuples"),
        ([(5, 10, 3), (1, 2, 3)], "per_scene must be a sequence of 2-tuples"),
        ([(5, 10), (0, 0)], "runs >= 1"),
        ([(5, 10), (3, 2)], "converged <= runs"),
        ([(5, 10), (-1, 2)], "converged <= runs"),
    ],
)
def test_bootstrap_refuses_bad_scenes(scenes, message):
    with pytest.raises(ValueError, match=message):
        bootstrap_pooled_rate(scenes)


def test_bootstrap_refuses_bad_options():
    with pytest.raises(ValueError, match="resamples must be >= 1"):
        bootstrap_pooled_rate([(1, 2), (2, 2)], resamples=0)
    with pytest.raises(TypeError, match="seed must be an integer"):
        bootstrap_pooled_rate([(1, 2), (2, 2)], seed=1.5)
    with pytest.raises(ValueError, match="confidence"):
        bootstrap_pooled_rate([(1, 2), (2, 2)], confidence=95)
    with pytest.raises(ValueError, match="per_scene must be a sequence of 3-tuples"):
        bootstrap_rate_difference([(1, 2), (2, 2)])
