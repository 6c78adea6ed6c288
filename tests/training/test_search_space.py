"""A declared search space: loaded from YAML with one-line errors, sampled by Optuna within its
ranges, log and integer parameters included."""

import optuna
import pytest

from training.search_space import Parameter, SearchSpace

YAML = """parameters:
  kp_xy: {low: 0.0, high: 30.0}
  tau: {low: 5e-3, high: 0.5, log: true}
  horizon: {low: 1, high: 10, integer: true}
"""


def test_yaml_round_trip_and_sampling_within_the_ranges(tmp_path):
    path = tmp_path / "space.yaml"
    path.write_text(YAML)
    space = SearchSpace.load(path)
    assert space.names == ["kp_xy", "tau", "horizon"]
    assert space.parameters[1] == Parameter("tau", 0.005, 0.5, log=True)
    assert SearchSpace.from_dict(space.to_dict()) == space
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    values = [space.suggest(study.ask()) for _ in range(200)]
    assert all(0 <= v["kp_xy"] <= 30 and 0.005 <= v["tau"] <= 0.5 for v in values)
    assert all(isinstance(v["horizon"], int) and 1 <= v["horizon"] <= 10 for v in values)
    # log scale: about half the draws below the geometric mean 0.05 (a linear scale: 9 %)
    below = sum(v["tau"] < 0.05 for v in values) / len(values)
    assert 0.35 < below < 0.65
    assert space.scaled(2.0).parameters[0].high == 60.0


@pytest.mark.parametrize(
    "text,message",
    [
        ("parameters:\n  kp: {low: 3, high: 1}\n", "low 3 > high 1"),
        ("parameters:\n  kp: {low: 0, high: 1, log: true}\n", "log range needs low > 0"),
        ("parameters:\n  kp: {low: 0.5, high: 3, integer: true}\n", "integer range needs whole"),
        ("parameters:\n  kp: {low: 0, hi: 3}\n", "unknown key(s) ['hi']"),
        ("parameters:\n  kp: {low: fast, high: 3}\n", "'low' must be a finite number"),
        ("kp: [0, 1]\n", "expected a mapping 'parameters:"),
        ("parameters: {kp: {low: 0, high: 1}\n", "not valid YAML"),
    ],
)
def test_bad_spaces_are_one_line_errors_naming_the_file(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ValueError) as err:
        SearchSpace.load(path)
    assert message in str(err.value) and str(path) in str(err.value)
    assert "\n" not in str(err.value)
