"""The training VecEnv honours the rsl_rl contract and scores exactly like the evaluation."""

import dataclasses

import pytest
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from quad_eval.metrics import summarize
from quad_eval.objective import FAILURE_STEP_REWARD, ObjectiveConfig
from quad_eval.rollout import RolloutConfig, rollout
from quad_rl.controller import PolicyController
from quad_rl.policy import Policy, PolicyNetwork
from quad_sim.dynamics import DynamicsConfig
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import QUADROTOR, load_vehicle
from training.env_config import CurriculumConfig, EnvConfig
from training.train_rl import policy_metadata
from training.vec_env import QuadTrackingEnv

HOVER_A0 = 2.0 / 3.0 - 1.0


def _hover(n):
    a = torch.zeros(n, 4)
    a[:, 0] = HOVER_A0
    return a


def test_contract_shapes_and_dtypes():
    env = QuadTrackingEnv(EnvConfig(), num_envs=6, seed=3)
    assert isinstance(env, VecEnv) and env.num_actions == 4 and env.max_episode_length == 500
    obs = env.get_observations()
    assert (
        isinstance(obs, TensorDict)
        and obs["policy"].shape == (6, 61)
        and obs["policy"].dtype == torch.float32
    )
    obs, rew, dones, extras = env.step(_hover(6))
    assert obs["policy"].shape == (6, 61) and rew.shape == (6,) and rew.dtype == torch.float32
    assert dones.shape == (6,) and dones.dtype == torch.bool
    assert extras["time_outs"].shape == (6,) and extras["time_outs"].dtype == torch.bool
    assert env.episode_length_buf.dtype == torch.long
    none = QuadTrackingEnv(
        EnvConfig(vehicle="aerial_manipulator", task="hover", obs_mode="none", observe="com"), 2
    )
    assert none.get_observations()["policy"].shape == (2, 21)


def test_time_outs_are_not_terminations_and_reset_draws_new_episodes():
    cfg = EnvConfig(episode_steps=5, stagger_first_episode=False)
    env = QuadTrackingEnv(cfg, num_envs=4, seed=1)
    for k in range(5):
        _, rew, dones, extras = env.step(_hover(4))
        if k < 4:
            assert not dones.any()
    assert dones.all() and extras["time_outs"].all()
    assert (rew > -1.0).all()  # flying score, no failure penalty
    assert env.episodes_started == 8 and (env.episode_length_buf == 0).all()
    fresh = make_episodes("lissajous", 1, range(4, 8), purpose="train")
    expected = fresh.initial_state(fresh.plant(QUADROTOR))
    torch.testing.assert_close(env.sim.position_w, expected.position_w)
    torch.testing.assert_close(env.traj.amplitude, fresh.trajectory.amplitude)


def test_divergence_terminates_with_the_discounted_failure_score():
    cfg = EnvConfig(task="hover", stagger_first_episode=False)
    env = QuadTrackingEnv(cfg, num_envs=1)
    full = torch.ones(1, 4)
    full[:, 1:] = 0.0  # full thrust, no moments: climbs at 2 g until 10 m away
    k = -1
    dones = torch.zeros(1, dtype=torch.bool)
    while not dones.any() and k < 200:
        _, rew, dones, extras = env.step(full)
        k += 1
    assert dones.all() and not extras["time_outs"].any()
    remaining = 500 - k
    g = cfg.gamma
    expected = FAILURE_STEP_REWARD * 0.02 * (1 - g**remaining) / (1 - g)
    torch.testing.assert_close(rew, torch.full((1,), expected))
    assert 30 < k < 100 and env.episodes_started == 2
    assert (extras["episode"]["failed"] == 1).all()


def test_curriculum_halves_and_floors():
    c = CurriculumConfig(initial=0.8, final=0.1, halve_every=100)
    assert [c.delta_p(s) for s in (0, 99, 100, 250, 300, 10_000)] == [0.8, 0.8, 0.4, 0.2, 0.1, 0.1]
    env = QuadTrackingEnv(EnvConfig(curriculum=c), num_envs=10)
    seen = []
    for _ in range(4):
        seen.append(env.delta_p)
        _, _, _, extras = env.step(_hover(10))
        assert extras["log"]["/curriculum/delta_p"] == seen[-1]
    assert seen == [0.8, 0.8, 0.8, 0.8]
    for _ in range(6):
        env.step(_hover(10))
    assert env.total_env_steps == 100 and env.delta_p == 0.4
    assert (
        CurriculumConfig().delta_p(49_999_999) == 0.8
        and CurriculumConfig().delta_p(50_000_000) == 0.4
    )


@pytest.mark.parametrize(
    "vehicle,task", [("quadrotor", "lissajous"), ("aerial_manipulator", "hover")]
)
def test_episode_scores_match_the_batched_rollout(vehicle, task):
    """Same policy, same episodes: the env's per-episode score (δ_p = 0.1) equals quad_eval's."""
    steps, n = 40, 5  # 0.8 s: the near-hover policy stays within 10 m of every reference
    cfg = EnvConfig(
        vehicle=vehicle,
        task=task,
        episode_steps=steps,
        stagger_first_episode=False,
        curriculum=CurriculumConfig(initial=0.1, final=0.1),
    )
    env = QuadTrackingEnv(cfg, num_envs=n, seed=7)
    torch.manual_seed(0)
    net = PolicyNetwork(env.obs_size, [16])
    with torch.no_grad():
        net.mlp[-1].bias[0] = HOVER_A0
        net.mlp[-1].weight.mul_(0.3)
    policy = Policy(net, policy_metadata(_Cfg(cfg)))
    with torch.no_grad():
        for _ in range(steps):
            _, _, dones, extras = env.step(net(env.get_observations()["policy"]))
    assert dones.all()
    env_scores = extras["episode"]["avg_reward"]
    vehicle_p = load_vehicle(vehicle)
    eps = make_episodes(task, 7, range(n), purpose="train")
    result = rollout(
        PolicyController(policy, vehicle_p),
        eps,
        RolloutConfig(
            vehicle=vehicle_p,
            dynamics=DynamicsConfig(),
            steps=steps,
            objective=ObjectiveConfig(delta_p=0.1),
        ),
    )
    torch.testing.assert_close(env_scores.double(), result.metrics.reward, atol=2e-4, rtol=0)
    assert summarize(result.metrics)["episodes"] == n


@dataclasses.dataclass
class _Cfg:
    """The fields of TrainConfig that policy_metadata reads."""

    env: EnvConfig
    name: str = "test"

    def to_dict(self):
        return {"env": dataclasses.asdict(self.env)}
