#!/usr/bin/env python3
"""Judge a recipe change at the full budget and over seeds: 30-minute runs scored on 1000 'val'.

    flock .git/heavy.lock python bench/rl_seeds.py [--only L] [--seeds 0 1] [--budget-min 30]
    python bench/rl_seeds.py --report-only

The 5-minute sweep (bench/rl_sweep.py) cannot judge a change that acts late in training, and one
run cannot tell a recipe from its luck: three runs of the cpu schedule span 12.8-13.5 on 'val'.
Each variant here is `training/train_rl.py --schedule cpu` plus its overrides, trained for
--budget-min training minutes per seed (resuming an interrupted run) and validated every minute
on --val-episodes 'val' episodes (seed 0, δ_p = 0.1); its best validation is the checkpoint it
would ship. A run directory that already holds policy.pt is read, not retrained, and only its
validations within the budget count (so a longer run of the same recipe can be linked in as
<runs>/<variant>-s<seed>). The bars to beat are scored on the same 'val' episodes: GC-Opt-Liss-FF
and the shipped policy. Nothing here looks at 'eval' episodes.

Writes bench/results/rl_seeds.json (every validation of every run, env-steps, load average),
bench/results/rl_seeds.md (the table) and bench/results/rl_seeds.png (the 'val' curves).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from training.rl_configs import get_config
from training.runs import checkpoints, read_jsonl
from training.scoring import gc_on_episodes, policy_file_on_val

ROOT = Path(__file__).resolve().parents[1]
CONFIG = "RL-Opt-Liss-FF_quadrotor"
GAINS = "GC-Opt-Liss-FF"
SHIPPED = ROOT / "ros2_ws/src/quad_rl/config/policies/quadrotor/RL-Opt-Liss-FF.pt"
VARIANTS = {
    "recipe": ("the cpu schedule (variant B of rl_sweep.md)", []),
    "L": ("recipe + action-std ceiling 0.2 once δ_p has reached 0.1 (from ~15 M steps)",
          ["--final-max-std", "0.2"]),
    "M": ("recipe + γ 0.995: a divergence 2.5-5 s after the manoeuvre that starts a tumble is "
          "discounted by 0.28-0.53 instead of 0.08-0.28", ["--gamma", "0.995"]),
}


def train(variant: str, seed: int, budget_min: float, val_episodes: int, run_dir: Path,
          log: Path) -> float | None:
    """Train (or resume) one run unless it holds policy.pt; its wall time in s (None: read)."""
    if (run_dir / "policy.pt").is_file():
        return None
    argv = ["--config", CONFIG, "--schedule", "cpu", "--seed", str(seed), *VARIANTS[variant][1],
            "--time-budget-min", f"{budget_min:g}", "--val-every-min", "1",
            "--val-episodes", str(val_episodes), "--eval-episodes", "0", "--threads", "2",
            "--no-tensorboard", "--run-dir", str(run_dir)]
    ckpts = checkpoints(run_dir)
    if ckpts:
        argv += ["--resume", str(ckpts[-1])]
    t0 = time.monotonic()
    with open(log, "a") as f:
        subprocess.run([sys.executable, str(ROOT / "training" / "train_rl.py"), *argv],
                       check=True, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT)
    return time.monotonic() - t0


def _shown(path: Path) -> str:
    """PATH (links resolved) relative to the repository when inside it."""
    path = path.resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def summarize_run(variant: str, seed: int, run_dir: Path, budget_min: float) -> dict:
    """Best / half-budget / final validation of a run within the budget (+30 s for the final
    validation), its env-steps and action std there, and the command lines that trained it."""
    limit = budget_min * 60 + 30
    vals = [v for v in read_jsonl(run_dir / "val.jsonl") if v["train_time_s"] <= limit]
    progress = [p for p in read_jsonl(run_dir / "progress.jsonl") if p["train_time_s"] <= limit]
    if not vals or not progress:
        raise SystemExit(f"rl_seeds: run '{run_dir}' has no validation within {budget_min:g} min")
    best = max(vals, key=lambda v: v["val_reward_mean"])
    half = [v for v in vals if v["train_time_s"] <= budget_min * 30 + 30]
    configs = [run_dir / "config.json", run_dir / "config-resume.json"]
    return {
        "variant": variant, "seed": seed, "run_dir": _shown(run_dir),
        "commands": [json.loads(c.read_text())["command"] for c in configs if c.is_file()],
        "val_episodes": vals[-1]["val_episodes"],
        "env_steps": progress[-1]["env_steps"], "train_time_s": progress[-1]["train_time_s"],
        "best_val": best["val_reward_mean"], "best_val_failures": best["val_failures"],
        "best_val_at_min": best["train_time_s"] / 60,
        "half_val": half[-1]["val_reward_mean"] if half else None,
        "final_val": vals[-1]["val_reward_mean"], "final_action_std": progress[-1]["action_std"],
        "validations": vals,
    }


def references(val_episodes: int) -> dict:
    """GC-Opt-Liss-FF and the shipped policy on the same 'val' episodes."""
    cfg = get_config(CONFIG, "cpu")
    gc = gc_on_episodes(GAINS, cfg, val_episodes)
    shipped = policy_file_on_val(SHIPPED, val_episodes)
    return {"gc": {"gains": GAINS, "episodes": val_episodes, "reward_mean": gc["reward_mean"]},
            "shipped": {"policy": str(SHIPPED.relative_to(ROOT)), **shipped}}


def markdown(result: dict) -> str:
    rows, ref, budget = result["rows"], result["references"], result["budget_min"]
    n = rows[0]["val_episodes"] if rows else result["val_episodes"]
    lines = [
        f"# Recipe changes at the full budget: quadrotor {CONFIG.split('_')[0]}, "
        f"{budget:g} training min per seed",
        "",
        "Generated by `bench/rl_seeds.py`. 'val' = mean reward on "
        f"{n} validation episodes (seed 0, δ_p = 0.1), scored every training minute; the best "
        "validation is the checkpoint a run would ship. No 'eval' episode was used.",
        "",
        f"Bars on the same {n} 'val' episodes: {ref['gc']['gains']} "
        f"**{ref['gc']['reward_mean']:.3f}**; the shipped policy "
        f"**{ref['shipped']['reward_mean']:.3f}** ({ref['shipped']['failures']} failures).",
        "",
        "| variant | configuration | seed | env-steps | best val (failures) | at min | "
        f"val @{budget / 2:g} min | final val | final − best | final std |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        half = "-" if r["half_val"] is None else f"{r['half_val']:.3f}"
        lines.append(
            f"| {r['variant']} | {VARIANTS[r['variant']][0]} | {r['seed']} | "
            f"{r['env_steps'] / 1e6:.1f} M | **{r['best_val']:.3f}** ({r['best_val_failures']}) | "
            f"{r['best_val_at_min']:.1f} | {half} | {r['final_val']:.3f} | "
            f"{r['final_val'] - r['best_val']:+.3f} | {r['final_action_std']:.2f} |")
    lines += ["", "Until a change acts (L: until δ_p reaches 0.1), its runs run the recipe's code, "
              f"so the gap at {budget / 2:g} min between rows is run-to-run spread.",
              "", "| variant | seeds | mean of best val | min | max |", "|---|---|---|---|---|"]
    for variant in VARIANTS:
        best = [r["best_val"] for r in rows if r["variant"] == variant]
        if best:
            lines.append(f"| {variant} | {len(best)} | {statistics.fmean(best):.3f} | "
                         f"{min(best):.3f} | {max(best):.3f} |")
    lines += ["", "Commands (each row's run, as recorded in its run directory):", ""]
    lines += [f"- {r['variant']} s{r['seed']}: `{c}`" for r in rows for c in r["commands"]]
    return "\n".join(lines) + "\n"


def plot(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    styles = {"recipe": "-", "L": "--", "M": "-."}
    for r in result["rows"]:
        v = r["validations"]
        ax.plot([p["train_time_s"] / 60 for p in v], [p["val_reward_mean"] for p in v],
                styles.get(r["variant"], ":"), marker=".", label=f"{r['variant']} seed {r['seed']}")
    ref = result["references"]
    ax.axhline(ref["gc"]["reward_mean"], color="k", lw=1, label=ref["gc"]["gains"])
    ax.axhline(ref["shipped"]["reward_mean"], color="grey", lw=1, ls=":", label="shipped policy")
    ax.set_ylim(max(5.0, ax.get_ylim()[0]), 15)      # the first minutes fly far below
    ax.set_xlabel("training time (min)")
    ax.set_ylabel("'val' mean reward")
    ax.set_title(f"{CONFIG}: recipe changes at the full budget")
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write(result: dict, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "rl_seeds.json").write_text(json.dumps(result, indent=1) + "\n")
    (out / "rl_seeds.md").write_text(markdown(result))
    plot(result, out / "rl_seeds.png")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--only", nargs="+", choices=sorted(VARIANTS), help="variants to run")
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    p.add_argument("--budget-min", type=float, default=30.0)
    p.add_argument("--val-episodes", type=int, default=1000)
    p.add_argument("--runs", type=Path, default=ROOT / "runs" / "rl_seeds")
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results")
    p.add_argument("--report-only", action="store_true",
                   help="rewrite rl_seeds.md/.png from rl_seeds.json, train nothing")
    args = p.parse_args(argv)
    if args.budget_min <= 0 or args.val_episodes < 1:
        p.error("--budget-min must be positive and --val-episodes >= 1")
    out_json = args.out / "rl_seeds.json"
    if args.report_only:
        if not out_json.is_file():
            p.error(f"--report-only: '{out_json}' does not exist")
        write(json.loads(out_json.read_text()), args.out)
        return 0
    args.runs.mkdir(parents=True, exist_ok=True)
    old = json.loads(out_json.read_text()) if out_json.is_file() else {"rows": []}
    kept = {(r["variant"], r["seed"]): r for r in old["rows"]}
    refs = old.get("references")
    if not refs or refs["gc"]["episodes"] != args.val_episodes:
        refs = references(args.val_episodes)
    for variant in args.only or list(VARIANTS):
        for seed in args.seeds:
            run_dir = args.runs / f"{variant}-s{seed}"
            load = os.getloadavg()
            print(f"{variant} seed {seed}: {VARIANTS[variant][0]} (load {load[0]:.2f})",
                  flush=True)
            wall = train(variant, seed, args.budget_min, args.val_episodes, run_dir,
                         args.runs / f"{variant}-s{seed}.log")
            row = summarize_run(variant, seed, run_dir, args.budget_min)
            row.update(wall_time_s=None if wall is None else round(wall, 1),
                       loadavg_before=load, loadavg_after=os.getloadavg())
            kept[(variant, seed)] = row
            print(f"  {row['env_steps'] / 1e6:.1f} M steps, best val {row['best_val']:.3f} "
                  f"({row['best_val_failures']} failures) at {row['best_val_at_min']:.1f} min, "
                  f"final {row['final_val']:.3f}", flush=True)
            rows = sorted(kept.values(), key=lambda r: (list(VARIANTS).index(r["variant"]),
                                                        r["seed"]))
            result = {"config": CONFIG, "budget_min": args.budget_min,
                      "val_episodes": args.val_episodes, "rows": rows,
                      "references": refs}
            write(result, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
