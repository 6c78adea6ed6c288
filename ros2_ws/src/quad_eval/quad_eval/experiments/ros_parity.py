"""Best of the best through the ROS nodes: the first N of the same 'eval' episodes run by
`benchmark` (separate node processes, lockstep), scored from the bag by `analyze`, and compared
episode by episode with the batched offline rollout (float64 on both sides, as the parity
tests): the bag-based metrics must equal the offline ones."""

import json
import subprocess
import sys
from pathlib import Path

import torch

from quad_eval.experiments.stats import TRACKING_MEASURES

TOLERANCE = 1e-6
"""Largest accepted relative difference between bag and offline metrics."""


def _offline(model, vehicle_name: str, episodes: int, seed: int, steps: int):
    from quad_eval.controllers import build_controller
    from quad_eval.rollout import RolloutConfig, rollout
    from quad_sim.episodes import make_episodes
    from quad_sim.vehicles import load_vehicle

    vehicle = load_vehicle(vehicle_name)
    ctrl = build_controller(model.kind, model.name, vehicle, dtype=torch.float64)
    eps = make_episodes("lissajous", seed, range(episodes), purpose="eval", dtype=torch.float64)
    with torch.inference_mode():
        return rollout(ctrl, eps, RolloutConfig(vehicle, steps=steps)).metrics


def ros_parity(result, out: Path, episodes: int, timeout_s: float = 3600.0) -> tuple[str, bool]:
    """Run the parity for every vehicle of the best-of-the-best result; returns (Markdown
    section, passed). Writes <out>/best/ros_parity.json and the runs under <out>/best/ros/."""
    from quad_eval.bag_metrics import analyze_bag

    o = result.options
    runs = out / "best" / "ros"
    lines = ["#### Through the ROS nodes (parity)\n",
             f"The first {episodes} of the same 'eval' episodes (seed {o.seed}) run through the "
             "node stack (`benchmark`: sim_node, trajectory_node, the controller nodes, the "
             "recorder; lockstep), scored from the bag alone (`analyze`), against the batched "
             f"offline rollout of the same episodes (float64 both). Pass: every per-episode "
             f"metric within a relative {TOLERANCE:g} and the same failures.\n",
             "| vehicle | controller | episodes | max rel. diff reward | pos RMSE | yaw RMSE | "
             "same failures | parity |", "|---|---|---|---|---|---|---|---|"]
    record, passed = {}, True
    for cond in result.experiment.conditions:
        models = [m for m, c in result.experiment.cells if c == cond and result.has(m)]
        if not models:
            continue
        name = f"{cond.vehicle}-{o.seed}-{episodes}"
        bag = runs / name / "bag"
        if not bag.exists():
            cmd = [sys.executable, "-m", "quad_eval.benchmark.cli", "--controllers",
                   ",".join(f"{m.kind}:{m.name}" for m in models), "--vehicle", cond.vehicle,
                   "--task", "lissajous", "--seed", str(o.seed), "--episodes", str(episodes),
                   "--steps", str(o.steps), "--runs-dir", str(runs), "--name", name,
                   "--no-report", "--quiet"]
            print("experiments: $ " + " ".join(cmd[1:]), file=sys.stderr, flush=True)
            res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
            if res.returncode != 0:
                raise RuntimeError(f"benchmark failed ({res.returncode}): {res.stderr[-2000:]}")
        bag_result = analyze_bag(bag)
        for m in models:
            ros = bag_result.metrics[m.name]
            ref = _offline(m, cond.vehicle, episodes, o.seed, o.steps)
            rel = {k: float(((getattr(ros, k) - getattr(ref, k)).abs()
                             / getattr(ref, k).abs().clamp(min=1e-12)).max())
                   for k in TRACKING_MEASURES}
            same = bool(torch.equal(ros.failed, ref.failed))
            ok = same and all(v <= TOLERANCE for v in rel.values())
            passed &= ok
            record[f"{cond.vehicle}/{m.label}"] = {"episodes": episodes, "bag": str(bag),
                                                   "max_relative_difference": rel,
                                                   "failures_equal": same, "passed": ok}
            lines.append(f"| {cond.vehicle} | {m.label} | {episodes} | "
                         + " | ".join(f"{rel[k]:.1e}" for k in TRACKING_MEASURES)
                         + f" | {same} | **{'pass' if ok else 'FAIL'}** |")
    (out / "best" / "ros_parity.json").write_text(json.dumps(record, indent=2) + "\n")
    return "\n".join(lines) + "\n", passed
