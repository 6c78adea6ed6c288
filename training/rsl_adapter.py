"""The adapter to rsl_rl's PPO: our TrainConfig as rsl_rl's runner/algorithm dict, the
algorithm built on our vectorised environment (hover-initialised output layer), and the
action-std ceiling of its Gaussian distribution moved during training."""

import contextlib
import copy
import io
import math

import torch

from training.train_config import TrainConfig
from training.vec_env import QuadTrackingEnv


def rsl_cfg(cfg: TrainConfig) -> dict:
    """The rsl_rl runner/algorithm dict for a TrainConfig (a fresh dict each call)."""
    p = cfg.ppo
    model = {
        "class_name": "MLPModel",
        "hidden_dims": list(p.hidden_dims),
        "activation": p.activation,
        "obs_normalization": p.obs_normalization,
    }
    return {
        "num_steps_per_env": cfg.schedule.num_steps_per_env,
        "torch_compile_mode": None if p.torch_compile == "none" else p.torch_compile,
        "multi_gpu": None,
        "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
        "algorithm": {
            "class_name": "PPO",
            "learning_rate": p.learning_rate,
            "schedule": p.schedule,
            "desired_kl": p.desired_kl,
            "clip_param": p.clip_param,
            "num_learning_epochs": p.num_learning_epochs,
            "num_mini_batches": p.num_mini_batches,
            "gamma": p.gamma,
            "lam": p.lam,
            "entropy_coef": p.entropy_coef,
            "value_loss_coef": p.value_loss_coef,
            "max_grad_norm": p.max_grad_norm,
            "use_clipped_value_loss": p.use_clipped_value_loss,
        },
        "actor": {
            **model,
            "distribution_cfg": {
                "class_name": "GaussianDistribution",
                "init_std": p.init_std,
                "std_type": p.std_type,
                "std_range": (max(p.min_std, 1e-6), p.max_std),
            },
        },
        "critic": dict(model),
    }


def build_ppo(env: QuadTrackingEnv, cfg: TrainConfig, device: str):
    """rsl_rl's PPO for ENV; with ppo.hover_init the actor's output layer starts near hover
    (small weights, the thrust bias at the hover command)."""
    from rsl_rl.algorithms import PPO

    with contextlib.redirect_stdout(io.StringIO()):  # rsl_rl prints the models
        alg = PPO.construct_algorithm(
            env.get_observations(), env, copy.deepcopy(rsl_cfg(cfg)), device
        )
    if cfg.ppo.hover_init:
        last = alg.get_policy().mlp[-1]
        with torch.no_grad():
            last.weight.mul_(0.01)
            last.bias.zero_()
            last.bias[0] = 2.0 / env.vehicle.thrust_to_weight - 1.0
    return alg


def set_std_ceiling(distribution, ceiling: float) -> None:
    """Move the clamp ceiling of rsl_rl's GaussianDistribution action std to CEILING and pull
    the learnt std parameter under it (so the PPO gradient acts on it again at once)."""
    distribution.std_range[1] = ceiling
    distribution.log_std_range[1] = math.log(ceiling)
    with torch.no_grad():
        if distribution.std_type == "scalar":
            distribution.std_param.clamp_(max=ceiling)
        else:
            distribution.log_std_param.clamp_(max=math.log(ceiling))
