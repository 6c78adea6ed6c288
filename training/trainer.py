"""The PPO training loop (rsl_rl's OnPolicyRunner.learn on our vectorised environment) with a
wall-clock budget, validation on 'val' episodes, the plateau rule, JSONL/TensorBoard logs and
checkpoints that resume exactly (training/runs.py: run directories and files; training/
progress_log.py: what each iteration and validation logs).

Its checkpoints are written and read by training/runs.py (checkpoint_blob, restore_checkpoint):
the format of every run so far, which a resume must keep reading (tests/training/
test_train_rl.py)."""

import time
from pathlib import Path

import torch

from quad_rl.policy import PolicyNetwork, save_policy
from training.plateau import PlateauRule, Verdict, judge
from training.policy_export import current_policy, evaluate, export_policy
from training.progress_log import log_iteration, open_tensorboard, print_validation
from training.rsl_adapter import build_ppo, set_std_ceiling
from training.runs import (
    append_jsonl,
    atomic_torch_save,
    checkpoint_blob,
    load_checkpoint_blob,
    prune_checkpoints,
    read_jsonl,
    restore_checkpoint,
    truncate_jsonl,
)
from training.train_config import TrainConfig
from training.vec_env import QuadTrackingEnv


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
        self.writer = open_tensorboard(self.run_dir) if tensorboard else None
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
        """Write model_<iteration>.pt (training.runs.checkpoint_blob), prune old ones."""
        path = self.run_dir / f"model_{self.iteration}.pt"
        atomic_torch_save(checkpoint_blob(self), path)
        if self.cfg.schedule.keep_checkpoints is not None:
            prune_checkpoints(self.run_dir, self.cfg.schedule.keep_checkpoints)
        if self.on_checkpoint is not None:
            self.on_checkpoint(path)
        return path

    def load_checkpoint(self, path: str | Path) -> None:
        """Continue from checkpoint PATH: restores the state it holds (training.runs.
        restore_checkpoint) and drops the log rows the run wrote after it (progress.jsonl,
        val.jsonl), so nothing is logged twice."""
        restore_checkpoint(self, load_checkpoint_blob(path, self.device), path)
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
        while (
            self.iteration < end_it
            and (budget is None or self.train_time < budget)
            and not self._steps_reached()
            and not (self.verdict and self.verdict.done)
        ):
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
            log_iteration(self, losses, t1 - t0, t2 - t1)
            due_it = self.iteration % sched.save_every == 0 or self.iteration == 1
            due_time = (
                sched.save_every_s is not None
                and self.train_time - last_save_time >= sched.save_every_s
            )
            due_val = (sched.val_every_s is not None and self.train_time >= self._next_val) or (
                sched.val_every_steps is not None
                and self.env.total_env_steps >= self._next_val_step
            )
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
        if (
            final is None
            or self._final_std_applied
            or self.env.delta_p > self.cfg.env.curriculum.final
        ):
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
        ev = evaluate(
            policy, self.cfg, self.cfg.schedule.val_episodes, device=self.device, purpose="val"
        )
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
            self._next_val_step = (
                self.env.total_env_steps // sched.val_every_steps + 1
            ) * sched.val_every_steps
        if self.best_val is None or row["val_reward_mean"] > self.best_val["val_reward_mean"]:
            self.best_val = row
            self._best_policy = {
                "state_dict": {
                    k: v.detach().cpu().clone() for k, v in policy.network.state_dict().items()
                },
                "metadata": policy.metadata,
            }
            self._write_best_policy()
        if self.plateau_rule is not None:
            self.verdict = judge(read_jsonl(self.val_path), self.plateau_rule)
        if not self.quiet:
            print_validation(self, row)
        return row

    def _write_best_policy(self) -> None:
        net = PolicyNetwork(self.env.obs_size, self.cfg.ppo.hidden_dims, self.cfg.ppo.activation)
        net.load_state_dict(self._best_policy["state_dict"])
        save_policy(self.run_dir / "best_val.pt", net, self._best_policy["metadata"])

    def training_record(self) -> dict:
        """How far this run trained (a policy file's metadata['training'])."""
        return {
            "iterations": self.iteration,
            "env_steps": self.env.total_env_steps,
            "train_time_s": round(self.train_time, 1),
            "device": self.device,
            "final_delta_p": self.env.delta_p,
            "torch_threads": torch.get_num_threads(),
        }

    def export(self, path: Path, eval_episodes: int, command: str, select: str = "best_val"):
        """Write the policy file (training.policy_export.export_policy)."""
        return export_policy(self, path, eval_episodes, command, select)
