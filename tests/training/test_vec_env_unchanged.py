"""The RL environment's observations, rewards and dones for a fixed seed are those of the code
the running RL campaign was started with (tests/data/training/vec_env_golden.pt, written by the
environment before issue 25's fused kernels): a performance change of training.vec_env must not
change what the policy sees or is paid, per sample (float32, to ~1e-6)."""

from pathlib import Path

import pytest
import torch

from training.env_config import EnvConfig
from training.vec_env import QuadTrackingEnv

GOLDEN = Path(__file__).resolve().parents[1] / "data" / "training" / "vec_env_golden.pt"
CONFIGS = {
    "quadrotor": EnvConfig(),
    "manipulator_com_realistic": EnvConfig(
        vehicle="aerial_manipulator", observe="com", dynamics="realistic", dr_level=0.2
    ),
}


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_observations_and_rewards_are_unchanged_for_a_fixed_seed(name):
    golden = torch.load(GOLDEN)[name]
    env = QuadTrackingEnv(CONFIGS[name], 8, seed=3)
    gen = torch.Generator().manual_seed(5)
    obs, rewards, dones = [env.get_observations()["policy"].clone()], [], []
    for k in range(40):
        actions = torch.rand(8, 4, generator=gen) * 2.4 - 1.2  # some saturate
        if k == 25:
            actions[3] = float("nan")  # one env diverges and resets
        o, r, d, _ = env.step(actions)
        obs.append(o["policy"].clone())
        rewards.append(r.clone())
        dones.append(d.clone())
    assert torch.equal(torch.stack(dones), golden["dones"])
    assert golden["dones"].sum() >= 2  # the reset path ran
    torch.testing.assert_close(torch.stack(rewards), golden["rewards"], atol=1e-6, rtol=1e-6)
    torch.testing.assert_close(torch.stack(obs), golden["obs"], atol=1e-6, rtol=1e-6)
