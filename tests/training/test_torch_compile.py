"""ppo.torch_compile: the compiled actor and critic learn what the eager ones learn (the same
maths, only the floating-point rounding of fused kernels may differ), their checkpoints are
the eager networks', and a run resumes across the two modes."""

import pytest
import torch

from training import runs, train_rl
from training.rl_configs import get_config


def _small(**overrides):
    """The cpu recipe shrunk to 64 environments x 8 steps and 2 x 32 hidden units."""
    return get_config(
        "RL-Opt-Liss-FF_quadrotor",
        "cpu",
        num_envs=64,
        num_steps_per_env=8,
        hidden_dims=(32, 32),
        val_every_s=1e9,
        save_every_s=1e9,
        **overrides,
    )


def _train(cfg, run_dir, iterations=3):
    trainer = train_rl.Trainer(cfg, run_dir, seed=4, tensorboard=False, quiet=True)
    trainer.train(iterations)
    return trainer


def test_compiled_training_equals_eager_to_rounding(tmp_path):
    eager = _train(_small(), tmp_path / "eager")
    compiled = _train(_small(torch_compile="default"), tmp_path / "compiled")
    assert compiled.alg.actor is not compiled.alg.get_policy()  # it really is compiled
    assert eager.alg.actor is eager.alg.get_policy()
    a, b = eager.alg.get_policy().state_dict(), compiled.alg.get_policy().state_dict()
    assert a.keys() == b.keys()  # checkpoints hold the plain networks
    for name, value in a.items():
        scale = float(value.abs().max()) + 1e-6
        assert float((value - b[name]).abs().max()) <= 1e-4 * scale, name
    assert compiled.alg.learning_rate == pytest.approx(eager.alg.learning_rate, rel=1e-6)
    assert compiled.env.total_env_steps == eager.env.total_env_steps == 3 * 64 * 8
    rows = [runs.read_jsonl(t.progress_path) for t in (eager, compiled)]
    for r_eager, r_compiled in zip(*rows, strict=True):
        assert r_compiled["loss_value"] == pytest.approx(r_eager["loss_value"], rel=1e-3)


def test_a_run_resumes_across_compile_modes(tmp_path):
    eager = _train(_small(save_every=1), tmp_path / "run", iterations=2)
    resumed = train_rl.Trainer(
        _small(save_every=1, torch_compile="default"),
        tmp_path / "run",
        seed=4,
        tensorboard=False,
        quiet=True,
    )
    resumed.load_checkpoint(tmp_path / "run" / "model_2.pt")
    assert resumed.env.total_env_steps == eager.env.total_env_steps
    for name, value in eager.alg.get_policy().state_dict().items():
        assert torch.equal(value, resumed.alg.get_policy().state_dict()[name]), name
    resumed.train(1)
    assert resumed.iteration == 3


def test_an_unknown_compile_mode_is_refused():
    with pytest.raises(ValueError, match="ppo 'torch_compile' must be one of"):
        _small(torch_compile="fast")
