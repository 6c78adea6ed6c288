"""train_rl's config options are generated from the config dataclasses (training/config_cli.py):
every field has one, with the option names the docs and scripts use, its type, its help, and
None as "keep the named config's value"."""

import dataclasses

import pytest

from training import train_rl
from training.config_cli import field_docs
from training.env_config import CurriculumConfig
from training.rl_configs import get_config
from training.train_config import PPOConfig, ScheduleConfig

NAME = ["--config", "RL-Opt-Liss-FF_quadrotor"]


def test_every_config_field_has_an_option_with_help():
    by_field = {(o.section, o.field): o for o in train_rl.ALL_CONFIG_OPTIONS}
    for cls, section in (
        (PPOConfig, "ppo"),
        (ScheduleConfig, "schedule"),
        (CurriculumConfig, "curriculum"),
    ):
        for f in dataclasses.fields(cls):
            if f.metadata.get("cli", "") is None:
                assert (section, f.name) not in by_field
                continue
            assert by_field[(section, f.name)].help, f"{cls.__name__}.{f.name} has no help"
    assert ("schedule", "max_iterations") not in by_field  # --iterations is the run's option


def test_the_option_names_in_use_exist():
    flags = {o.flag for o in train_rl.ALL_CONFIG_OPTIONS}
    used = (
        "--entropy-coef --init-std --min-std --max-std --std-type --num-mini-batches "
        "--desired-kl --lr-schedule --learning-rate --num-learning-epochs --hidden-dims "
        "--num-envs --num-steps-per-env --delta-p-halve-every --val-every-min "
        "--val-episodes --hover-init --clipped-value-loss --time-budget-min"
    ).split()
    assert set(used) <= flags


def test_values_reach_the_config():
    args = train_rl.parse_args(
        [
            *NAME,
            "--hidden-dims",
            "128,64",
            "--val-every-min",
            "1.5",
            "--time-budget-min",
            "30",
            "--hover-init",
            "0",
            "--clipped-value-loss",
            "1",
            "--lr-schedule",
            "fixed",
            "--delta-p-halve-every",
            "5e6",
            "--gamma",
            "0.98",
            "--num-envs",
            "64",
        ]
    )
    cfg = train_rl.config_from_args(args)
    assert cfg.ppo.hidden_dims == (128, 64)
    assert cfg.schedule.val_every_s == 90.0 and cfg.schedule.time_budget_s == 1800.0
    assert cfg.ppo.hover_init is False and cfg.ppo.use_clipped_value_loss is True
    assert cfg.ppo.schedule == "fixed" and cfg.env.curriculum.halve_every == 5e6
    assert cfg.ppo.gamma == 0.98 and cfg.env.gamma == 0.98  # the env's discount follows
    assert cfg.schedule.num_envs == 64


def test_options_not_given_keep_the_named_config():
    cfg = train_rl.config_from_args(train_rl.parse_args([*NAME, "--schedule", "paper"]))
    assert cfg == get_config("RL-Opt-Liss-FF_quadrotor", "paper")


def test_help_comes_from_the_attribute_docstrings():
    docs = field_docs(PPOConfig)
    assert docs["min_std"].startswith("Floor of the action std")
    opt = {o.flag: o for o in train_rl.ALL_CONFIG_OPTIONS}["--val-every-min"]
    assert opt.help.endswith("Given in minutes.") and opt.scale == 60.0


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--hidden-dims", "128,x"], "argument --hidden-dims: expected comma-separated integers"),
        (["--val-every-min", "0"], "--val-every-min must be positive"),
        (["--activation", "sigmoid"], "argument --activation: invalid choice"),
        (["--hover-init", "2"], "argument --hover-init: invalid choice"),
    ],
)
def test_bad_values_are_usage_errors_naming_the_option(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_info:
        train_rl.parse_args([*NAME, *argv])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and message in err.splitlines()[-1]


def test_a_config_error_names_the_options_given():
    args = train_rl.parse_args([*NAME, "--init-std", "0.2", "--min-std", "0.3"])
    with pytest.raises(
        ValueError,
        match=r"min_std < init_std .*\(from --init-std 0.2, "
        r"--min-std 0.3\)",
    ):
        train_rl.config_from_args(args)
