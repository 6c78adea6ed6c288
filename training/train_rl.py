"""Train an RL tracking policy with rsl_rl's PPO on the batched simulator, then export it.

    python training/train_rl.py --config RL-Opt-Liss-FF_quadrotor --schedule cpu \\
        --export ros2_ws/src/quad_rl/config/policies/RL-Opt-Liss-FF_quadrotor.pt

Writes runs/rl/<config>-<schedule>-s<seed>/ (or --run-dir): TensorBoard events, progress.jsonl
(one line per iteration: env steps, wall-clock, reward, δ_p, ...), checkpoints model_<it>.pt
(rsl_rl format + env counters), policy.pt (quad_rl policy file, with metadata and the held-out
evaluation on purpose='eval' episodes). --resume CKPT continues a run (same config).
"""

import argparse
import contextlib
import copy
import io
import json
import math
import os
import shlex
import sys
import time
from pathlib import Path

import torch

from quad_eval.metrics import summarize
from quad_eval.objective import ObjectiveConfig
from quad_eval.rollout import RolloutConfig, rollout
from quad_eval.run_metadata import commit_label
from quad_rl.action import ActionScaling
from quad_rl.controller import PolicyController
from quad_rl.policy import (
    Policy,
    PolicyNetwork,
    actor_state_to_network,
    load_policy,
    save_policy,
)
from quad_sim.devices import device_arg
from quad_sim.dynamics import DynamicsConfig
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import vehicle_to_dict
from training.config_cli import (
    add_config_options,
    check_config_args,
    config_options,
    config_overrides,
    name_given_options,
)
from training.plateau import PlateauRule, Verdict, judge
from training.rl_configs import (
    PPOConfig,
    ScheduleConfig,
    TrainConfig,
    apply_overrides,
    config_from_dict,
    get_config,
)
from training.runs import (
    append_jsonl,
    atomic_torch_save,
    load_checkpoint_blob,
    prune_checkpoints,
    read_jsonl,
    truncate_jsonl,
)
from training.vec_env import CurriculumConfig, QuadTrackingEnv

REPO = Path(__file__).resolve().parents[1]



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


def policy_metadata(cfg: TrainConfig, **extra) -> dict:
    """The metadata every policy file of CFG carries (observation layout, action scaling,
    vehicle, task, dynamics, DR level, training config), plus EXTRA."""
    from quad_sim.vehicles import load_vehicle

    vehicle = load_vehicle(cfg.env.vehicle)
    return {
        "name": cfg.name,
        "observation": cfg.env.layout.to_dict(),
        "action": ActionScaling.for_vehicle(vehicle).to_dict(),
        "vehicle": vehicle_to_dict(vehicle),
        "task": cfg.env.task,
        "dynamics": cfg.env.dynamics,
        "dr_level": cfg.env.dr_level,
        "config": cfg.to_dict(),
        **extra,
    }


def current_policy(alg, cfg: TrainConfig, env: QuadTrackingEnv, **extra) -> Policy:
    net = actor_state_to_network(
        alg.get_policy().state_dict(), env.obs_size, cfg.ppo.hidden_dims, cfg.ppo.activation
    )
    return Policy(net.cpu(), policy_metadata(cfg, **extra))


def policy_from_checkpoint(path: str | Path) -> tuple[Policy, dict]:
    """The deterministic actor of a training checkpoint, and the checkpoint's infos
    (train_time, env counters, config)."""
    blob = load_checkpoint_blob(path)
    infos = blob["infos"]
    cfg = config_from_dict(infos["config"])
    net = actor_state_to_network(
        blob["actor_state_dict"], cfg.env.layout.size, cfg.ppo.hidden_dims, cfg.ppo.activation
    )
    meta = policy_metadata(cfg, checkpoint=str(path), iteration=int(blob["iter"]))
    return Policy(net, meta, Path(path)), {**infos, "cfg": cfg, "iteration": int(blob["iter"])}


