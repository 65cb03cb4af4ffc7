"""The benchmark's statistics (app/bench/stats.py) against hand-computed cases, with SciPy as a
cross-check where it is installed (it is no dependency)."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from photomoments.app.bench import (
    cell_summary,
    paired_comparisons,
    pooled_summary,
    summarize,
)
from photomoments.app.bench.normal import normal_quantile
from photomoments.app.bench.stats import (
    bootstrap_pooled_rate,
    bootstrap_rate_difference,
    discordant,
    holm,
    mcnemar_exact,
    mcnemar_paired,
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
    # Measured: within 2.3e-16 relative of these (one ulp); Acklam alone is off by 1e-9.
    assert normal_quantile(p) == pytest.approx(x, rel=1e-15, abs=1e-15)


def test_normal_quantile_is_odd_about_one_half():
    for p in (0.6, 0.9, 0.975, 1 - 1e-12):
        assert normal_quantile(p) == -normal_quantile(1.0 - p)


@pytest.mark.parametrize("d", [1e-10, 3e-8, 1e-6, -1e-5, 1e-4])
def test_normal_quantile_near_one_half(d):
    # Φ⁻¹(1/2 + d) = s d + s³ d³/6 + O(d⁵), s = √(2π): precise in relative terms, where a
    # Newton step on erfc(−x/√2)/2 − p would leave 1e-16 absolute (1e-6 relative at d = 1e-10).
    p = 0.5 + d
    d = p - 0.5  # exact
    s = math.sqrt(2 * math.pi)
    # Measured: 2.2e-16 relative.
    assert normal_quantile(p) == pytest.approx(s * d + s**3 * d**3 / 6, rel=2e-15, abs=0)


def test_normal_quantile_against_scipy():
    stats = pytest.importorskip("scipy.stats")
    tails = [np.logspace(-300, -1, 300), 1 - np.logspace(-15, -1, 100)]
    centre = [np.linspace(0.01, 0.99, 197), 0.5 + np.logspace(-17, -3, 50), 0.5 - np.logspace(-17, -3, 50)]
    ps = np.concatenate(tails + centre)
    mine = np.array([normal_quantile(p) for p in ps])
    # Measured: 6.5e-16 relative (5 ulp at most).
    assert np.all(np.abs(mine - stats.norm.ppf(ps)) <= 4e-15 * np.abs(mine))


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
    # At k = 0 the bounds are 0 and z²/(n + z²); at k = n, n/(n + z²) and 1. Measured: 2.2e-16.
    assert wilson_interval(0, 10) == (0.0, pytest.approx(Z2 / (10 + Z2), rel=2e-15, abs=0))  # 0.27753
    assert wilson_interval(10, 10) == (pytest.approx(10 / (10 + Z2), rel=2e-15, abs=0), 1.0)  # 0.72247
    assert wilson_interval(1, 1) == (pytest.approx(1 / (1 + Z2), rel=2e-15, abs=0), 1.0)  # 0.20655
    assert wilson_interval(0, 1) == (0.0, pytest.approx(Z2 / (1 + Z2), rel=2e-15, abs=0))  # 0.79345


def test_wilson_other_levels_and_symmetry():
    # 99 %: z = 2.5758293, z² = 6.6348966; 10/10: 10/16.6348966 = 0.60115.
    assert wilson_interval(10, 10, confidence=0.99)[0] == pytest.approx(
        10 / (10 + 2.5758293035489004**2), rel=2e-15, abs=0
    )
    for k in range(8):  # measured: 2.2e-16
        low, high = wilson_interval(k, 7)
        assert wilson_interval(7 - k, 7) == (pytest.approx(1 - high, abs=2e-15), pytest.approx(1 - low, abs=2e-15))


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
    assert holm([0.01, 0.04, 0.03, 0.005]) == [0.03, 0.06, 0.06, 0.02]
    assert holm([0.5, 0.6]) == [1.0, 1.0]  # 2 · 0.5 = 1, and 0.6 raised to it: capped, monotone
    assert holm([0.2]) == [0.2]
    assert holm([]) == []
    assert holm([0.01, 0.01, 0.01]) == [0.03, 0.03, 0.03]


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
    assert bootstrap_rate_difference([(8, 4, 10), (6, 2, 10), (5, 1, 10)]) == (0.4, 0.4, 0.4)
    diff, low, high = bootstrap_rate_difference([(10, 0, 10), (0, 10, 10)])  # as the two-scene case
    assert (diff, low, high) == (0.0, -1.0, 1.0)
    d, lo, hi = bootstrap_rate_difference([(9, 2, 10), (8, 3, 10), (10, 6, 10), (7, 7, 10)], seed=3)
    assert d == 0.4 and lo < d < hi and lo >= 0.0  # every scene A >= B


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


# --- the tables: per cell, pooled over scenes, paired ---------------------------------------


def run(method="wpm", scene="s1", start=0, converged=True, t=1e-4, r=0.01, iterations=50, **more):
    return {
        "protocol": "vc",
        "scene": scene,
        "method": method,
        "perturbation": "none",
        "start": start,
        "converged": converged,
        "translation_error_m": t,
        "rotation_error_deg": r,
        "iterations": iterations,
        **more,
    }


def test_cell_summary_by_hand():
    rows = [
        run(t=1e-4, r=0.01, iterations=30, seconds=0.03),
        run(t=2e-4, r=0.02, iterations=50, seconds=0.05),
        run(t=4e-4, r=0.04, iterations=70, seconds=0.07),
        run(converged=False, t=0.5, r=20.0, iterations=500, seconds=0.5),
    ]
    s = cell_summary(rows)
    # Converged: 3 of 4. Their errors 1, 2, 4 (×1e-4 m): median 2, p95 at rank 0.95·2 = 1.9,
    # 2 + 0.9·(4 − 2) = 3.8; iterations 30, 50, 70: median 50 (the failed run's 500 is not
    # one). 0.65 s over 650 iterations: 1 ms each. Measured: exact, but for a last digit.
    assert (s["runs"], s["converged"], s["rate"]) == (4, 3, 0.75)
    assert s["ci95"] == list(wilson_interval(3, 4))
    spread = [s[f"{q}_{e}"] for e in ("translation_error_m", "rotation_error_deg") for q in ("median", "p95")]
    assert spread == pytest.approx([2e-4, 3.8e-4, 0.02, 0.038], rel=2e-15, abs=0)
    assert s["median_iterations"] == 50.0
    assert s["ms_per_iteration"] == pytest.approx(1.0, rel=2e-15, abs=0)
    assert s["cell"] == {}


def test_cell_summary_of_no_converged_run_and_no_times():
    rows = [run(converged=False, t=None, r=None, iterations=0), run(converged=False, iterations=500)]
    s = cell_summary(rows, {"method": "wpm"})
    assert (s["converged"], s["rate"], s["ci95"]) == (0, 0.0, [0.0, pytest.approx(Z2 / (2 + Z2), rel=2e-15, abs=0)])
    none = ("median_translation_error_m", "p95_translation_error_m", "median_rotation_error_deg")
    assert all(s[k] is None for k in (*none, "p95_rotation_error_deg", "median_iterations", "ms_per_iteration"))
    assert s["cell"] == {"method": "wpm"}
    # Only timed rows count towards the ms per iteration (an error row has no time).
    timed = cell_summary([run(iterations=10, seconds=0.02), run(iterations=0, seconds=None)])
    assert timed["ms_per_iteration"] == pytest.approx(2.0, rel=2e-15, abs=0)


def test_cell_summary_refuses_bad_rows():
    with pytest.raises(ValueError, match="rows must hold at least one run"):
        cell_summary([])
    with pytest.raises(ValueError, match=r"rows\[1\] has no 'converged'"):
        cell_summary([run(), {"iterations": 3}])
    with pytest.raises(TypeError, match=r"rows\[0\]\['converged'\] must be a bool, got 'True'"):
        cell_summary([run(converged="True")])  # as rows.csv reads back
    with pytest.raises(ValueError, match=r"rows\[0\] converged but its 'translation_error_m' is None"):
        cell_summary([run(t=None)])


def test_summarize_groups_into_cells_in_order():
    rows = [
        run("wpm", "s1", 0),
        run("luminance", "s1", 0, converged=False),
        run("wpm", "s2", 0, converged=False),
        run("wpm", "s1", 1),
        run("luminance", "s1", 1),
    ]
    cells = summarize(rows)
    assert [(c["cell"]["method"], c["cell"]["scene"], c["runs"], c["converged"]) for c in cells] == [
        ("wpm", "s1", 2, 2),
        ("luminance", "s1", 2, 1),
        ("wpm", "s2", 1, 0),
    ]
    assert cells[0]["cell"] == {"protocol": "vc", "scene": "s1", "method": "wpm", "perturbation": "none"}
    assert cells[1] == cell_summary(rows[1::3], cells[1]["cell"])
    assert json.loads(json.dumps(cells)) == cells  # JSON as it is: ci95 a list
    with pytest.raises(ValueError, match=r"rows\[0\] has no 'noise'"):
        summarize(rows, keys=("noise",))


def test_pooled_summary_bootstraps_over_scenes():
    rows = [run("wpm", f"s{k}", i, converged=i < 2 * k) for k in range(4) for i in range(6)]
    rows += [run("luminance", "s0", i) for i in range(3)]
    wpm, lum = pooled_summary(rows, seed=5, resamples=500)
    # wpm: 0, 2, 4 and 6 of 6 in the four scenes: 12 of 24.
    assert (wpm["scenes"], wpm["runs"], wpm["converged"], wpm["rate"]) == (4, 24, 12, 0.5)
    per_scene = [(0, 6), (2, 6), (4, 6), (6, 6)]
    assert wpm["ci95"] == list(bootstrap_pooled_rate(per_scene, seed=5, resamples=500)[1:])
    assert wpm["cell"] == {"protocol": "vc", "method": "wpm", "perturbation": "none"}
    assert (lum["scenes"], lum["ci95"], lum["rate"]) == (1, None, 1.0)  # one scene: nothing to resample


def test_paired_comparisons_by_hand():
    rows = []
    # Scene s1, starts 0-5: wpm converges from all, luminance from 0 and 1, pgm from none.
    # Scene s2, starts 0-3: wpm from 0-1, luminance from 0-3, pgm from 0.
    for scene, n, ok in (
        ("s1", 6, {"wpm": 6, "luminance": 2, "pgm": 0}),
        ("s2", 4, {"wpm": 2, "luminance": 4, "pgm": 1}),
    ):
        for i in range(n):
            rows += [run(m, scene, i, converged=i < ok[m]) for m in ("wpm", "luminance", "pgm")]
    rows.append(run("wpm", "s3", 0))  # a start that only wpm ran: paired with nothing
    table = paired_comparisons(rows, resamples=400)
    assert [(c["a"], c["b"], c["pairs"], c["a_only"], c["b_only"]) for c in table] == [
        ("wpm", "luminance", 10, 4, 2),  # s1: wpm alone at 2-5; s2: luminance alone at 2, 3
        ("wpm", "pgm", 10, 7, 0),  # s1: 0-5; s2: 1
        ("luminance", "pgm", 10, 5, 0),  # s1: 0, 1; s2: 1-3
    ]
    ps = [2 * (1 + 6 + 15) / 64, 2 * 0.5**7, 2 * 0.5**5]  # 0.6875, 0.015625, 0.0625
    assert [c["p_value"] for c in table] == ps
    # Holm: 0.015625·3 = 0.046875, 0.0625·2 = 0.125, max(0.6875·1, 0.125) = 0.6875.
    assert [c["p_holm"] for c in table] == [0.6875, 0.046875, 0.125]
    first = table[0]
    assert (first["a_rate"], first["b_rate"], first["difference"]) == (0.8, 0.6, pytest.approx(0.2, rel=2e-15, abs=0))
    per_scene = [(6, 2, 6), (2, 4, 4)]
    assert first["difference_ci95"] == list(bootstrap_rate_difference(per_scene, resamples=400)[1:])
    assert first["cell"] == {"protocol": "vc", "perturbation": "none"}


def test_paired_comparisons_of_chosen_pairs_and_bad_input():
    rows = [run(m, "s1", i, converged=(m == "wpm")) for i in range(3) for m in ("wpm", "luminance", "pgm")]
    (only,) = paired_comparisons(rows, pairs=[("pgm", "wpm")])
    assert (only["a"], only["b"], only["a_only"], only["b_only"], only["difference_ci95"]) == ("pgm", "wpm", 0, 3, None)
    assert only["p_holm"] == only["p_value"] == 0.25
    with pytest.raises(ValueError, match=r"pairs must name two methods, got \('wpm', 'wpm'\)"):
        paired_comparisons(rows, pairs=[("wpm", "wpm")])
    with pytest.raises(ValueError, match="pairs names method 'dct', which has no rows"):
        paired_comparisons(rows, pairs=[("wpm", "dct")])
    with pytest.raises(ValueError, match=r"rows\[3\]: a second row of method 'wpm' at scene, start = \('s1', 0\)"):
        paired_comparisons([*rows[:3], run("wpm", "s1", 0)])
    apart = [run("wpm", "s1", 0), run("pgm", "s1", 1)]
    with pytest.raises(ValueError, match="methods 'wpm' and 'pgm' share no start"):
        paired_comparisons(apart)


def test_the_study_rows_go_in_as_they_are():
    # StudyRow names its start by its pose; the study has one scene and no protocol.
    from photomoments.app.study.run import row

    rows = [
        row(m, (0.01 * i, 0.0, 0.6, 0.0, 0.0, 5.0), 40, "converged" if ok else "failed", "ok", 0.0, 0.0, 1e-4, 0.01)
        for i in range(4)
        for m, ok in (("wpm", True), ("luminance", i == 0))
    ]
    cells = summarize(rows, keys=("method",))
    assert [(c["cell"]["method"], c["converged"]) for c in cells] == [("wpm", 4), ("luminance", 1)]
    pose = ("x", "y", "depth", "rx", "ry", "rz")
    (c,) = paired_comparisons([{**r, "scene": "study"} for r in rows], keys=(), start=pose)
    assert (c["a_only"], c["b_only"], c["p_value"]) == (3, 0, 0.25)
