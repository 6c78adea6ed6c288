"""What the trainer logs (training/trainer.py): one progress.jsonl row per PPO iteration, the same
scalars to TensorBoard, and a one-line console print per iteration and per validation."""

import math
from pathlib import Path

from training.runs import append_jsonl


def open_tensorboard(run_dir: Path):
    """A TensorBoard writer into RUN_DIR (flushed every 10 s)."""
    from torch.utils.tensorboard import SummaryWriter

    return SummaryWriter(log_dir=str(run_dir), flush_secs=10)


def log_iteration(trainer, losses: dict, collect: float, learn: float) -> None:
    """Log TRAINER's (a training.trainer.Trainer) iteration just done: its progress.jsonl row
    (env-steps, times, δ_p, the mean reward of recent training episodes, learning rate, action
    std, losses), its TensorBoard scalars and, unless quiet, its console line. Keeps the last
    500 training-episode rewards of the 2000 averaged."""
    steps = trainer.env.total_env_steps
    n = trainer.cfg.steps_per_iteration
    ep = trainer._ep_rewards[-2000:]
    mean_ep = sum(ep) / len(ep) if ep else float("nan")
    trainer._ep_rewards = ep[-500:]
    std = float(trainer.alg.get_policy().output_std.detach().mean())
    row = {
        "iteration": trainer.iteration,
        "env_steps": steps,
        "train_time_s": round(trainer.train_time, 3),
        "collect_s": round(collect, 3),
        "learn_s": round(learn, 3),
        "steps_per_s": round(n / (collect + learn), 1),
        "delta_p": trainer.env.delta_p,
        "train_episode_avg_reward": mean_ep,
        "lr": trainer.alg.learning_rate,
        "action_std": std,
        **{f"loss_{k}": v for k, v in losses.items()},
    }
    append_jsonl(trainer.progress_path, row)
    if trainer.writer is not None:
        for k, v in row.items():
            if k != "iteration" and isinstance(v, (int, float)) and math.isfinite(v):
                trainer.writer.add_scalar(f"train/{k}", v, trainer.iteration)
        trainer.writer.add_scalar(
            "train/episode_avg_reward_vs_time", mean_ep if ep else 0.0, int(trainer.train_time)
        )
    if not trainer.quiet:
        print(
            f"[{trainer.cfg.name}] it {trainer.iteration:5d}  steps {steps / 1e6:7.2f}M  "
            f"t {trainer.train_time / 60:6.2f} min  reward {mean_ep:7.3f}  "
            f"δp {trainer.env.delta_p:.3f}  "
            f"{row['steps_per_s']:8.0f} steps/s (collect {collect:.2f}s learn {learn:.2f}s)  "
            f"lr {trainer.alg.learning_rate:.1e} std {std:.3f}",
            flush=True,
        )


def print_validation(trainer, row: dict) -> None:
    """The console line of a validation ROW of TRAINER (val.jsonl's row, the best so far and
    the plateau verdict)."""
    print(
        f"[{trainer.cfg.name}] val {row['val_reward_mean']:7.3f} ± "
        f"{row['val_reward_std']:.3f} ({row['val_failures']} failures) at "
        f"{trainer.train_time / 60:.2f} min, {row['env_steps'] / 1e6:.1f} M steps; best "
        f"{trainer.best_val['val_reward_mean']:.3f}"
        + (f"; {trainer.verdict.describe()}" if trainer.verdict else ""),
        flush=True,
    )
