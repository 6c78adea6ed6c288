"""What the RL campaign's own logs say about its speed levers, from the committed run folders.

    python bench/campaign_logs.py [--campaign campaign] [--out bench/results]

Reads every campaign/<run>/progress.jsonl and val.jsonl (no training, no lock needed) and
prints and writes bench/results/campaign_logs.json, per run:

  throughput   median end-to-end env-steps/s of its iterations (collection + PPO update) and
               the median seconds of each part; taken beside other work at nice 19 on a host
               that drifts, so not an idle-machine timing (that is bench/ppo_update_profile.py)
  validation   validations, their seconds and their share of the run's wall time
  lr           the adaptive learning rate after each update: median, the share of updates
               that end at the 1e-5 floor (an update at the floor barely moves the policy: an
               upper bound on the samples the swings waste), and the share of consecutive
               updates whose rate differs 10-fold or more
"""

import argparse
import statistics
from pathlib import Path

from quad_eval.run_metadata import write_bench_record
from training.runs import read_jsonl

REPO = Path(__file__).resolve().parents[1]
LR_FLOOR = 1e-5
"""rsl_rl's adaptive schedule never goes below this learning rate."""


def run_figures(run_dir: Path) -> dict | None:
    progress = read_jsonl(run_dir / "progress.jsonl")
    if not progress:
        return None
    vals = read_jsonl(run_dir / "val.jsonl")
    lr = [r["lr"] for r in progress]
    val_s = sum(r["val_s"] for r in vals)
    train_s = progress[-1]["train_time_s"]
    jumps = [max(a, b) / min(a, b) >= 10 for a, b in zip(lr, lr[1:], strict=False)]
    return {
        "iterations": len(progress),
        "env_steps": progress[-1]["env_steps"],
        "throughput": {
            "env_steps_per_s_median": round(statistics.median(r["steps_per_s"] for r in progress)),
            "collect_s_median": round(statistics.median(r["collect_s"] for r in progress), 3),
            "learn_s_median": round(statistics.median(r["learn_s"] for r in progress), 3),
        },
        "validation": {
            "validations": len(vals),
            "val_s": round(val_s, 1),
            "train_time_s": round(train_s, 1),
            "share_of_wall_time": round(val_s / (val_s + train_s), 4),
        },
        "lr": {
            "median": statistics.median(lr),
            "share_at_floor": round(sum(x <= 2 * LR_FLOOR for x in lr) / len(lr), 4),
            "share_tenfold_jumps": round(sum(jumps) / max(len(jumps), 1), 4),
        },
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--campaign", type=Path, default=REPO / "campaign")
    ap.add_argument("--out", type=Path, default=REPO / "bench" / "results")
    args = ap.parse_args(argv)
    runs = {}
    for run_dir in sorted(p for p in args.campaign.iterdir() if p.is_dir()):
        figures = run_figures(run_dir)
        if figures is None:
            continue
        runs[run_dir.name] = figures
        t, v, lr = figures["throughput"], figures["validation"], figures["lr"]
        print(
            f"{run_dir.name:45s} {t['env_steps_per_s_median']:6d} env-steps/s  validation "
            f"{v['share_of_wall_time']:.1%} of wall time  lr median {lr['median']:.1e}, at the "
            f"floor {lr['share_at_floor']:.0%}, 10-fold jumps {lr['share_tenfold_jumps']:.0%}"
        )
    if not runs:
        raise SystemExit(f"campaign_logs: no run with a progress.jsonl under {args.campaign}")
    write_bench_record(args.out, "campaign_logs", {"campaign": str(args.campaign), "runs": runs})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