def evaluate(policy: Policy, cfg: TrainConfig, episodes: int, seed: int = 0, device="cpu",
             purpose: str = "eval") -> dict:
    """Held-out metrics (δ_p = 0.1) on episodes 0..episodes-1 of (task, seed, purpose): 'val'
    to choose anything (a checkpoint, a recipe), 'eval' only to report."""
    from quad_sim.vehicles import load_vehicle

    vehicle = load_vehicle(cfg.env.vehicle)
    controller = PolicyController(policy, vehicle, device=device)
    eps = make_episodes(cfg.env.task, seed, range(episodes), purpose=purpose, device=device)
    rc = RolloutConfig(
        vehicle=vehicle,
        dynamics=DynamicsConfig(model=cfg.env.dynamics),
        dr_level=cfg.env.dr_level,
        objective=ObjectiveConfig(delta_p=0.1, kernel=cfg.env.kernel),
    )
    with torch.inference_mode():
        result = rollout(controller, eps, rc)
    out = summarize(result.metrics)
    out.update(
        {
            "task": cfg.env.task,
            "seed": seed,
            "purpose": purpose,
            "delta_p": 0.1,
            "dynamics": cfg.env.dynamics,
            "dr_level": cfg.env.dr_level,
        }
    )
    return out


def _identity(config: dict) -> dict:
    """A config without the fields a resume may change (budget, iteration count); fields a
    checkpoint predates read as their defaults."""
    out = config_from_dict(config).to_dict()
    for key in ("time_budget_s", "max_iterations"):
        out["schedule"].pop(key, None)
    return out


