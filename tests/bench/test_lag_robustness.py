"""The pure parts of bench/lag_robustness.py: damping ratio, survival rule, the 5 best trials."""

import importlib.util
import math
from pathlib import Path

import optuna
import pytest

_PATH = Path(__file__).resolve().parents[2] / "bench" / "lag_robustness.py"
_spec = importlib.util.spec_from_file_location("lag_robustness", _PATH)
lr = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(lr)


def test_damping_ratio_of_the_shipped_set():
    # shipped quadrotor GC-Opt-Liss-FF: kR_xy 970.76 1/s^2, kw_xy 30.09 1/s -> omega_n 31.16 rad/s
    z = lr.damping_ratio(970.7640032243428, 30.088171767589373)
    assert z == pytest.approx(30.088171767589373 / (2 * 31.157085923), rel=1e-9)
    assert z == pytest.approx(0.4828, abs=1e-4)
    assert lr.damping_ratio(100.0, 20.0) == 1.0  # critically damped
    assert lr.damping_ratio(0.0, 5.0) == math.inf


def test_survival_allows_at_most_one_percent():
    assert lr.survives(0, 1000) and lr.survives(10, 1000)
    assert not lr.survives(11, 1000)
    assert not lr.survives(999, 1000)  # the shipped set at tau_m = 17 ms


def _study(values):
    study = optuna.create_study(direction="maximize")
    dist = {"kR_xy": optuna.distributions.FloatDistribution(0, 1000)}
    for i, v in enumerate(values):
        state = optuna.trial.TrialState.FAIL if v is None else optuna.trial.TrialState.COMPLETE
        study.add_trial(
            optuna.trial.create_trial(
                params={"kR_xy": 100.0 * i}, distributions=dist, value=v, state=state
            )
        )
    return study


def test_top_trials_are_the_best_complete_ones():
    values = [13.1204, None, 13.4518, 12.9, 13.4376, 13.4518, -1000.0, 13.3009, 13.2, None]
    top = lr.top_trials(_study(values), 5)
    assert [t.number for t in top] == [2, 5, 4, 7, 8]  # the tie 2 / 5: lower number first
    assert [t.value for t in top] == [13.4518, 13.4518, 13.4376, 13.3009, 13.2]
    assert len(lr.top_trials(_study([13.0, None, 12.0]), 5)) == 2


def test_summary_gives_the_reward_the_best_survivor_gives_up():
    base = dict(objective=13.4, kR_xy=900.0, kw_xy=30.0, episodes=1000, simple_failures=0)
    rows = [
        dict(
            base,
            seed=0,
            trial=240,
            zeta_xy=0.5,
            simple_reward=13.392,
            realistic_reward=-74.2,
            realistic_failures=999,
            survives=False,
        ),
        dict(
            base,
            seed=1,
            trial=17,
            kR_xy=400.0,
            kw_xy=40.0,
            zeta_xy=1.0,
            simple_reward=13.142,
            realistic_reward=12.9,
            realistic_failures=1,
            survives=True,
        ),
    ]
    text = " ".join(lr.summary_sentences(rows))
    assert text.startswith("1 of 2 trials survive")
    assert "gives up 0.250 of Simple reward" in text
    assert "| 1 | 17 |" in lr.markdown(rows, [])
