#!/usr/bin/env python3
"""Issue 25's ROS rows in one command (prints and records figures; never asserts on time).

    flock /work/main/.git/heavy.lock python bench/ros_loop.py
    flock /work/main/.git/heavy.lock python bench/ros_loop.py --baseline /path/to/old/checkout

Rows, for the shipped GC-Opt-Liss-FF and RL-Opt-Liss-FF on the quadrotor (Lissajous):
* lockstep control steps per second in one process (--single-process) and in separate
  processes (wall time of each episode as sim_node measures it, start-up excluded);
* real time: odometry -> command latency p99 (from sim_node publishing a control-step odometry
  to receiving the command stamped with it), the simulator's period jitter and dropped
  commands;
* the wall time of the default `ros2 run quad_eval benchmark` (20 episodes of GC and RL, with
  its report), start-up included;
* optionally (--parity-episodes N) the lockstep bag's metrics against the batched rollout.

With --baseline every row is measured alternating between the baseline checkout (its packages,
this script: quad_eval.checkout_env) and this one, --repeats times, best of each kept.
Writes bench/results/ros_loop.json (quad_eval.run_metadata.write_bench_record).
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NS = "/quad"

ROWS = {
    "lockstep_single_process_steps_per_s": (
        "ROS lockstep, one process (control steps/s)",
        1000.0,
        "min",
    ),
    "lockstep_separate_processes_steps_per_s": (
        "ROS lockstep, separate processes (control steps/s)",
        600.0,
        "min",
    ),
    "realtime_latency_p99_ms": ("real-time odometry -> command latency p99 (ms)", 2.0, "max"),
    "realtime_dropped_commands": ("real-time dropped commands", 0, "max"),
    "realtime_jitter_p99_ms": ("real-time period jitter p99 (ms)", None, "max"),
    "default_benchmark_s": ("default `ros2 run quad_eval benchmark` (s)", 45.0, "max"),
}
"""Row key -> (label, issue-25 target, whether the target is a maximum or a minimum)."""


def benchmark(root: Path | None, args: list, runs: Path, name: str) -> tuple[Path, float, str]:
    """Run the benchmark CLI of checkout `root` (None: this one); (bag path, wall s, stdout)."""
    from quad_eval.checkout_env import checkout_environment

    env = checkout_environment(root)
    env.setdefault("ROS_LOG_DIR", str(runs / "roslog"))
    cmd = [
        sys.executable,
        "-m",
        "quad_eval.benchmark.cli",
        "--runs-dir",
        str(runs),
        "--name",
        name,
        "--quiet",
        *args,
    ]
    start = time.perf_counter()
    res = subprocess.run(cmd, env=env, cwd=str(root or ROOT), capture_output=True, text=True)
    wall = time.perf_counter() - start
    if res.returncode != 0:
        raise SystemExit(
            f"benchmark failed ({res.returncode}) in {root or ROOT}:\n{res.stderr[-3000:]}"
        )
    return runs / name / "bag", wall, res.stdout


def wall_split(stdout: str, total_s: float) -> dict:
    """Where the default benchmark's wall time goes, from its last lines: the episodes
    (start-up included) and the report (None where that checkout does not print it)."""
    episodes = re.search(r"control steps in ([\d.]+) s", stdout)
    report = re.search(r"^report \(.*\) in ([\d.]+) s", stdout, re.M)
    return {
        "total_s": total_s,
        "episodes_s": float(episodes.group(1)) if episodes else None,
        "report_s": float(report.group(1)) if report else None,
    }


def episode_timing(bag: Path) -> dict:
    """Per controller label: control steps/s over its episodes and, in real time, the
    latency / jitter percentiles and dropped commands of its episodes (worst p99)."""
    from quad_eval.bag import read_bag

    contents = read_bag(bag, topics=[f"{NS}/episode"])
    ends = [json.loads(m.data) for _, m in contents.get(f"{NS}/episode")]
    out = {}
    for e in (e for e in ends if e["event"] == "end"):
        entry = out.setdefault(e["label"], {"control_steps": 0, "wall_s": 0.0, "episodes": 0})
        entry["control_steps"] += e["steps_done"]
        entry["wall_s"] += e["timing"]["wall_s"]
        entry["episodes"] += 1
        if "latency_ms" in e["timing"]:
            t = e["timing"]
            entry["latency_p99_ms"] = max(entry.get("latency_p99_ms", 0.0), t["latency_ms"]["p99"])
            entry["jitter_p99_ms"] = max(entry.get("jitter_p99_ms", 0.0), t["jitter_ms"]["p99"])
            entry["dropped_commands"] = entry.get("dropped_commands", 0) + t["dropped_commands"]
    for entry in out.values():
        entry["control_steps_per_s"] = entry["control_steps"] / entry["wall_s"]
    return out


def measure_tree(root: Path | None, args, runs: Path) -> tuple[dict, dict]:
    """(rows, per-controller details) of one checkout."""
    common = ["--controllers", "gc,rl", "--steps", str(args.steps), "--no-report"]
    details = {}
    bag, _, _ = benchmark(
        root, common + ["--episodes", str(args.episodes), "--single-process"], runs, "single"
    )
    details["single"] = episode_timing(bag)
    bag, _, _ = benchmark(root, common + ["--episodes", str(args.episodes)], runs, "separate")
    details["separate"] = episode_timing(bag)
    bag, _, _ = benchmark(
        root,
        [
            "--controllers",
            "gc,rl",
            "--steps",
            str(args.realtime_steps),
            "--episodes",
            "1",
            "--clock",
            "realtime",
            "--max-dropped",
            "1",
            "--no-report",
        ],
        runs,
        "realtime",
    )
    details["realtime"] = episode_timing(bag)
    rt = details["realtime"].values()
    rows = {
        "lockstep_single_process_steps_per_s": min(
            e["control_steps_per_s"] for e in details["single"].values()
        ),
        "lockstep_separate_processes_steps_per_s": min(
            e["control_steps_per_s"] for e in details["separate"].values()
        ),
        "realtime_latency_p99_ms": max(e["latency_p99_ms"] for e in rt),
        "realtime_jitter_p99_ms": max(e["jitter_p99_ms"] for e in rt),
        "realtime_dropped_commands": sum(e["dropped_commands"] for e in rt),
    }
    if not args.skip_default:
        _, total, stdout = benchmark(root, [], runs, "default")
        rows["default_benchmark_s"] = total
        details["default"] = wall_split(stdout, total)
    return rows, details


def parity(bag: Path, episodes: int, steps: int) -> dict:
    """Max relative difference of the bag's metrics from the batched rollout (float64)."""
    import torch

    from quad_eval.bag_metrics import analyze_bag
    from quad_eval.controllers import build_controller
    from quad_eval.rollout import RolloutConfig, rollout
    from quad_sim.episodes import make_episodes
    from quad_sim.vehicles import QUADROTOR

    result = analyze_bag(bag, NS)
    out = {}
    for kind, label in (("gc", "GC-Opt-Liss-FF"), ("rl", "RL-Opt-Liss-FF")):
        ctrl = build_controller(kind, label, QUADROTOR, dtype=torch.float64)
        ref = rollout(
            ctrl,
            make_episodes("lissajous", 0, range(episodes), dtype=torch.float64),
            RolloutConfig(QUADROTOR, steps=steps),
        ).metrics
        ros = result.metrics[label]
        rel = {
            name: float(
                (
                    (getattr(ros, name) - getattr(ref, name)).abs()
                    / getattr(ref, name).abs().clamp(min=1e-12)
                ).max()
            )
            for name in ("reward", "pos_rmse", "yaw_rmse")
        }
        out[label] = {
            "episodes": episodes,
            "max_relative_difference": rel,
            "failures_equal": bool(torch.equal(ros.failed, ref.failed)),
        }
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--baseline", type=Path, help="checkout to measure before this one")
    p.add_argument("--repeats", type=int, default=1, help="alternations per tree")
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--steps", type=int, default=500)
    p.add_argument("--realtime-steps", type=int, default=500)
    p.add_argument(
        "--skip-default",
        action="store_true",
        help="skip the default-benchmark wall time row (~1 min per tree)",
    )
    p.add_argument("--parity-episodes", type=int, default=0)
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results")
    p.add_argument("--name", default="ros_loop")
    args = p.parse_args(argv)
    from quad_eval.baseline_rows import best_of, rows_table

    trees = {"after": None} if args.baseline is None else {"before": args.baseline, "after": None}
    record = {
        "load_average_before": os.getloadavg(),
        "cpus": os.cpu_count(),
        "episodes": args.episodes,
        "steps": args.steps,
        "repeats": args.repeats,
    }
    best, details = {n: None for n in trees}, {}
    with tempfile.TemporaryDirectory(prefix="ros_loop-") as tmp:
        for r in range(args.repeats):
            for name, root in trees.items():
                runs = Path(tmp) / f"{name}-{r}"
                rows, details[f"{name}-{r}"] = measure_tree(root, args, runs)
                print(f"[{r + 1}/{args.repeats}] {name}: " + json.dumps(rows), flush=True)
                best[name] = best_of(ROWS, best[name], rows)
        if args.parity_episodes > 0:
            bag, _, _ = benchmark(
                None,
                [
                    "--controllers",
                    "gc,rl",
                    "--steps",
                    str(args.steps),
                    "--episodes",
                    str(args.parity_episodes),
                    "--no-report",
                ],
                Path(tmp) / "parity",
                "parity",
            )
            record["parity"] = parity(bag, args.parity_episodes, args.steps)
    record["rows"] = rows_table(ROWS, best)
    record["details"] = details
    record["load_average_after"] = os.getloadavg()
    if args.baseline is not None:
        from quad_eval.run_metadata import git_commit

        record["baseline"] = {"path": str(args.baseline), **git_commit(args.baseline)}
    for row in record["rows"].values():
        print(
            f"{row['label']:55s} "
            + "  ".join(f"{n} {row[n]:.4g}" for n in trees if row[n] is not None)
        )
    from quad_eval.run_metadata import write_bench_record

    write_bench_record(args.out, args.name, record)


if __name__ == "__main__":
    main()
