#!/usr/bin/env python3
"""Do the shipped gain sets and policies reproduce the held-out numbers their files record?

Every held-out summary a shipped file records (gain sets: `metadata.eval`, `eval_<task>`;
policies: `metadata.eval`; either: `eval_float64[_<task>]`, written by training.evaluate_gains /
training.evaluate_policy --dtype float64) is re-evaluated through quad_eval.evaluation on its
recorded condition (task, dynamics, DR level, purpose, seed, episodes, delta_p), in float64
and in float32. A record reproduces when the mean reward, the mean RMSEs and the failures of
the re-evaluation in the record's own precision are within TOLERANCE of it. A float32 record
is only reproducible on the code and machine that made it: float32 rounding moves single
chaotic Lissajous episodes by O(1) (bench/results/shipped_rewards.json, in git history); the
float64 numbers agree across the eager-torch -> Warp rewrite to ~1e-10.

    flock /work/main/.git/heavy.lock python bench/shipped_models.py [--only GC-Opt-Liss-FF]

Prints one line per record and writes bench/results/shipped_models.json (with the load).
Exits 0 when every shipped file has a float64 record and each reproduces to TOLERANCE (a
float32 record that differs is reported, not failed).
Heavy: ~25 records x 2 precisions x 1000 episodes.
"""

import argparse
import math
import os
import sys
import time
from pathlib import Path

import torch

from quad_eval.run_metadata import write_bench_record
from quad_gc.gains import find_gains, list_gains, load_gains
from quad_rl.policy import list_policies, load_policy, resolve_policy_path
from training.scoring import gains_records, recorded_condition, score_gains, score_policy
from training.train_config import config_from_dict

ROOT = Path(__file__).resolve().parents[1]
TOLERANCE = 1e-6
MEASURES = ("reward_mean", "pos_rmse_mean", "yaw_rmse_mean", "failures")
DTYPES = ("float64", "float32")


def records():
    """(kind, vehicle, name, key, record, recorded dtype, kernel, commit) of every shipped
    record; commit: the code that measured it (`eval_commit`, else the file's `commit`)."""
    out = []
    for vehicle in ("quadrotor", "aerial_manipulator"):
        for name in list_gains(vehicle):
            md = load_gains(name, vehicle).metadata
            commit = md.get("eval_commit") or md.get("commit")
            for (task, dtype), rec in gains_records(md).items():
                out.append(("gc", vehicle, name, f"eval ({task})", rec, dtype, "squared", commit))
    for entry in list_policies():
        vehicle, name = entry.split("/")
        md = load_policy(name, vehicle_name=vehicle).metadata
        kernel = config_from_dict(md["config"]).env.kernel
        for key in ("eval", "eval_float64"):
            if key in md:
                dtype = "float64" if key.endswith("float64") else "float32"
                out.append(
                    (
                        "rl",
                        vehicle,
                        name,
                        key,
                        md[key],
                        dtype,
                        kernel,
                        md.get("eval_commit") or md.get("commit"),
                    )
                )
    return out


def reevaluate(kind, vehicle, name, record, kernel, dtype) -> dict:
    cond = recorded_condition(record, vehicle, kernel, dtype)
    if kind == "gc":
        return score_gains(str(find_gains(name, vehicle)), cond)
    return score_policy(load_policy(resolve_policy_path(name, vehicle)), cond)


def differences(recorded: dict, got: dict) -> dict:
    """{measure: |got - recorded|} over MEASURES (two NaN RMSEs are equal: 0)."""
    out = {}
    for m in MEASURES:
        a, b = float(recorded[m]), float(got[m])
        out[m] = 0.0 if (a != a and b != b) else abs(a - b) if (a == a and b == b) else math.inf
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--only", nargs="+", help="model NAMEs to check (default: every one)")
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results")
    args = p.parse_args(argv)
    torch.set_num_threads(int(os.environ.get("QUAD_BENCH_THREADS", torch.get_num_threads())))
    load_before = os.getloadavg()
    rows = []
    for kind, vehicle, name, key, rec, rec_dtype, kernel, commit in records():
        if args.only and name not in args.only:
            continue
        t0 = time.perf_counter()
        row = {
            "kind": kind,
            "vehicle": vehicle,
            "name": name,
            "record": key,
            "recorded_commit": commit,
            "recorded_dtype": rec_dtype,
            "recorded": {m: rec[m] for m in MEASURES},
        }
        for dtype in DTYPES:
            got = reevaluate(kind, vehicle, name, rec, kernel, dtype)
            row[dtype] = {m: got[m] for m in MEASURES}
            row[f"abs_diff_{dtype}"] = differences(rec, got)
            row[f"max_abs_diff_{dtype}"] = max(row[f"abs_diff_{dtype}"].values())
        row["reproduces"] = row[f"max_abs_diff_{rec_dtype}"] <= TOLERANCE
        row["seconds"] = round(time.perf_counter() - t0, 1)
        rows.append(row)
        print(
            f"{kind} {vehicle:18s} {name:26s} {key:18s} recorded ({rec_dtype}) "
            f"{rec['reward_mean']:.6f} / {rec['failures']} | float64 "
            f"{row['float64']['reward_mean']:.6f} / {row['float64']['failures']} "
            f"(Δ {row['max_abs_diff_float64']:.1e}) | float32 "
            f"{row['float32']['reward_mean']:.6f} (Δ {row['max_abs_diff_float32']:.1e}; "
            f"reward Δ {row['abs_diff_float32']['reward_mean']:.1e}) | "
            f"{'reproduces' if row['reproduces'] else 'DIFFERS'}",
            flush=True,
        )
    ok = sum(r["reproduces"] for r in rows)
    f64 = [r for r in rows if r["recorded_dtype"] == "float64"]
    f64_ok = sum(r["reproduces"] for r in f64)
    print(
        f"{ok} of {len(rows)} records reproduce to {TOLERANCE:g} in their own precision; "
        f"float64 records (the ones that must): {f64_ok} of {len(f64)}"
    )
    write_bench_record(
        args.out,
        "shipped_models",
        {
            "tolerance": TOLERANCE,
            "measures": MEASURES,
            "loadavg_before": list(load_before),
            "torch_threads": torch.get_num_threads(),
            "rows": rows,
        },
    )
    # A float32 record that differs is expected after a code change (see the docstring);
    # a float64 one that differs, or a file with no float64 record, fails.
    files = {(r["kind"], r["vehicle"], r["name"]) for r in rows}
    covered = {(r["kind"], r["vehicle"], r["name"]) for r in f64}
    for kind, vehicle, name in sorted(files - covered):
        print(f"missing float64 record: {kind} {vehicle} {name}")
    return 0 if f64_ok == len(f64) and covered == files else 1


if __name__ == "__main__":
    sys.exit(main())
