"""The motor-lag experiment's verdicts: a model breaks at the smallest lag where more than 1 %
of its episodes diverge."""

from quad_eval.experiments.lag import breaking_lag, lag_markdown, lag_sentences
from quad_eval.experiments.registry import EXPERIMENTS, LAGS


def _rows():
    fails = {"GC-Simple": [0, 5, 11, 200], "GC-Man": [0, 0, 10, 10]}
    return [
        {"model": m, "tau_m_ms": t, "reward_mean": 12.0 - f / 10, "failures": f, "episodes": 1000}
        for m, fs in fails.items()
        for t, f in zip((0, 5, 10, 17), fs, strict=True)
    ]


def test_the_breaking_lag_is_the_first_past_one_percent():
    rows = _rows()
    assert breaking_lag(rows, "GC-Simple") == 10  # 11 of 1000 > 1 %
    assert breaking_lag(rows, "GC-Man") is None  # 10 of 1000 is not more than 1 %
    text = lag_markdown(rows)
    assert "| GC-Simple | 12.000 (0) | 11.500 (5) | 10.900 (11) | -8.000 (200) | 10 ms |" in text
    assert lag_sentences(rows) == [
        "GC-Simple breaks at τ_m = 10 ms: 11 of 1000 episodes diverge.",
        "GC-Man holds up to τ_m = 17 ms (≤ 1 % of episodes diverge at every lag).",
    ]


def test_the_experiment_sweeps_every_model_over_the_lags_under_realistic_dynamics():
    exp = EXPERIMENTS["lag"]
    assert [c.motor_time_constant for c in exp.conditions] == list(LAGS)
    assert {c.dynamics for c in exp.conditions} == {"realistic"}
    assert [m.label for m in exp.models] == [
        "GC-Simple",
        "RL-Simple",
        "GC-Realistic",
        "RL-Realistic",
        "GC-Man",
    ]
    assert exp.conditions[4].short.endswith("-tau17ms") and "τ_m 17 ms" in exp.conditions[4].name