class Trainer:
    """The PPO loop of rsl_rl's OnPolicyRunner.learn, plus the curriculum-aware env, a wall-clock
    budget, a one-line progress print, JSONL/TensorBoard logs and our checkpoint/export format.

    A checkpoint holds everything the loop needs to continue exactly where it stopped: the
    networks and optimizer, the adaptive learning rate, the environments' in-flight episodes,
    the RNG, the env-step count (δ_p schedule position), the validation clocks and the best
    'val' policy so far."""

    def __init__(
        self,
        cfg: TrainConfig,
        run_dir: Path,
        seed: int = 0,
        device: str = "cpu",
        tensorboard: bool = True,
        quiet: bool = False,
        on_checkpoint=None,
    ):
        self.cfg, self.run_dir, self.seed, self.device, self.quiet = (
            cfg,
            Path(run_dir),
            seed,
            device,
            quiet,
        )
        self.on_checkpoint = on_checkpoint
        """Called with the path of every checkpoint written (e.g. to commit it)."""
        self.run_dir.mkdir(parents=True, exist_ok=True)
        torch.manual_seed(seed)
        self.env = QuadTrackingEnv(cfg.env, cfg.schedule.num_envs, seed=seed, device=device)
        self.alg = build_ppo(self.env, cfg, device)
        self.iteration = 0
        self.train_time = 0.0
        self.writer = None
        if tensorboard:
            from torch.utils.tensorboard import SummaryWriter

            self.writer = SummaryWriter(log_dir=str(self.run_dir), flush_secs=10)
        self.progress_path = self.run_dir / "progress.jsonl"
        self.val_path = self.run_dir / "val.jsonl"
        self.best_val: dict | None = None
        """The best validation row so far; its policy is run_dir/best_val.pt."""
        self._best_policy: dict | None = None
        """best_val.pt's network state and metadata (kept in checkpoints, so a resume restores
        the file even when a later validation had overwritten it)."""
        self._final_std_applied = False
        self._next_val: float | None = None
        self._next_val_step: int | None = None
        self._last_val_iteration: int | None = None
        self._ep_rewards: list[float] = []
        self.verdict: Verdict | None = None
        """The plateau rule's verdict at the last validation (schedule.plateau_gain or
        schedule.max_env_steps set)."""
        self.commands: list[str] = []
        """Command lines that trained this policy (the first run, then every --resume)."""
        self.commits: list[str] = []
        """The commit each of those command lines ran at (git_commit label, '-dirty' marked)."""

    @property
    def plateau_rule(self) -> PlateauRule | None:
        sched = self.cfg.schedule
        if sched.plateau_gain is None:
            return None
        cap = sched.max_env_steps or 10**18
        return PlateauRule(min(sched.plateau_min_env_steps, cap), cap, sched.plateau_gain)

    # --- checkpoints --------------------------------------------------------------------------
    def save_checkpoint(self) -> Path:
        path = self.run_dir / f"model_{self.iteration}.pt"
        blob = self.alg.save()
        blob.update(
            {
                "iter": self.iteration,
                "infos": {
                    "env": self.env.state_dict(),
                    "train_time": self.train_time,
                    "config": self.cfg.to_dict(),
                    "seed": self.seed,
                    "commands": self.commands,
                    "commits": self.commits,
                    "rng": torch.get_rng_state(),
                    "learning_rate": self.alg.learning_rate,
                    "best_val": self.best_val,
                    "best_policy": self._best_policy,
                    "next_val": self._next_val,
                    "next_val_step": self._next_val_step,
                    "last_val_iteration": self._last_val_iteration,
                    "episode_rewards": list(self._ep_rewards),
                },
            }
        )
        atomic_torch_save(blob, path)
        if self.cfg.schedule.keep_checkpoints is not None:
            prune_checkpoints(self.run_dir, self.cfg.schedule.keep_checkpoints)
        if self.on_checkpoint is not None:
            self.on_checkpoint(path)
        return path

    def load_checkpoint(self, path: str | Path) -> None:
        """Continue from checkpoint PATH: restores the state above and drops the log rows the
        run wrote after it (progress.jsonl, val.jsonl), so nothing is logged twice."""
        blob = load_checkpoint_blob(path, self.device)
        infos = blob["infos"]
        if _identity(infos["config"]) != _identity(self.cfg.to_dict()):
            raise ValueError(
                f"checkpoint '{path}' was trained with another config; resume needs the same one "
                "(only the time budget and iteration count may change)"
            )
        self.alg.load(blob, None, True)
        # the adaptive schedule writes its rate into the optimizer after every mini-batch
        self.alg.learning_rate = float(
            infos.get("learning_rate", self.alg.optimizer.param_groups[0]["lr"]))
        self.iteration = int(blob["iter"])
        self.train_time = float(infos["train_time"])
        self.env.load_state_dict(infos["env"])
        torch.set_rng_state(infos["rng"])
        self.commands = list(infos.get("commands", []))
        self.commits = list(infos.get("commits", []))
        self.best_val = infos.get("best_val")
        self._best_policy = infos.get("best_policy")
        self._next_val = infos.get("next_val")
        self._next_val_step = infos.get("next_val_step")
        self._last_val_iteration = infos.get("last_val_iteration")
        self._ep_rewards = list(infos.get("episode_rewards", []))
        first = Path(path).parent / "config.json"
        if not self.commands and first.is_file():  # checkpoints written before the history
            self.commands = [json.loads(first.read_text())["command"]]
        for log in (self.progress_path, self.val_path):
            truncate_jsonl(log, self.iteration)
        if self._best_policy is not None:
            with torch.random.fork_rng(devices=[]):  # a network's init draws from the RNG
                self._write_best_policy()
        if self.plateau_rule is not None:
            self.verdict = judge(read_jsonl(self.val_path), self.plateau_rule)

    # --- loop ---------------------------------------------------------------------------------
    def train(self, iterations: int | None = None, time_budget_s: float | None = None) -> None:
        """Run PPO iterations until ITERATIONS more are done, the time budget is spent,
        schedule.max_env_steps is reached or the plateau rule stops the run."""
        sched = self.cfg.schedule
        iterations = sched.max_iterations if iterations is None else iterations
        budget = sched.time_budget_s if time_budget_s is None else time_budget_s
        obs = self.env.get_observations().to(self.device)
        self.alg.train_mode()
        last_save_time = self.train_time
        validates = sched.val_every_s is not None or sched.val_every_steps is not None
        if sched.val_every_s is not None and self._next_val is None:
            self._next_val = self.train_time + sched.val_every_s
        if sched.val_every_steps is not None and self._next_val_step is None:
            self._next_val_step = self.env.total_env_steps + sched.val_every_steps
        end_it = self.iteration + iterations
        while (self.iteration < end_it and (budget is None or self.train_time < budget)
               and not self._steps_reached() and not (self.verdict and self.verdict.done)):
            self._apply_final_std_ceiling()
            t0 = time.perf_counter()
            with torch.inference_mode():
                for _ in range(sched.num_steps_per_env):
                    actions = self.alg.act(obs)
                    obs, rewards, dones, extras = self.env.step(actions)
                    self.alg.process_env_step(obs, rewards, dones, extras)
                    if extras.get("episode"):
                        self._ep_rewards.extend(extras["episode"]["avg_reward"].tolist())
                self.alg.compute_returns(obs)
            t1 = time.perf_counter()
            losses = self.alg.update()
            t2 = time.perf_counter()
            self.iteration += 1
            self.train_time += t2 - t0
            self._log(losses, t1 - t0, t2 - t1, extras)
            due_it = self.iteration % sched.save_every == 0 or self.iteration == 1
            due_time = (
                sched.save_every_s is not None
                and self.train_time - last_save_time >= sched.save_every_s
            )
            due_val = (sched.val_every_s is not None and self.train_time >= self._next_val) or (
                sched.val_every_steps is not None
                and self.env.total_env_steps >= self._next_val_step)
            if due_val or (validates and self._steps_reached()):
                self.validate()
            if due_it or due_time or due_val:
                self.save_checkpoint()
                last_save_time = self.train_time
        if validates and self._last_val_iteration != self.iteration:
            self.validate()
        self.save_checkpoint()

    def _steps_reached(self) -> bool:
        cap = self.cfg.schedule.max_env_steps
        return cap is not None and self.env.total_env_steps >= cap

    def _apply_final_std_ceiling(self) -> None:
        """Once δ_p has reached its final value, lower the action-std ceiling to
        ppo.final_max_std (when set); also after a resume past that point."""
        final = self.cfg.ppo.final_max_std
        if (final is None or self._final_std_applied
                or self.env.delta_p > self.cfg.env.curriculum.final):
            return
        set_std_ceiling(self.alg.get_policy().distribution, final)
        self._final_std_applied = True

    def validate(self) -> dict:
        """Score the current deterministic actor on the validation episodes (purpose 'val',
        seed 0, δ_p = 0.1), append the row to val.jsonl and keep the best as best_val.pt.
        Its wall time is not training time, and it leaves the training RNG untouched, so how
        often a run validates does not change what it learns."""
        with torch.random.fork_rng(devices=[]):
            return self._validate()

    def _validate(self) -> dict:
        t0 = time.perf_counter()
        policy = current_policy(self.alg, self.cfg, self.env)
        ev = evaluate(policy, self.cfg, self.cfg.schedule.val_episodes, device=self.device,
                      purpose="val")
        row = {
            "iteration": self.iteration,
            "env_steps": self.env.total_env_steps,
            "train_time_s": round(self.train_time, 3),
            "delta_p": self.env.delta_p,
            "action_std": float(self.alg.get_policy().output_std.detach().mean()),
            "val_episodes": ev["episodes"],
            "val_reward_mean": ev["reward_mean"],
            "val_reward_std": ev["reward_std"],
            "val_pos_rmse_mean": ev["pos_rmse_mean"],
            "val_yaw_rmse_mean": ev["yaw_rmse_mean"],
            "val_failures": ev["failures"],
            "val_s": round(time.perf_counter() - t0, 2),
        }
        append_jsonl(self.val_path, row)
        self._last_val_iteration = self.iteration
        sched = self.cfg.schedule
        if sched.val_every_s is not None:
            self._next_val = self.train_time + sched.val_every_s
        if sched.val_every_steps is not None:  # a fixed grid of env-steps
            self._next_val_step = (self.env.total_env_steps // sched.val_every_steps + 1
                                   ) * sched.val_every_steps
        if self.best_val is None or row["val_reward_mean"] > self.best_val["val_reward_mean"]:
            self.best_val = row
            self._best_policy = {
                "state_dict": {k: v.detach().cpu().clone()
                               for k, v in policy.network.state_dict().items()},
                "metadata": policy.metadata,
            }
            self._write_best_policy()
        if self.plateau_rule is not None:
            self.verdict = judge(read_jsonl(self.val_path), self.plateau_rule)
        if not self.quiet:
            print(f"[{self.cfg.name}] val {row['val_reward_mean']:7.3f} ± "
                  f"{row['val_reward_std']:.3f} ({row['val_failures']} failures) at "
                  f"{self.train_time / 60:.2f} min, {row['env_steps'] / 1e6:.1f} M steps; best "
                  f"{self.best_val['val_reward_mean']:.3f}"
                  + (f"; {self.verdict.describe()}" if self.verdict else ""), flush=True)
        return row

    def _write_best_policy(self) -> None:
        net = PolicyNetwork(self.env.obs_size, self.cfg.ppo.hidden_dims, self.cfg.ppo.activation)
        net.load_state_dict(self._best_policy["state_dict"])
        save_policy(self.run_dir / "best_val.pt", net, self._best_policy["metadata"])

    def _log(self, losses: dict, collect: float, learn: float, extras: dict) -> None:
        steps = self.env.total_env_steps
        n = self.cfg.steps_per_iteration
        ep = self._ep_rewards[-2000:]
        mean_ep = sum(ep) / len(ep) if ep else float("nan")
        self._ep_rewards = ep[-500:]
        std = float(self.alg.get_policy().output_std.detach().mean())
        row = {
            "iteration": self.iteration,
            "env_steps": steps,
            "train_time_s": round(self.train_time, 3),
            "collect_s": round(collect, 3),
            "learn_s": round(learn, 3),
            "steps_per_s": round(n / (collect + learn), 1),
            "delta_p": self.env.delta_p,
            "train_episode_avg_reward": mean_ep,
            "lr": self.alg.learning_rate,
            "action_std": std,
            **{f"loss_{k}": v for k, v in losses.items()},
        }
        append_jsonl(self.progress_path, row)
        if self.writer is not None:
            for k, v in row.items():
                if k != "iteration" and isinstance(v, (int, float)) and math.isfinite(v):
                    self.writer.add_scalar(f"train/{k}", v, self.iteration)
            self.writer.add_scalar(
                "train/episode_avg_reward_vs_time", mean_ep if ep else 0.0, int(self.train_time)
            )
        if not self.quiet:
            print(
                f"[{self.cfg.name}] it {self.iteration:5d}  steps {steps / 1e6:7.2f}M  "
                f"t {self.train_time / 60:6.2f} min  reward {mean_ep:7.3f}  "
                f"δp {self.env.delta_p:.3f}  "
                f"{row['steps_per_s']:8.0f} steps/s (collect {collect:.2f}s learn {learn:.2f}s)  "
                f"lr {self.alg.learning_rate:.1e} std {std:.3f}",
                flush=True,
            )

    def export(self, path: Path, eval_episodes: int, command: str,
               select: str = "best_val") -> Policy:
        """Write the policy file: the best checkpoint on the validation episodes (select
        'best_val', when validation ran) or the last one ('last'), with its provenance and its
        metrics on `eval_episodes` held-out 'eval' episodes (reported, never used to choose).
        Its commit is the one the latest command line trained at, not the tree at export."""
        commit = self.commits[-1] if self.commits else commit_label()
        meta = {
            "command": command,
            "command_history": list(self.commands) or [command],
            "commit": commit,
            "commit_history": list(self.commits) or [commit],
            "seed": self.seed,
            "training": {
                "iterations": self.iteration,
                "env_steps": self.env.total_env_steps,
                "train_time_s": round(self.train_time, 1),
                "device": self.device,
                "final_delta_p": self.env.delta_p,
                "torch_threads": torch.get_num_threads(),
            },
        }
        policy = current_policy(self.alg, self.cfg, self.env, **meta)
        if select not in ("best_val", "last"):
            raise ValueError(f"export select must be 'best_val' or 'last', got '{select}'")
        if select == "best_val" and self.best_val is not None:
            best = load_policy(self.run_dir / "best_val.pt")
            policy = Policy(best.network, {**best.metadata, **meta})
            policy.metadata["selection"] = {"rule": "best 'val' reward of the validations",
                                            **self.best_val}
        else:
            policy.metadata["selection"] = {"rule": "last iteration"}
        if rows := read_jsonl(self.val_path):
            policy.metadata["val_curve"] = [{k: row[k] for k in VAL_CURVE_KEYS} for row in rows]
        if eval_episodes > 0:
            policy.metadata["eval"] = evaluate(policy, self.cfg, eval_episodes)
        save_policy(path, policy.network, policy.metadata)
        return policy


