"""Run directories of the trainer: JSON-lines logs, checkpoints (their contents, writing,
safe loading, train-or-resume), atomic writes.

A run directory holds progress.jsonl (one row per PPO iteration), val.jsonl (one row per
validation), checkpoints model_<iteration>.pt, best_val.pt (the best policy on 'val') and, once
exported, policy.pt. Every file is written through a temporary file and a rename, so an
interrupted run never leaves a truncated checkpoint or policy behind.
"""

import json
from pathlib import Path

import torch

from quad_rl.policy import load_error_reason
from quad_sim.atomic_file import atomic_write, atomic_write_text


def read_jsonl(path: Path) -> list[dict]:
    """The rows of a JSON-lines file this trainer writes (progress.jsonl, val.jsonl); blank
    lines skipped, [] when the file does not exist."""
    if not Path(path).is_file():
        return []
    return [json.loads(line) for line in Path(path).read_text().splitlines() if line.strip()]


def append_jsonl(path: Path, row: dict) -> None:
    with Path(path).open("a") as f:
        f.write(json.dumps(row) + "\n")


def truncate_jsonl(path: Path, max_iteration: int) -> int:
    """Drop the rows of PATH whose 'iteration' is past MAX_ITERATION (written after the
    checkpoint a run resumes from, so the resumed run does not log them twice); returns how
    many were dropped."""
    rows = read_jsonl(path)
    keep = [r for r in rows if r["iteration"] <= max_iteration]
    if len(keep) != len(rows):
        atomic_write_text(path, "".join(json.dumps(r) + "\n" for r in keep))
    return len(rows) - len(keep)


def checkpoints(run_dir: Path) -> list[Path]:
    """The checkpoints model_<it>.pt this trainer wrote into RUN_DIR, oldest iteration first
    ([] when there are none or the directory does not exist)."""
    return sorted(Path(run_dir).glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The newest checkpoint of RUN_DIR, None when it has none."""
    found = checkpoints(run_dir)
    return found[-1] if found else None


def prune_checkpoints(run_dir: Path, keep: int) -> None:
    """Delete all but the KEEP newest checkpoints of RUN_DIR."""
    for path in checkpoints(run_dir)[:-keep]:
        path.unlink(missing_ok=True)


def atomic_torch_save(obj, path: Path) -> None:
    atomic_write(path, lambda f: torch.save(obj, f))


def load_checkpoint_blob(path: Path, device="cpu") -> dict:
    """A checkpoint's contents, loaded without executing code (torch weights_only: tensors and
    plain containers only); ValueError naming the file when it is not a checkpoint of this
    trainer."""
    try:
        blob = torch.load(path, map_location=device, weights_only=True)
    except FileNotFoundError:
        raise
    except Exception as exc:  # unpickling refused or a damaged file: one line, no pickle advice
        raise ValueError(
            f"'{path}' is not a loadable training checkpoint: {load_error_reason(exc)}"
        ) from None
    if not isinstance(blob, dict) or "infos" not in blob or "actor_state_dict" not in blob:
        raise ValueError(
            f"'{path}' is not a training checkpoint of training/train_rl.py "
            "(no 'infos' or 'actor_state_dict')"
        )
    return blob


def config_identity(config: dict) -> dict:
    """A checkpoint's config without the fields a resume may change (time budget, iteration
    count, torch.compile mode); fields a checkpoint predates read as their defaults
    (train_config.config_from_dict). A run resumes only with the same identity."""
    from training.train_config import config_from_dict

    out = config_from_dict(config).to_dict()
    for key in ("time_budget_s", "max_iterations"):
        out["schedule"].pop(key, None)
    out["ppo"].pop("torch_compile", None)
    return out


def resume_latest(trainer) -> Path | None:
    """Train-or-resume: load the newest checkpoint of TRAINER's run directory into it (a
    training.trainer.Trainer) and return its path; None (nothing loaded) for a new run."""
    latest = latest_checkpoint(trainer.run_dir)
    if latest is not None:
        trainer.load_checkpoint(latest)
    return latest


def checkpoint_blob(trainer) -> dict:
    """What a checkpoint of TRAINER (training.trainer.Trainer) holds: rsl_rl's save() (networks,
    optimizer) plus 'iter' and 'infos': the environments' state (in-flight episodes, env-step
    count, δ_p position), train time, config, seed, command and commit history, RNG state,
    learning rate, best validation row and policy, validation clocks, recent episode rewards."""
    blob = trainer.alg.save()
    blob.update(
        {
            "iter": trainer.iteration,
            "infos": {
                "env": trainer.env.state_dict(),
                "train_time": trainer.train_time,
                "config": trainer.cfg.to_dict(),
                "seed": trainer.seed,
                "commands": trainer.commands,
                "commits": trainer.commits,
                "rng": torch.get_rng_state(),
                "learning_rate": trainer.alg.learning_rate,
                "best_val": trainer.best_val,
                "best_policy": trainer._best_policy,
                "next_val": trainer._next_val,
                "next_val_step": trainer._next_val_step,
                "last_val_iteration": trainer._last_val_iteration,
                "episode_rewards": list(trainer._ep_rewards),
            },
        }
    )
    return blob


def restore_checkpoint(trainer, blob: dict, path: Path) -> None:
    """Put checkpoint BLOB (read from PATH) back into TRAINER; ValueError when it was trained
    with another config (config_identity). Entries older checkpoints lack read as unset."""
    infos = blob["infos"]
    if config_identity(infos["config"]) != config_identity(trainer.cfg.to_dict()):
        raise ValueError(
            f"checkpoint '{path}' was trained with another config; resume needs the same one "
            "(only the time budget and iteration count may change)"
        )
    alg = trainer.alg
    alg.load(blob, None, True)
    # the adaptive schedule writes its rate into the optimizer after every mini-batch
    alg.learning_rate = float(infos.get("learning_rate", alg.optimizer.param_groups[0]["lr"]))
    trainer.iteration = int(blob["iter"])
    trainer.train_time = float(infos["train_time"])
    trainer.env.load_state_dict(infos["env"])
    torch.set_rng_state(infos["rng"])
    trainer.commands = list(infos.get("commands", []))
    trainer.commits = list(infos.get("commits", []))
    trainer.best_val = infos.get("best_val")
    trainer._best_policy = infos.get("best_policy")
    trainer._next_val = infos.get("next_val")
    trainer._next_val_step = infos.get("next_val_step")
    trainer._last_val_iteration = infos.get("last_val_iteration")
    trainer._ep_rewards = list(infos.get("episode_rewards", []))
    first = Path(path).parent / "config.json"
    if not trainer.commands and first.is_file():  # checkpoints written before the history
        trainer.commands = [json.loads(first.read_text())["command"]]
