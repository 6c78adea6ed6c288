#!/usr/bin/env python3
"""Do the shipped gain sets and policies reproduce their recorded rewards with the Warp kernels?

* Gain sets: every recorded held-out summary (`metadata.eval`, `eval_<task>`: 1000 'eval'
  episodes, seed 0, under the set's task / dynamics / DR), recomputed with the kernels in
  float32 (what tune_gc ran) and in float64.
* Policies: the recorded held-out mean reward (1000 'eval' episodes, seed 0), recomputed with
  the kernels in float32 (training.train_rl.evaluate).

Episodes whose float32 and float64 rewards differ by more than 1e-3 are listed: float32
rounding moves single chaotic episodes (their float64 kernels agree with the float64 oracle,
tests/quad_gc/test_geometric_kernel.py). Heavy (~10^7 vehicle-steps): run under the lock.

    flock /work/main/.git/heavy.lock python bench/shipped_rewards.py
"""

import json
import os
import sys
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT)] + [str(ROOT / "ros2_ws" / "src" / p)
                              for p in ("quad_sim", "quad_gc", "quad_rl", "quad_eval")]

from quad_gc.gains import list_gains, load_gains  # noqa: E402
from quad_rl.policy import list_policies, load_policy  # noqa: E402
from training.tune_gc import Evaluator, TuneConfig  # noqa: E402

TOL = 1e-3


def gain_rows():
    from quad_eval.metrics import summarize

    rows = []
    for vehicle in ("quadrotor", "aerial_manipulator"):
        for name in list_gains(vehicle):
            gains = load_gains(name, vehicle)
            seen = set()
            for key, rec in sorted(gains.metadata.items()):
                if not (key.startswith("eval") and isinstance(rec, dict)) or rec["task"] in seen:
                    continue
                seen.add(rec["task"])
                per, summary = {}, None
                for dtype in ("float32", "float64"):
                    cfg = TuneConfig(task=rec["task"], vehicle=vehicle, dynamics=rec["dynamics"],
                                     dr=float(rec["dr"]), mode=gains.mode,
                                     ff_derivatives=gains.ff_derivatives, dtype=dtype)
                    metrics = Evaluator(cfg, purpose=rec["purpose"], episodes=rec["episodes"],
                                        seed=rec["seed"]).metrics([gains])
                    per[dtype] = metrics.reward.double()
                    if dtype == "float32":
                        summary = summarize(metrics)
                moved = ((per["float32"] - per["float64"]).abs() > TOL).nonzero()
                row = {"kind": "gains", "vehicle": vehicle, "name": name, "task": rec["task"],
                       "recorded": rec["reward_mean"], "kernels_f32": summary["reward_mean"],
                       "kernels_f64": per["float64"].mean().item(),
                       "recorded_failures": rec["failures"], "failures": summary["failures"],
                       "episodes_moved_by_f32": moved.flatten().tolist()}
                row["delta_f32"] = row["kernels_f32"] - row["recorded"]
                rows.append(row)
                print(json.dumps(row), flush=True)
    return rows


def policy_rows():
    from training.rl_configs import config_from_dict
    from training.train_rl import evaluate

    rows = []
    for entry in list_policies():
        vehicle, name = entry.split("/")
        policy = load_policy(name, vehicle_name=vehicle)
        recorded = policy.metadata["eval"]
        cfg = config_from_dict(policy.metadata["config"])
        got = evaluate(policy, cfg, recorded["episodes"], recorded["seed"])
        row = {"kind": "policy", "vehicle": vehicle, "name": name,
               "recorded": recorded["reward_mean"], "kernels_f32": got["reward_mean"],
               "recorded_failures": recorded["failures"], "failures": got["failures"]}
        row["delta_f32"] = row["kernels_f32"] - row["recorded"]
        rows.append(row)
        print(json.dumps(row), flush=True)
    return rows


def main():
    torch.set_num_threads(int(os.environ.get("QUAD_BENCH_THREADS", torch.get_num_threads())))
    rows = gain_rows() + policy_rows()
    out = ROOT / "bench" / "results" / "shipped_rewards.json"
    out.write_text(json.dumps(rows, indent=2) + "\n")
    worst = max(abs(r["delta_f32"]) for r in rows)
    print(f"largest |kernels (float32) - recorded| = {worst:.2e} (target 1e-3); wrote {out}")


if __name__ == "__main__":
    main()
