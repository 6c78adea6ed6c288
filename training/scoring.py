"""Scoring a GC set or a policy file on the episodes of a training config (library code the
bench reports share: which stream, which episodes, which dynamics)."""

from pathlib import Path

import torch

from quad_eval.controllers import build_controller
from quad_eval.metrics import summarize
from quad_eval.rollout import RolloutConfig, rollout
from quad_sim.dynamics import DynamicsConfig
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import load_vehicle
from training.rl_configs import TrainConfig, config_from_dict
from training.train_rl import evaluate


def gc_on_episodes(gains: str, cfg: TrainConfig, episodes: int, purpose: str = "val") -> dict:
    """GC set GAINS on episodes 0..EPISODES-1 of CFG's task, dynamics and DR level (seed 0):
    the same episodes a training run of CFG validates on (purpose 'val')."""
    vehicle = load_vehicle(cfg.env.vehicle)
    eps = make_episodes(cfg.env.task, 0, range(episodes), purpose=purpose)
    rc = RolloutConfig(vehicle=vehicle, dynamics=DynamicsConfig(model=cfg.env.dynamics),
                       dr_level=cfg.env.dr_level)
    with torch.inference_mode():
        s = summarize(rollout(build_controller("gc", gains, vehicle), eps, rc).metrics)
    return {"gains": gains, "purpose": purpose, "episodes": episodes,
            "reward_mean": s["reward_mean"], "reward_std": s["reward_std"]}


def policy_file_on_val(policy_path: Path, episodes: int) -> dict:
    """A policy file on EPISODES 'val' episodes of its own training config: mean, median,
    failures."""
    from quad_rl.policy import load_policy

    policy = load_policy(policy_path)
    s = evaluate(policy, config_from_dict(policy.metadata["config"]), episodes, purpose="val")
    return {"episodes": episodes, "reward_mean": s["reward_mean"],
            "reward_median": s["reward_median"], "failures": s["failures"]}
