"""Run directories of the trainer: JSON-lines logs, checkpoints, atomic writes, safe loading.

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
        raise ValueError(f"'{path}' is not a loadable training checkpoint: "
                         f"{load_error_reason(exc)}") from None
    if not isinstance(blob, dict) or "infos" not in blob or "actor_state_dict" not in blob:
        raise ValueError(f"'{path}' is not a training checkpoint of training/train_rl.py "
                         "(no 'infos' or 'actor_state_dict')")
    return blob
