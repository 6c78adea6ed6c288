"""Train an RL tracking policy with rsl_rl's PPO on the batched simulator, then export it.

    python training/train_rl.py --config RL-Opt-Liss-FF_quadrotor --schedule cpu \\
        --export ros2_ws/src/quad_rl/config/policies/RL-Opt-Liss-FF_quadrotor.pt

Writes runs/rl/<config>-<schedule>-s<seed>/ (or --run-dir): TensorBoard events, progress.jsonl
(one line per iteration: env steps, wall-clock, reward, δ_p, ...), checkpoints model_<it>.pt
(rsl_rl format + env counters), policy.pt (quad_rl policy file, with metadata and the held-out
evaluation on purpose='eval' episodes). --resume CKPT continues a run (same config).

This file is the command line; the library behind it: training/trainer.py (the PPO loop),
training/runs.py (run directories, checkpoints, train-or-resume), training/rsl_adapter.py
(rsl_rl's PPO), training/policy_export.py (policy files and their held-out evaluation).
"""

import argparse
import json
import os
import shlex
import sys
from pathlib import Path

import torch

from quad_eval.run_metadata import commit_label
from quad_rl.policy import save_policy
from quad_sim.devices import device_arg
from training.config_cli import (
    add_config_options,
    check_config_args,
    config_options,
    config_overrides,
    name_given_options,
)
from training.env_config import CurriculumConfig
from training.policy_export import (  # noqa: F401  (the trainer's library, imported from here)
    VAL_CURVE_KEYS,
    current_policy,
    evaluate,
    policy_from_checkpoint,
    policy_metadata,
)
from training.rl_configs import get_config
from training.rsl_adapter import build_ppo, rsl_cfg, set_std_ceiling  # noqa: F401
from training.runs import config_identity as _identity  # noqa: F401
from training.train_config import PPOConfig, ScheduleConfig, TrainConfig, apply_overrides
from training.trainer import Trainer

REPO = Path(__file__).resolve().parents[1]

CONFIG_OPTIONS = {
    "PPO and network (PPOConfig)": config_options(PPOConfig, "ppo"),
    "schedule (ScheduleConfig)": config_options(ScheduleConfig, "schedule"),
    "δ_p curriculum (CurriculumConfig)": config_options(
        CurriculumConfig, "curriculum", prefix="delta-p-"
    ),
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
    ap.add_argument(
        "--select",
        choices=["best_val", "last"],
        default="best_val",
        help="which policy is exported: the best on 'val' (default) or the last",
    )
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
