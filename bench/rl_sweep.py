#!/usr/bin/env python3
"""Choose the CPU RL recipe: short training runs of recipe variants, scored on 'val' episodes.

    flock .git/heavy.lock python bench/rl_sweep.py [--budget-min 5] [--only A B ...]

Each variant is `training/train_rl.py --schedule cpu` plus its overrides, trained for
--budget-min minutes of training time (collection + PPO updates) on --threads torch threads,
scored every minute on 200 validation episodes (purpose 'val', seed 0, δ_p = 0.1). Nothing here
looks at 'eval' episodes (--eval-episodes 0): the choice is made on 'val' only.

Writes bench/results/rl_sweep.json (every validation of every variant, env-steps, wall time,
load average) and bench/results/rl_sweep.md (the table). Resumable: a variant whose run
directory already holds policy.pt is read back, not retrained.
"""

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from training.runs import checkpoints, read_jsonl
from training.scoring import policy_file_on_val

ROOT = Path(__file__).resolve().parents[1]
CONFIG = "RL-Opt-Liss-FF_quadrotor"
BASE = ["--init-std", "0.5", "--delta-p-halve-every", "5e6"]
VARIANTS = {
    "A": ("entropy 0.005, init std 0.5, δ_p halved every 5 M (the issue's starting point)",
          [*BASE, "--entropy-coef", "0.005"]),
    "B": ("A + action-std ceiling 1.0", [*BASE, "--entropy-coef", "0.005", "--max-std", "1.0"]),
    "C": ("B with entropy 0.002", [*BASE, "--entropy-coef", "0.002", "--max-std", "1.0"]),
    "D": ("no entropy bonus, action-std floor 0.2 instead",
          [*BASE, "--entropy-coef", "0", "--min-std", "0.2"]),
    "E": ("B with 3x256 actor and critic (the paper's network)",
          [*BASE, "--entropy-coef", "0.005", "--max-std", "1.0", "--hidden-dims", "256,256,256"]),
    "F": ("B with 2048 envs x 32 steps per update",
          [*BASE, "--entropy-coef", "0.005", "--max-std", "1.0", "--num-envs", "2048"]),
    # B is the cpu schedule since; G-K vary it one setting at a time, G is its idle baseline.
    "G": ("B (the cpu schedule) rerun on the idle machine: the baseline of H-K", []),
    "H": ("B with 2 epochs x 2 mini-batches per update (half the update time per sample)",
          ["--num-learning-epochs", "2", "--num-mini-batches", "2"]),
    "I": ("B with adaptive-KL target 0.005 (was 0.01)", ["--desired-kl", "0.005"]),
    "J": ("B with δ_p halved every 10 M steps (was 5 M)", ["--delta-p-halve-every", "1e7"]),
    "K": ("B with γ 0.995 (was 0.99): the failure score reaches 4 s back, not 2 s",
          ["--gamma", "0.995"]),
}
RESCORE_EPISODES = 1000
"""'val' episodes on which a variant's exported checkpoint is re-scored (failures are rare)."""


def run_variant(key: str, budget_min: float, threads: int, runs: Path) -> dict:
    description, overrides = VARIANTS[key]
    run_dir = runs / key
    argv = ["--config", CONFIG, "--schedule", "cpu", *overrides,
            "--time-budget-min", f"{budget_min:g}", "--val-every-min", "1",
            "--val-episodes", "200", "--eval-episodes", "0", "--threads", str(threads),
            "--no-tensorboard", "--run-dir", str(run_dir)]
    load_before = os.getloadavg()
    wall = None
    if not (run_dir / "policy.pt").is_file():
        ckpts = checkpoints(run_dir)
        if ckpts:
            argv += ["--resume", str(ckpts[-1])]
        t0 = time.monotonic()
        with open(runs / f"{key}.log", "a") as log:
            subprocess.run([sys.executable, str(ROOT / "training" / "train_rl.py"), *argv],
                           check=True, stdout=log, stderr=subprocess.STDOUT, cwd=ROOT)
        wall = time.monotonic() - t0
    vals = read_jsonl(run_dir / "val.jsonl")
    rescore = policy_file_on_val(run_dir / "policy.pt", RESCORE_EPISODES)
    progress = read_jsonl(run_dir / "progress.jsonl")
    best = max(vals, key=lambda r: r["val_reward_mean"])
    return {
        "variant": key, "description": description,
        "command": "python training/train_rl.py " + " ".join(argv),
        "env_steps": progress[-1]["env_steps"], "train_time_s": progress[-1]["train_time_s"],
        "wall_time_s": None if wall is None else round(wall, 1),
        "final_action_std": progress[-1]["action_std"], "final_lr": progress[-1]["lr"],
        "best_val": best["val_reward_mean"], "best_val_at_min": best["train_time_s"] / 60,
        "final_val": vals[-1]["val_reward_mean"], "val_failures_final": vals[-1]["val_failures"],
        "rescore_val": rescore,
        "loadavg_before": load_before, "loadavg_after": os.getloadavg(),
        "validations": vals,
    }


