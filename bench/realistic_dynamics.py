#!/usr/bin/env python3
"""How a GC tuned under Simple dynamics fares under Realistic dynamics, and the motor lag.

For each gain set (default: quadrotor GC-Opt-Liss-FF, tuned under Simple,
GC-Opt-Liss-FF-Realistic and the hand-tuned GC-Man) it evaluates 1000 held-out Lissajous
episodes ('eval', seed 0): once under Simple dynamics and under Realistic dynamics with the
motor time constant tau_m in {0.01, 0.017 (SPEC.md), 0.03} s. The controller keeps its nominal
model (tau_m does not enter the law); only the simulated motors change.

    flock .git/heavy.lock python bench/realistic_dynamics.py [--episodes 1000]

Prints a table and writes bench/results/realistic_dynamics.json (with the load average).
"""

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path

import torch

from quad_eval.evaluation import Condition, evaluate
from quad_eval.run_metadata import write_bench_record
from quad_gc.controller import GeometricController
from quad_gc.gains import find_gains, load_gains
from quad_sim.vehicles import QUADROTOR

ROOT = Path(__file__).resolve().parents[1]

TAUS = (0.01, 0.017, 0.03)


def score(gains, vehicle, model: str, episodes: int) -> dict:
    """Summary on `episodes` 'eval' Lissajous episodes (seed 0) under dynamics MODEL."""
    cond = Condition(vehicle, "lissajous", model, purpose="eval", episodes=episodes)
    return evaluate(GeometricController(gains, vehicle), cond).summary()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--gains", nargs="+", default=["GC-Opt-Liss-FF", "GC-Opt-Liss-FF-Realistic", "GC-Man"]
    )
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    load_before = os.getloadavg()
    rows = []
    for name in args.gains:
        gains = load_gains(name, "quadrotor")
        conditions = [("simple", QUADROTOR.motor_time_constant)] + [("realistic", t) for t in TAUS]
        for model, tau in conditions:
            vehicle = dataclasses.replace(QUADROTOR, motor_time_constant=tau)
            t0 = time.perf_counter()
            s = score(gains, vehicle, model, args.episodes)
            row = {
                "gains": name,
                "tuned_dynamics": gains.metadata.get("dynamics"),
                "dynamics": model,
                "tau_m": tau if model == "realistic" else None,
                "seconds": round(time.perf_counter() - t0, 1),
                **s,
            }
            rows.append(row)
            label = f"realistic tau_m={tau:g}" if model == "realistic" else "simple"
            print(
                f"{name:28s} {label:24s} reward {s['reward_mean']:7.3f} ± "
                f"{s['reward_std']:.3f}  pos RMSE {s['pos_rmse_mean']:.3f} m  "
                f"failures {s['failures']}",
                flush=True,
            )
    write_bench_record(
        args.out,
        "realistic_dynamics",
        {
            "episodes": args.episodes,
            "purpose": "eval",
            "seed": 0,
            "gain_files": {
                n: str(find_gains(n, "quadrotor").relative_to(ROOT)) for n in args.gains
            },
            "loadavg_before": load_before,
            "loadavg_after": os.getloadavg(),
            "torch_threads": 1,
            "rows": rows,
        },
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
