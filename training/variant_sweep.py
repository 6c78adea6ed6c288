"""Recipe experiments as a table: every variant is a row (a key, a description, the train_rl
options it changes), trained per seed for a budget of training minutes, validated on 'val'
episodes, and summarised within the budget. bench/rl_sweep.py (5-minute screening) and
bench/rl_seeds.py (the full budget over seeds) are reports over this runner.

A run is `python training/train_rl.py --config CONFIG --schedule cpu --seed S <options>
--time-budget-min B --val-every-min V --val-episodes N --eval-episodes 0 ...` in its own
process (its log appended to <runs>/<run>.log). Train-or-resume: a run directory that holds
policy.pt is read, not retrained; one with checkpoints resumes from its newest. Nothing here
looks at 'eval' episodes: the choice among variants is made on 'val' only.
"""

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from training.runs import latest_checkpoint, read_jsonl

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Variant:
    """One row of a recipe experiment."""

    key: str
    description: str
    options: tuple[str, ...] = ()
    """train_rl.py options on top of the schedule (e.g. ('--gamma', '0.995'))."""


def variants(table: dict) -> dict[str, Variant]:
    """{key: Variant} of a table {key: (description, [options...])}."""
    return {k: Variant(k, desc, tuple(opts)) for k, (desc, opts) in table.items()}


@dataclass(frozen=True)
class Sweep:
    """How every run of an experiment trains: the config, the budget and the validation."""

    config: str
    """Model name (training/rl_configs.py), e.g. RL-Opt-Liss-FF_quadrotor."""
    runs: Path
    """Folder of the run directories and their logs."""
    budget_min: float
    """Training minutes (collection + PPO updates) per run."""
    val_episodes: int
    """'val' episodes (seed 0, δ_p = 0.1) of every validation."""
    val_every_min: float = 1.0
    threads: int = 2
    run_name: str = "{key}-s{seed}"
    """Run directory name, formatted with the variant key and the seed."""
    schedule: str = "cpu"

    def run_dir(self, variant: Variant, seed: int) -> Path:
        return self.runs / self.run_name.format(key=variant.key, seed=seed)

    def argv(self, variant: Variant, seed: int) -> list[str]:
        """train_rl.py's options for this run (without --resume)."""
        return [
            "--config",
            self.config,
            "--schedule",
            self.schedule,
            "--seed",
            str(seed),
            *variant.options,
            "--time-budget-min",
            f"{self.budget_min:g}",
            "--val-every-min",
            f"{self.val_every_min:g}",
            "--val-episodes",
            str(self.val_episodes),
            "--eval-episodes",
            "0",
            "--threads",
            str(self.threads),
            "--no-tensorboard",
            "--run-dir",
            str(self.run_dir(variant, seed)),
        ]

    def train(self, variant: Variant, seed: int) -> float | None:
        """Train (or resume) one run unless it holds policy.pt; its wall time in s (None:
        already trained, read back)."""
        run_dir = self.run_dir(variant, seed)
        if (run_dir / "policy.pt").is_file():
            return None
        argv = self.argv(variant, seed)
        latest = latest_checkpoint(run_dir)
        if latest is not None:
            argv += ["--resume", str(latest)]
        self.runs.mkdir(parents=True, exist_ok=True)
        t0 = time.monotonic()
        with open(self.runs / f"{run_dir.name}.log", "a") as log:
            subprocess.run(
                [sys.executable, str(ROOT / "training" / "train_rl.py"), *argv],
                check=True,
                stdout=log,
                stderr=subprocess.STDOUT,
                cwd=ROOT,
            )
        return time.monotonic() - t0

    def summarize(self, variant: Variant, seed: int) -> dict:
        """Best / half-budget / final validation of a run within the budget (+30 s for the
        final validation), its env-steps, action std and learning rate there, and the command
        lines that trained it. SystemExit when it has no validation within the budget."""
        run_dir = self.run_dir(variant, seed)
        limit = self.budget_min * 60 + 30
        vals = [v for v in read_jsonl(run_dir / "val.jsonl") if v["train_time_s"] <= limit]
        progress = [p for p in read_jsonl(run_dir / "progress.jsonl") if p["train_time_s"] <= limit]
        if not vals or not progress:
            raise SystemExit(
                f"variant_sweep: run '{run_dir}' has no validation within {self.budget_min:g} min"
            )
        best = max(vals, key=lambda v: v["val_reward_mean"])
        half = [v for v in vals if v["train_time_s"] <= self.budget_min * 30 + 30]
        configs = [run_dir / "config.json", run_dir / "config-resume.json"]
        return {
            "variant": variant.key,
            "description": variant.description,
            "seed": seed,
            "run_dir": shown(run_dir),
            "commands": [json.loads(c.read_text())["command"] for c in configs if c.is_file()],
            "val_episodes": vals[-1]["val_episodes"],
            "env_steps": progress[-1]["env_steps"],
            "train_time_s": progress[-1]["train_time_s"],
            "best_val": best["val_reward_mean"],
            "best_val_failures": best["val_failures"],
            "best_val_at_min": best["train_time_s"] / 60,
            "half_val": half[-1]["val_reward_mean"] if half else None,
            "final_val": vals[-1]["val_reward_mean"],
            "val_failures_final": vals[-1]["val_failures"],
            "final_action_std": progress[-1]["action_std"],
            "final_lr": progress[-1]["lr"],
            "validations": vals,
        }

    def run(self, variant: Variant, seed: int) -> dict:
        """Train-or-read one run and summarise it, with the load average around it."""
        load = os.getloadavg()
        print(f"{variant.key} seed {seed}: {variant.description} (load {load[0]:.2f})", flush=True)
        wall = self.train(variant, seed)
        row = self.summarize(variant, seed)
        row.update(
            wall_time_s=None if wall is None else round(wall, 1),
            loadavg_before=load,
            loadavg_after=os.getloadavg(),
        )
        print(
            f"  {row['env_steps'] / 1e6:.1f} M steps, best val {row['best_val']:.3f} "
            f"({row['best_val_failures']} failures) at {row['best_val_at_min']:.1f} min, "
            f"final {row['final_val']:.3f}",
            flush=True,
        )
        return row


def run_all(
    sweep: Sweep,
    table: dict[str, Variant],
    keys: list[str],
    seeds: list[int],
    rows: list[dict],
    on_rows=None,
    extra=None,
) -> list[dict]:
    """Run every (variant, seed) of KEYS x SEEDS in order and return ROWS (earlier results)
    with theirs replacing the same (variant, seed), in table then seed order; EXTRA(variant,
    seed, row) may add to a new row, ON_ROWS(rows) is called after every run (to write the
    report as it grows)."""
    kept = {(r["variant"], r.get("seed", 0)): r for r in rows}

    def ordered() -> list[dict]:
        return sorted(
            kept.values(), key=lambda r: (list(table).index(r["variant"]), r.get("seed", 0))
        )

    for key in keys:
        for seed in seeds:
            row = sweep.run(table[key], seed)
            if extra is not None:
                extra(table[key], seed, row)
            kept[(key, seed)] = row
            if on_rows is not None:
                on_rows(ordered())
    return ordered()


def shown(path: Path) -> str:
    """PATH (links resolved) relative to the repository when inside it."""
    path = Path(path).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)
