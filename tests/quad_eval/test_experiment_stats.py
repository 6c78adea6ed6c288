"""Paired statistics of the experiments: Wilcoxon signed-rank, bootstrap CI, Holm, verdicts."""

import math

import numpy as np
import pytest

from quad_eval.experiments.stats import (
    bootstrap_mean_ci,
    holm,
    paired_test,
    wilcoxon_signed_rank,
)

PINNED_P = 0.0024039748712274
PINNED_CI = (0.0781217188744298, 0.3365055238174831)


def _exact_two_sided_p(d) -> float:
    """The exact two-sided signed-rank p by enumerating all 2^n sign assignments (distinct
    |d|, no zeros): P(|W+ - E| >= |w+ - E|) under H0."""
    d = np.asarray(d, dtype=np.float64)
    ranks = np.argsort(np.argsort(np.abs(d))) + 1.0
    w = ranks[d > 0].sum()
    n = d.size
    signs = (np.arange(2**n)[:, None] >> np.arange(n)[None]) & 1
    all_w = (signs * ranks).sum(1)
    mean = n * (n + 1) / 4
    return float((np.abs(all_w - mean) >= abs(w - mean) - 1e-9).mean())


def test_wilcoxon_is_exact_on_small_samples():
    # d = 1..10, all positive: W+ = 55 is the largest of 2^10 equally likely sums, so the exact
    # two-sided p is 2 / 1024 (the normal approximation said 0.00592)
    assert wilcoxon_signed_rank(np.arange(1, 11)) == pytest.approx(2 / 1024, rel=1e-12)
    assert wilcoxon_signed_rank(-np.arange(1, 11)) == pytest.approx(2 / 1024, rel=1e-12)
    # Darwin's Zea mays pairs (Fisher, The Design of Experiments, 1935): cross- minus
    # self-fertilised height differences (eighths of an inch), two-sided exact p = 0.04126
    darwin = [6, 8, 14, 16, 23, 24, 28, 29, 41, -48, 49, 56, 60, -67, 75]
    assert wilcoxon_signed_rank(darwin) == pytest.approx(_exact_two_sided_p(darwin), rel=1e-12)
    assert wilcoxon_signed_rank(darwin) == pytest.approx(0.041260, abs=5e-6)
    assert wilcoxon_signed_rank(np.zeros(20)) == 1.0
    assert wilcoxon_signed_rank([np.nan, 0.0, 3.0]) == 1.0  # one non-zero pair: no evidence


def test_wilcoxon_large_samples_use_the_normal_approximation_with_corrections():
    # N = 60 distinct differences: z = (|W+ - E| - 0.5) / sqrt(Var), p = erfc(z / sqrt 2)
    d = np.arange(1, 61) * np.where(np.arange(60) % 3 == 0, -1.0, 1.0)
    n, w = 60, float(np.arange(1, 61)[np.arange(60) % 3 != 0].sum())
    z = (abs(w - n * (n + 1) / 4) - 0.5) / math.sqrt(n * (n + 1) * (2 * n + 1) / 24)
    assert wilcoxon_signed_rank(d) == pytest.approx(math.erfc(z / math.sqrt(2)), rel=1e-12)


def test_wilcoxon_ties_use_average_ranks_and_reduce_the_variance():
    # 60 pairs: |d| = 1 (x30, 20 positive) and 2 (x30, all positive): ranks 15.5 and 45.5,
    # W+ = 20 * 15.5 + 30 * 45.5 = 1675, E = 915, Var = 60*61*121/24 - 2 * (30^3 - 30) / 48
    d = np.array([1.0] * 20 + [-1.0] * 10 + [2.0] * 30)
    var = 60 * 61 * 121 / 24 - 2 * (30**3 - 30) / 48
    z = (1675 - 915 - 0.5) / math.sqrt(var)
    assert wilcoxon_signed_rank(d) == pytest.approx(math.erfc(z / math.sqrt(2)), rel=1e-12)


