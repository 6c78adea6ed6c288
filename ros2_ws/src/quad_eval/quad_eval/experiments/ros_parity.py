"""Best of the best through the ROS nodes: the first N of the same 'eval' episodes run by
`benchmark` (separate node processes, lockstep), scored from the bag by `analyze`, and compared
episode by episode with the batched offline rollout (float64 on both sides, as the parity
tests): the bag-based metrics must equal the offline ones, episode index by episode index (a
bag that lacks an episode, or holds one twice, fails the parity saying so)."""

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
    from quad_eval.evaluation import Condition, evaluate

    cond = Condition(
        vehicle_name,
        "lissajous",
        purpose="eval",
        seed=seed,
        episodes=episodes,
        steps=steps,
        dtype="float64",
    )
    ctrl = build_controller(model.kind, model.name, cond.vehicle_params, dtype=torch.float64)
    return evaluate(ctrl, cond).metrics


def bag_values(rows: list[dict], label: str, episodes: int) -> dict:
    """Per-episode values of controller `label` in a bag's rows (quad_eval.bag_metrics), in
    episode index order 0..episodes-1: {measure: (episodes,) float64, 'failed': (episodes,)
    bool}. Raises ValueError (one line) when the scored indices are not exactly those."""
    scored = [r for r in rows if r["label"] == label and r["reward"] != ""]
    by_index = {int(r["index"]): r for r in scored}
    expected = list(range(episodes))
    if len(scored) != episodes or sorted(by_index) != expected:
        missing = sorted(set(expected) - set(by_index))
        extra = sorted(set(by_index) - set(expected))
        raise ValueError(
            f"{label}: the bag holds {len(scored)} scored episodes (indices "
            f"{sorted(int(r['index']) for r in scored)}) where the offline rollout "
            f"has {episodes} (0..{episodes - 1})"
            + (f"; missing {missing}" if missing else "")
            + (f"; unexpected {extra}" if extra else "")
            + ": not compared"
        )
    values = {
        k: torch.tensor([float(by_index[i][k]) for i in expected], dtype=torch.float64)
        for k in TRACKING_MEASURES
    }
    return values | {"failed": torch.tensor([bool(by_index[i]["failed"]) for i in expected])}


def compare(ros: dict, ref) -> tuple[dict, bool]:
    """Largest relative difference per measure between the bag's values (bag_values) and the
    offline metrics of the same episodes, and whether the failures are the same."""
    rel = {
        k: float(
            (
                (ros[k] - getattr(ref, k).double()).abs()
                / getattr(ref, k).double().abs().clamp(min=1e-12)
            ).max()
        )
        for k in TRACKING_MEASURES
    }
    return rel, bool(torch.equal(ros["failed"], ref.failed.cpu()))


def ros_parity(result, out: Path, episodes: int, timeout_s: float = 3600.0) -> tuple[str, bool]:
    """Run the parity for every vehicle of the best-of-the-best result; returns (Markdown
    section, passed). Writes <out>/best/ros_parity.json and the runs under <out>/best/ros/."""
    from quad_eval.bag_metrics import analyze_bag

    o = result.options
    runs = out / "best" / "ros"
    lines = [
        "#### Through the ROS nodes (parity)\n",
        f"The first {episodes} of the same 'eval' episodes (seed {o.seed}) run through the "
        "node stack (`benchmark`: sim_node, trajectory_node, the controller nodes, the "
        "recorder; lockstep), scored from the bag alone (`analyze`), against the batched "
        f"offline rollout of the same episodes (float64 both). Pass: every per-episode "
        f"metric within a relative {TOLERANCE:g} and the same failures.\n",
        "| vehicle | controller | episodes | max rel. diff reward | pos RMSE | yaw RMSE | "
        "same failures | parity |",
        "|---|---|---|---|---|---|---|---|",
    ]
    record, passed = {}, True
    for cond in result.experiment.conditions:
        models = [m for m, c in result.experiment.cells if c == cond and result.has(m)]
        if not models:
            continue
        name = f"{cond.vehicle}-{o.seed}-{episodes}"
        bag = runs / name / "bag"
        if not bag.exists():
            cmd = [
                sys.executable,
                "-m",
                "quad_eval.benchmark.cli",
                "--controllers",
                ",".join(f"{m.kind}:{m.name}" for m in models),
                "--vehicle",
                cond.vehicle,
                "--task",
                "lissajous",
                "--seed",
                str(o.seed),
                "--episodes",
                str(episodes),
                "--steps",
                str(o.steps),
                "--runs-dir",
                str(runs),
                "--name",
                name,
                "--no-report",
                "--quiet",
            ]
            print("experiments: $ " + " ".join(cmd[1:]), file=sys.stderr, flush=True)
            res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
            if res.returncode != 0:
                raise RuntimeError(f"benchmark failed ({res.returncode}): {res.stderr[-2000:]}")
        bag_result = analyze_bag(bag)
        for m in models:
            try:
                ros = bag_values(bag_result.rows, m.name, episodes)
            except ValueError as exc:
                print(
                    f"experiments: ERROR: ROS parity {cond.vehicle}: {exc} (bag {bag})",
                    file=sys.stderr,
                )
                passed = False
                record[f"{cond.vehicle}/{m.label}"] = {
                    "episodes": episodes,
                    "bag": str(bag),
                    "error": str(exc),
                    "passed": False,
                }
                lines.append(
                    f"| {cond.vehicle} | {m.label} | {episodes} | {exc} | | | | **FAIL** |"
                )
                continue
            ref = _offline(m, cond.vehicle, episodes, o.seed, o.steps)
            rel, same = compare(ros, ref)
            ok = same and all(v <= TOLERANCE for v in rel.values())
            passed &= ok
            record[f"{cond.vehicle}/{m.label}"] = {
                "episodes": episodes,
                "bag": str(bag),
                "max_relative_difference": rel,
                "failures_equal": same,
                "passed": ok,
            }
            lines.append(
                f"| {cond.vehicle} | {m.label} | {episodes} | "
                + " | ".join(f"{rel[k]:.1e}" for k in TRACKING_MEASURES)
                + f" | {same} | **{'pass' if ok else 'FAIL'}** |"
            )
    (out / "best" / "ros_parity.json").write_text(json.dumps(record, indent=2) + "\n")
    return "\n".join(lines) + "\n", passed