VAL_CURVE_KEYS = ("iteration", "env_steps", "train_time_s", "delta_p", "action_std",
                  "val_episodes", "val_reward_mean", "val_failures")
"""The columns of val.jsonl a policy file keeps as metadata['val_curve'] (its training curve on
the 'val' episodes, so bench/rl_curves.py can redraw it from the shipped file alone)."""

CONFIG_OPTIONS = {
    "PPO and network (PPOConfig)": config_options(PPOConfig, "ppo"),
    "schedule (ScheduleConfig)": config_options(ScheduleConfig, "schedule"),
    "δ_p curriculum (CurriculumConfig)": config_options(CurriculumConfig, "curriculum",
                                                        prefix="delta-p-"),
}
"""The config options, generated from the dataclasses' fields (training/config_cli.py); each
defaults to the value of the named config under --schedule."""
ALL_CONFIG_OPTIONS = [opt for group in CONFIG_OPTIONS.values() for opt in group]


def parse_args(argv=None):
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--config", required=True, help="model name, e.g. RL-Opt-Liss-FF_quadrotor")
    ap.add_argument("--schedule", default="cpu", choices=["cpu", "paper"])
    ap.add_argument("--device", default="cpu", type=device_arg, help="cpu | cuda | cuda:N")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--iterations", type=int, help="number of PPO updates (default: the schedule's)"
    )
    ap.add_argument("--select", choices=["best_val", "last"], default="best_val",
                    help="which policy is exported: the best on 'val' (default) or the last")
    ap.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    ap.add_argument("--run-dir", type=Path)
    ap.add_argument("--resume", type=Path, help="checkpoint model_<it>.pt to continue from")
    ap.add_argument("--export", type=Path, help="also write the policy file here")
    ap.add_argument(
        "--eval-episodes", type=int, default=1000, help="held-out episodes for the metadata"
    )
    ap.add_argument("--no-tensorboard", action="store_true")
    for title, options in CONFIG_OPTIONS.items():
        add_config_options(ap, options, f"{title}; default: the named config's value")
    args = ap.parse_args(argv)
    if args.iterations is not None and args.iterations < 1:
        ap.error(f"--iterations must be >= 1, got {args.iterations}")
    check_config_args(ap, args, ALL_CONFIG_OPTIONS)
    if args.eval_episodes < 0 or args.threads < 1:
        ap.error("--eval-episodes must be >= 0 and --threads >= 1")
    if args.resume is not None and not args.resume.is_file():
        ap.error(f"--resume: checkpoint '{args.resume}' does not exist")
    return args


