"""The campaign's stopping rule on hand-made validation curves."""

import math

import pytest

from training.plateau import PlateauRule, judge

RULE = PlateauRule(min_env_steps=100, max_env_steps=200, gain=0.05)


def _rows(points):
    return [{"env_steps": s, "val_reward_mean": r} for s, r in points]


def test_a_flat_curve_past_the_minimum_is_a_plateau():
    rows = _rows([(s, 10.0 + 0.001 * s) for s in range(10, 130, 10)])
    verdict = judge(rows, RULE)
    # best(120) = 10.12, best(80) = 10.08: gain 0.04 < 0.05
    assert verdict.state == "plateau" and verdict.done
    assert verdict.gain == pytest.approx(0.04)
    assert verdict.best == pytest.approx(10.12) and verdict.best_two_thirds == pytest.approx(10.08)


def test_a_flat_curve_before_the_minimum_keeps_training():
    rows = _rows([(s, 10.0) for s in range(10, 100, 10)])
    assert judge(rows, RULE).state == "training"


def test_a_rising_curve_trains_until_the_cap_and_says_it_was_rising():
    rows = _rows([(s, 0.01 * s) for s in range(10, 190, 10)])
    assert judge(rows, RULE).state == "training"  # 1.8 - 1.2 = 0.6 >= 0.05
    capped = judge(rows + _rows([(200, 2.0)]), RULE)
    assert capped.state == "cap" and capped.rising
    assert capped.describe().startswith("cap reached while rising at 0.0 M")


def test_the_best_so_far_counts_not_the_last_value():
    """A dip at the end does not make a plateau: the rule looks at the best reward, which a
    late dip cannot lower, and a late peak counts as a gain."""
    rows = _rows([(60, 5.0), (80, 9.0), (100, 9.01), (120, 3.0)])
    assert judge(rows, RULE).state == "plateau"  # best 9.01 vs best(80) 9.0
    rows = _rows([(60, 5.0), (80, 9.0), (100, 9.01), (120, 9.2)])
    assert judge(rows, RULE).state == "training"


def test_no_rows_keep_training():
    verdict = judge([], RULE)
    assert verdict.state == "training" and verdict.best == -math.inf


def test_a_single_validation_says_the_gain_is_not_yet_measured():
    """With one 'val' row nothing lies in the first two thirds: no '+inf' gain is printed."""
    verdict = judge(_rows([(30, 12.5)]), RULE)
    assert verdict.state == "training" and verdict.rising
    assert "inf" not in verdict.describe()
    assert verdict.describe().endswith(
        "gain over the last third not yet measured (no 'val' row in the first two thirds)"
    )


def test_bad_rules():
    with pytest.raises(ValueError, match="min_env_steps <= max_env_steps"):
        PlateauRule(min_env_steps=300, max_env_steps=200)
    with pytest.raises(ValueError, match="gain"):
        PlateauRule(gain=0.0)
