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


def test_wilcoxon_hand_computed_case():
    # d = 1..10, all positive: W+ = 55, E = 27.5, Var = 10*11*21/24 = 96.25,
    # z = (27.5 - 0.5) / sqrt(96.25) = 2.752, p = erfc(z / sqrt 2) = 0.00592
    p = wilcoxon_signed_rank(np.arange(1, 11))
    assert p == pytest.approx(math.erfc(27.0 / math.sqrt(96.25) / math.sqrt(2)), rel=1e-12)
    assert p == pytest.approx(0.00592, abs=5e-5)
    assert wilcoxon_signed_rank(-np.arange(1, 11)) == pytest.approx(p)
    assert wilcoxon_signed_rank(np.zeros(20)) == 1.0


def test_wilcoxon_ties_use_average_ranks_and_reduce_the_variance():
    # |d| = 1, 1, 2, 2 all positive: ranks 1.5, 1.5, 3.5, 3.5, W+ = 10, E = 5,
    # Var = 4*5*9/24 - (2*(8-2))/48 = 7.5 - 0.25 = 7.25
    p = wilcoxon_signed_rank([1, 1, 2, 2])
    assert p == pytest.approx(math.erfc((5 - 0.5) / math.sqrt(7.25) / math.sqrt(2)), rel=1e-12)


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
    better = base - 0.05 + 0.01 * rng.standard_normal(500)       # a: lower RMSE
    t = holm([paired_test("A", "B", "pos_rmse", better, base, rng)])[0]
    assert t.winner == "A" and t.mean_diff == pytest.approx(0.05, abs=0.005)
    t = holm([paired_test("A", "B", "reward", better, base, rng)])[0]
    assert t.winner == "B"                                       # lower reward loses
    same = base + 0.01 * rng.standard_normal(500)
    t = holm([paired_test("A", "B", "reward", same, base, rng)])[0]
    assert t.winner is None
    with pytest.raises(ValueError, match="A vs B"):
        paired_test("A", "B", "reward", base[:10], base, rng)


@pytest.mark.parametrize("k,n", [(0, 100), (100, 100), (400, 400), (0, 400), (3, 500), (57, 100)])
def test_wilson_interval_contains_the_rate_and_stays_in_the_unit_interval(k, n):
    """At k = n the closed form's upper bound rounds to 1 - 1e-16 < p = 1: it must still
    contain p (a negative error bar made the ball figure fail)."""
    from quad_eval.experiments.tables import wilson

    lo, hi = wilson(k, n)
    assert 0.0 <= lo <= k / n <= hi <= 1.0
    assert hi - lo > 0.005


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