def config_from_args(args) -> TrainConfig:
    """The TrainConfig of the command line (ValueError naming a bad value and its option)."""
    cfg = get_config(args.config, args.schedule)
    try:
        cfg = apply_overrides(cfg, **config_overrides(args, ALL_CONFIG_OPTIONS))
    except ValueError as exc:
        raise ValueError(name_given_options(str(exc), args, ALL_CONFIG_OPTIONS)) from exc
    return cfg


def main(argv=None) -> int:
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    try:
        cfg = config_from_args(args)
    except ValueError as exc:
        print(f"train_rl: {exc}", file=sys.stderr)
        return 2
    run_dir = args.run_dir or REPO / "runs" / "rl" / f"{cfg.name}-{cfg.schedule_name}-s{args.seed}"
    trainer = Trainer(
        cfg, run_dir, seed=args.seed, device=args.device, tensorboard=not args.no_tensorboard
    )
    if args.resume:
        try:
            trainer.load_checkpoint(args.resume)
        except (ValueError, KeyError) as exc:
            reason = exc if isinstance(exc, ValueError) else f"it lacks the entry {exc}"
            print(f"train_rl: --resume '{args.resume}': {reason}", file=sys.stderr)
            return 2
        print(
            f"resumed {args.resume} at iteration {trainer.iteration} "
            f"({trainer.train_time / 60:.1f} min)"
        )
    argv_list = sys.argv[1:] if argv is None else list(argv)
    command = "python training/train_rl.py " + " ".join(shlex.quote(a) for a in argv_list)
    trainer.commands.append(command)
    trainer.commits.append(commit_label())
    (run_dir / ("config-resume.json" if args.resume else "config.json")).write_text(
        json.dumps(
            {
                "config": cfg.to_dict(),
                "command": command,
                "commit": trainer.commits[-1],
                "pid": os.getpid(),
            },
            indent=1,
        )
    )
    print(
        f"training {cfg.name} ({cfg.schedule_name}): {cfg.schedule.num_envs} envs x "
        f"{cfg.schedule.num_steps_per_env} steps, net {list(cfg.ppo.hidden_dims)}, "
        f"run dir {run_dir}",
        flush=True,
    )
    trainer.train(args.iterations)
    policy = trainer.export(run_dir / "policy.pt", args.eval_episodes, command, args.select)
    if args.export:
        save_policy(args.export, policy.network, policy.metadata)
    ev = policy.metadata.get("eval")
    if ev:
        print(
            f"held-out eval ({ev['episodes']} episodes, seed 0): reward {ev['reward_mean']:.3f} "
            f"± {ev['reward_std']:.3f}, pos RMSE {ev['pos_rmse_mean']:.3f} m, "
            f"yaw RMSE {ev['yaw_rmse_mean']:.3f} rad, "
            f"failures {ev['failures']}",
            flush=True,
        )
    print(
        f"policy written to {run_dir / 'policy.pt'}"
        + (f" and {args.export}" if args.export else "")
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
