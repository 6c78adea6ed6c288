"""Benchmark of the ROS loop (prints and records figures; never asserts on time).

    python bench/ros_loop.py [--episodes 3] [--steps 500] [--realtime-steps 500]
                             [--parity-episodes 100] [--out bench/results]

Measures, for the shipped GC-Opt-Liss-FF and RL-Opt-Liss-FF on the quadrotor (Lissajous):
* lockstep control steps per second, separate processes vs --single-process (wall time of each
  episode as measured by sim_node, start-up excluded);
* real time: the simulator's period jitter |period - 10 ms| (p50, p99), odometry -> command
  latency measured in sim_node from publishing the control-step odometry to receiving the
  command stamped with it (p50, p99), dropped commands (control steps without a command), and
  the controllers' own act() time;
* parity: metrics from the lockstep bag vs the batched offline rollout (max relative
  difference) on --parity-episodes episodes (a separate lockstep run of that many).
Results: JSON in bench/results/ros_loop-<UTC time>.json.
"""

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NS = "/quad"


def benchmark(args: list, runs: Path, name: str) -> Path:
    env = dict(os.environ)
    env.setdefault("ROS_LOG_DIR", str(runs / "roslog"))
    cmd = [sys.executable, "-m", "quad_eval.benchmark.cli", "--runs-dir", str(runs), "--name",
           name, "--no-report", "--quiet", *args]
    print("$", " ".join(cmd[1:]), flush=True)
    res = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"benchmark failed ({res.returncode}):\n{res.stderr[-3000:]}")
    return runs / name / "bag"


def episode_timing(bag: Path) -> dict:
    from quad_eval.bag import read_bag

    contents = read_bag(bag, topics=[f"{NS}/episode", f"{NS}/events"])
    ends = [json.loads(m.data) for _, m in contents.get(f"{NS}/episode")]
    ends = [e for e in ends if e["event"] == "end"]
    stats = [json.loads(m.data) for _, m in contents.get(f"{NS}/events")]
    stats = [e for e in stats if e.get("kind") == "controller_stats"]
    by_label = {}
    for e in ends:
        by_label.setdefault(e["label"], []).append(e)
    out = {}
    for label, es in by_label.items():
        steps = sum(e["steps_done"] for e in es)
        wall = sum(e["timing"]["wall_s"] for e in es)
        entry = {"episodes": len(es), "control_steps": steps, "wall_s": wall,
                 "control_steps_per_s": steps / wall}
        if "latency_ms" in es[0]["timing"]:
            t = es[-1]["timing"]
            entry |= {"jitter_ms": t["jitter_ms"], "period_ms": t["period_ms"],
                      "latency_ms": t["latency_ms"],
                      "dropped_commands": sum(e["timing"]["dropped_commands"] for e in es)}
        ids = {e["episode_id"] for e in es}
        acts = [s for s in stats if s.get("episode_id") in ids]
        if acts:
            entry["controller_act_ms"] = {k: acts[-1][k] for k in
                                          ("act_ms_p50", "act_ms_p99", "act_ms_max")}
        out[label] = entry
    return out


def parity(bag: Path, episodes: int, steps: int) -> dict:
    import torch

    from quad_eval.bag_metrics import analyze_bag
    from quad_eval.controllers import build_controller
    from quad_eval.rollout import RolloutConfig, rollout
    from quad_sim.episodes import make_episodes
    from quad_sim.vehicles import QUADROTOR

    torch.set_num_threads(1)
    result = analyze_bag(bag, NS)
    out = {}
    for kind, label in (("gc", "GC-Opt-Liss-FF"), ("rl", "RL-Opt-Liss-FF")):
        ctrl = build_controller(kind, label, QUADROTOR, dtype=torch.float64)
        ref = rollout(ctrl, make_episodes("lissajous", 0, range(episodes), dtype=torch.float64),
                      RolloutConfig(QUADROTOR, steps=steps)).metrics
        ros = result.metrics[label]
        rel = {}
        for name in ("reward", "pos_rmse", "yaw_rmse"):
            a, b = getattr(ros, name), getattr(ref, name)
            rel[name] = float(((a - b).abs() / b.abs().clamp(min=1e-12)).max())
        out[label] = {"episodes": episodes, "max_relative_difference": rel,
                      "failures_equal": bool(torch.equal(ros.failed, ref.failed))}
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--steps", type=int, default=500)
    p.add_argument("--realtime-steps", type=int, default=500)
    p.add_argument("--parity-episodes", type=int, default=100)
    p.add_argument("--out", default=str(ROOT / "bench" / "results"))
    p.add_argument("--parity-only", action="store_true", help="skip the timing runs")
    args = p.parse_args()
    runs = Path(tempfile.mkdtemp(prefix="ros_loop-"))
    common = ["--controllers", "gc,rl", "--steps", str(args.steps)]
    results = {"host": platform.node(), "cpus": os.cpu_count(),
               "load_average_at_start": os.getloadavg(),
               "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
               "episodes": args.episodes, "steps": args.steps}
    if not args.parity_only:
        bag = benchmark(common + ["--episodes", str(args.episodes)], runs, "separate")
        results["lockstep_separate_processes"] = episode_timing(bag)
        bag = benchmark(common + ["--episodes", str(args.episodes), "--single-process"], runs,
                        "single")
        results["lockstep_single_process"] = episode_timing(bag)
        bag = benchmark(["--controllers", "gc,rl", "--steps", str(args.realtime_steps),
                         "--episodes", "1", "--clock", "realtime", "--max-dropped", "1"],
                        runs, "realtime")  # a measurement: record the drops, do not fail
        results["realtime_separate_processes"] = episode_timing(bag)
    if args.parity_episodes > 0:
        bag = benchmark(common + ["--episodes", str(args.parity_episodes)], runs, "parity")
        results["parity"] = parity(bag, args.parity_episodes, args.steps)
        from quad_eval.bag_metrics import analyze_bag

        results["parity_bag_warnings"] = analyze_bag(bag, NS).warnings
    results["load_average_at_end"] = os.getloadavg()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"ros_loop-{time.strftime('%Y%m%d-%H%M%S', time.gmtime())}.json"
    path.write_text(json.dumps(results, indent=2))
    print(json.dumps(results, indent=2))
    print(f"written {path}")


if __name__ == "__main__":
    main()