def merged(old: list[dict], new: list[dict]) -> list[dict]:
    """Rows of `old` with those of `new` replacing the same variant, in variant order."""
    rows = {r["variant"]: r for r in old} | {r["variant"]: r for r in new}
    return [rows[k] for k in sorted(rows)]


def markdown(rows: list[dict], budget_min: float) -> str:
    lines = [
        f"# CPU RL recipe sweep: quadrotor {CONFIG.split('_')[0]}, {budget_min:g} min each",
        "",
        "Generated by `bench/rl_sweep.py`. Training time = collection + PPO updates on the",
        "2-core CPU, 2 torch threads (load average before each run in the last column: the",
        "machine was shared); 'val' = mean reward on 200 validation episodes (seed 0,",
        "δ_p = 0.1), scored every training minute. No 'eval' episode was used.",
        "",
        "| variant | configuration | env-steps | train min | val @1 min | @3 min | @5 min | "
        "val @3 M steps | @6 M steps | best val | final val | final std | "
        f"best on {RESCORE_EPISODES} val (failures) | load before |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]

    def at(row, key, limit):
        """The last validation at or before `limit` (minutes or env-steps)."""
        pts = [v for v in row["validations"] if v[key] <= limit]
        return f"{pts[-1]['val_reward_mean']:.2f}" if pts else "-"

    for r in rows:
        big = r.get("rescore_val")
        rescore = f"{big['reward_mean']:.3f} ({big['failures']})" if big else "-"
        by_min = " | ".join(at(r, "train_time_s", m * 60 + 30) for m in (1, 3, 5))
        by_steps = " | ".join(at(r, "env_steps", s) for s in (3e6, 6e6))
        lines.append(
            f"| {r['variant']} | {r['description']} | {r['env_steps'] / 1e6:.1f} M | "
            f"{r['train_time_s'] / 60:.1f} | {by_min} | {by_steps} | "
            f"**{r['best_val']:.3f}** | {r['final_val']:.3f} | {r['final_action_std']:.2f} | "
            f"{rescore} | {r['loadavg_before'][0]:.2f} |")
    lines += ["", "Validation is by training time, so under a shared CPU the same minute is a "
              "different number of samples; the env-steps columns compare equal samples. "
              f"'best on {RESCORE_EPISODES} val': the exported checkpoint (best on the 200) "
              f"re-scored on {RESCORE_EPISODES} 'val' episodes, where rare divergences show "
              "(each costs ~0.1 of the mean); '-': not re-scored (run before this column)."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--budget-min", type=float, default=5.0)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--only", nargs="+", choices=sorted(VARIANTS))
    p.add_argument("--runs", type=Path, default=ROOT / "runs" / "rl_sweep")
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results")
    p.add_argument("--report-only", action="store_true",
                   help="rewrite rl_sweep.md from rl_sweep.json, train nothing")
    args = p.parse_args(argv)
    if args.report_only:
        rows = json.loads((args.out / "rl_sweep.json").read_text())
        (args.out / "rl_sweep.md").write_text(markdown(rows, args.budget_min))
        return 0
    args.runs.mkdir(parents=True, exist_ok=True)
    args.out.mkdir(parents=True, exist_ok=True)
    out_json = args.out / "rl_sweep.json"
    old = json.loads(out_json.read_text()) if out_json.is_file() else []
    rows = []
    for key in args.only or sorted(VARIANTS):
        print(f"variant {key}: {VARIANTS[key][0]} (load {os.getloadavg()[0]:.2f})", flush=True)
        rows.append(run_variant(key, args.budget_min, args.threads, args.runs))
        r = rows[-1]
        print(f"  {r['env_steps'] / 1e6:.1f} M steps, best val {r['best_val']:.3f} at "
              f"{r['best_val_at_min']:.1f} min, final {r['final_val']:.3f}", flush=True)
        all_rows = merged(old, rows)
        out_json.write_text(json.dumps(all_rows, indent=1) + "\n")
        (args.out / "rl_sweep.md").write_text(markdown(all_rows, args.budget_min))
    return 0


if __name__ == "__main__":
    sys.exit(main())