def test_scipy_results_for_a_fixed_sample_are_pinned():
    """Regression pins of scipy.stats on one fixed sample (scipy 1.17.1, requirements.lock): a
    change of library version that moved a reported p or CI fails here."""
    d = np.random.default_rng(12345).standard_normal(200) + 0.2
    assert wilcoxon_signed_rank(d) == pytest.approx(PINNED_P, rel=1e-9)
    lo, hi = bootstrap_mean_ci(d, np.random.default_rng(7))
    assert (lo, hi) == pytest.approx(PINNED_CI, rel=1e-9)
    # the percentile bootstrap: the 2.5 and 97.5 % quantiles of 2000 resampled means
    idx = np.random.default_rng(7).integers(0, d.size, size=(2000, d.size))
    assert (lo, hi) == pytest.approx(tuple(np.quantile(d[idx].mean(1), [0.025, 0.975])), rel=1e-12)


def test_wilcoxon_size_under_h0_and_power_under_a_shift():
    rng = np.random.default_rng(0)
    ps = np.array([wilcoxon_signed_rank(rng.standard_normal(200)) for _ in range(400)])
    assert 0.02 < (ps < 0.05).mean() < 0.09
    assert wilcoxon_signed_rank(rng.standard_normal(1000) + 0.5) < 1e-6


def test_bootstrap_ci_covers_the_true_mean_about_95_percent_of_the_time():
    rng = np.random.default_rng(1)
    hits = 0
    for _ in range(60):
        lo, hi = bootstrap_mean_ci(rng.standard_normal(300) + 0.3, rng, n_boot=1000)
        hits += lo <= 0.3 <= hi
    assert hits >= 52


def test_holm_adjustment():
    from quad_eval.experiments.stats import Test

    tests = [Test("a", "b", "reward", 10, 0.0, (0, 0), 0.0, p) for p in (0.01, 0.04, 0.03)]
    assert [t.p_adj for t in holm(tests)] == pytest.approx([0.03, 0.06, 0.06])


def test_verdicts_orient_rmse_and_reward():
    rng = np.random.default_rng(2)
    base = rng.uniform(0.1, 0.5, 500)
    better = base - 0.05 + 0.01 * rng.standard_normal(500)  # a: lower RMSE
    t = holm([paired_test("A", "B", "pos_rmse", better, base, rng)])[0]
    assert t.winner == "A" and t.mean_diff == pytest.approx(0.05, abs=0.005)
    t = holm([paired_test("A", "B", "reward", better, base, rng)])[0]
    assert t.winner == "B"  # lower reward loses
    same = base + 0.01 * rng.standard_normal(500)
    t = holm([paired_test("A", "B", "reward", same, base, rng)])[0]
    assert t.winner is None
    with pytest.raises(ValueError, match="A vs B"):
        paired_test("A", "B", "reward", base[:10], base, rng)


@pytest.mark.parametrize("k,n", [(0, 100), (100, 100), (400, 400), (0, 400), (3, 500), (57, 100)])
def test_wilson_interval_contains_the_rate_and_stays_in_the_unit_interval(k, n):
    """At k = n the closed form's upper bound rounds to 1 - 1e-16 < p = 1: it must still
    contain p (a negative error bar made the ball figure fail)."""
    from quad_eval.experiments.stats import wilson

    lo, hi = wilson(k, n)
    assert 0.0 <= lo <= k / n <= hi <= 1.0
    assert hi - lo > 0.005


def test_wilson_interval_known_values():
    # k = 57 of n = 100 at z = 1.96 (the closed form of the Wilson score interval)
    z, p, n = 1.959963984540054, 0.57, 100
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    from quad_eval.experiments.stats import wilson

    assert wilson(57, 100) == pytest.approx((centre - half, centre + half), rel=1e-9)
    assert wilson(57, 100) == pytest.approx((0.47215, 0.66267), abs=1e-5)
    assert wilson(0, 0) == (0.0, 1.0)


def test_pairs_with_an_undefined_rmse_are_left_out():
    """A failed episode's RMSE is NaN (undefined): its pair drops out of the test instead of
    entering it as a number (issue 26: a step-0 failure counted as RMSE 0)."""
    rng = np.random.default_rng(0)
    a = np.array([0.1, 0.2, np.nan, 0.1] * 10)
    b = np.array([0.3, 0.4, 0.0, np.nan] * 10)
    t = paired_test("A", "B", "pos_rmse", a, b, rng)
    assert t.n == 20 and t.mean_diff == pytest.approx(0.2)
    empty = paired_test("A", "B", "pos_rmse", np.full(4, np.nan), np.zeros(4), rng)
    assert empty.n == 0 and empty.verdict == "not significant"
