#!/usr/bin/env python3
"""How an RL policy (shipped, or a candidate file) fails: its diverged 'val' episodes vs GC-Opt.

    python bench/rl_failures.py [--model RL-Opt-Liss-FF_quadrotor | FILE.pt] [--episodes 2000]

Runs the policy on 'val' episodes 0..N-1 (seed 0, δ_p = 0.1; never 'eval') and, for every
diverged one: the control step it diverged at, the initial yaw error (rad), the reference's peak
acceleration (per axis A·ω², its norm, m/s²), the lowest R_zz of the body z axis before the
divergence (< 0: upside down) and the highest |ω| (rad/s), and the GC-Opt set of the same task
(training.results_tables.gc_counterpart) on the same episode; and the mean and median reward of
both over all N episodes. And how each controller turns a large initial yaw error (> 2 rad):
the median |yaw error| 0.5 s in, the median lowest R_zz in the first second and the share tilted
past 60° (R_zz < 0.5) there — turning the heading by tilting, faster than the yaw moment limit
allows, is the manoeuvre the failures start with — and the policy's failures there and elsewhere.
Prints the table and writes
<out>/rl_failures_<model>_<N>val.json with the load average. Light: one batched rollout of each.
"""

import argparse
import json
import math
import os
import sys
from pathlib import Path

import torch

from quad_eval.controllers import build_controller
from quad_eval.evaluation import evaluate
from quad_rl.controller import PolicyController
from quad_rl.policy import load_policy, resolve_policy_path
from quad_sim.tasks import CONTROL_DT
from training.results_tables import gc_counterpart
from training.scoring import train_condition
from training.train_config import config_from_dict

REPO = Path(__file__).resolve().parents[1]


LARGE_YAW_ERROR = 2.0
"""Initial yaw error (rad) above which an episode counts as a large turn."""
HALF_SECOND = round(0.5 / CONTROL_DT)
"""The control step 0.5 s into an episode, where the remaining yaw error is read."""
TILTED_RZZ = 0.5
"""Body z axis below this (tilt beyond 60°) in the first second counts as turning by tilting."""


class AttitudeWatch:
    """Rollout observer: per episode the lowest R_zz (body z up-component) overall and in the
    first second, and the highest |ω| (rad/s); a failed vehicle (frozen/NaN) is ignored."""

    def __init__(self, episodes: int):
        self.lowest_rzz = torch.full((episodes,), 1.0, dtype=torch.float64)
        self.early_lowest_rzz = torch.full((episodes,), 1.0, dtype=torch.float64)
        self.highest_omega = torch.zeros(episodes, dtype=torch.float64)

    def __call__(self, k, t, point):
        rzz = point.rotation_wb[:, 2, 2].double()
        omega = point.omega_w.double().norm(dim=1)
        ok = torch.isfinite(rzz) & torch.isfinite(omega)
        self.lowest_rzz[ok] = torch.minimum(self.lowest_rzz[ok], rzz[ok])
        self.highest_omega[ok] = torch.maximum(self.highest_omega[ok], omega[ok])
        if k * CONTROL_DT < 1.0:
            self.early_lowest_rzz[ok] = torch.minimum(self.early_lowest_rzz[ok], rzz[ok])


def turning_by_tilting(rl, gc, rl_watch: AttitudeWatch, gc_watch: AttitudeWatch, vehicle) -> dict:
    """How the policy (metrics RL) and GC turn initial yaw errors above LARGE_YAW_ERROR: median
    |yaw error| 0.5 s in, median lowest R_zz in the first second, the share tilted past 60°
    there (and on the other episodes), the policy's failures there and elsewhere, and the time
    the yaw moment alone needs for such a turn (bang-bang from rest, s)."""
    large = rl.error_history[:, 0, 1].abs() > LARGE_YAW_ERROR
    yaw_accel = vehicle.moment_limits[2] / vehicle.inertia[2]
    out = {
        "threshold_rad": LARGE_YAW_ERROR,
        "episodes": int(large.sum()),
        "yaw_moment_only_turn_s": 2 * math.sqrt(LARGE_YAW_ERROR / yaw_accel),
        "rl_failures": int(rl.failed[large].sum()),
        "rl_failures_rest": int(rl.failed[~large].sum()),
    }
    for name, m, w in (("rl", rl, rl_watch), ("gc", gc, gc_watch)):
        tilted = w.early_lowest_rzz < TILTED_RZZ
        out |= {
            f"{name}_yaw_error_after_0p5s_median": float(
                m.error_history[large, HALF_SECOND, 1].abs().nanmedian()
            ),
            f"{name}_lowest_rzz_first_s_median": float(w.early_lowest_rzz[large].median()),
            f"{name}_tilted_share": float(tilted[large].double().mean()),
            f"{name}_tilted_share_rest": float(tilted[~large].double().mean()),
        }
    return out


def failure_rows(model: str, episodes: int) -> tuple[list[dict], dict]:
    """One row per diverged 'val' episode of `model` (a shipped NAME_vehicle or a policy file,
    e.g. a candidate run's policy.pt), and a summary."""
    policy = load_policy(resolve_policy_path(model))
    cond = train_condition(config_from_dict(policy.metadata["config"]), episodes, purpose="val")
    vehicle = cond.vehicle_params
    rl_watch, gc_watch = AttitudeWatch(episodes), AttitudeWatch(episodes)
    rl = evaluate(PolicyController(policy, vehicle), cond, keep_history=True, observer=rl_watch)
    m = rl.metrics
    lowest_rzz, highest_omega = rl_watch.lowest_rzz, rl_watch.highest_omega
    failed = torch.nonzero(m.failed).flatten().tolist()
    gains = gc_counterpart(policy.metadata["name"])
    gc = evaluate(
        build_controller("gc", gains, vehicle), cond, keep_history=True, observer=gc_watch
    )
    traj = rl.episodes.trajectory
    peak = (traj.amplitude.abs() * traj.frequency**2)[:, :3].double()
    summary = {
        "episodes": episodes,
        "failures": len(failed),
        "rl_reward_mean": float(m.reward.double().mean()),
        "rl_reward_median": float(m.reward.double().median()),
        "gc": gains,
        "gc_reward_mean": float(gc.metrics.reward.double().mean()),
        "gc_failures": int(gc.metrics.failed.sum()),
        "peak_accel_norm_p99": float(torch.quantile(peak.norm(dim=1), 0.99)),
        "large_yaw_error": turning_by_tilting(m, gc.metrics, rl_watch, gc_watch, vehicle),
    }
    rows = []
    for i in failed:
        pos_err = m.error_history[i, :, 0]
        rows.append(
            {
                "episode": i,
                "diverged_at_step": int(torch.isnan(pos_err).nonzero()[0])
                if pos_err.isnan().any()
                else len(pos_err) - 1,
                "initial_yaw_error_rad": float(m.error_history[i, 0, 1]),
                "peak_reference_accel_mps2": [round(float(a), 2) for a in peak[i]],
                "peak_reference_accel_norm_mps2": float(peak[i].norm()),
                "lowest_body_z_up": float(lowest_rzz[i]),
                "lowest_body_z_up_first_s": float(rl_watch.early_lowest_rzz[i]),
                "yaw_error_after_0p5s_rad": float(m.error_history[i, HALF_SECOND, 1]),
                "highest_omega_radps": float(highest_omega[i]),
                "rl_reward": float(m.reward[i]),
                "gc": gains,
                "gc_reward": float(gc.metrics.reward[i]),
                "gc_failed": bool(gc.metrics.failed[i]),
            }
        )
    return rows, summary


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--model",
        default="RL-Opt-Liss-FF_quadrotor",
        help="shipped NAME_vehicle, or a policy file (a candidate run's policy.pt)",
    )
    ap.add_argument("--episodes", type=int, default=2000, help="'val' episodes 0..N-1")
    ap.add_argument("--out", type=Path, default=REPO / "bench" / "results")
    args = ap.parse_args(argv)
    if args.episodes < 1:
        ap.error(f"--episodes must be >= 1, got {args.episodes}")
    try:
        resolve_policy_path(args.model)
    except FileNotFoundError as exc:
        ap.error(f"--model: {exc}")
    load = os.getloadavg()
    rows, summary = failure_rows(args.model, args.episodes)
    print(
        f"{args.model}: {summary['failures']} diverged of {args.episodes} 'val' episodes; "
        f"reward mean {summary['rl_reward_mean']:.3f}, median {summary['rl_reward_median']:.3f}"
        f"; {summary['gc']} mean {summary['gc_reward_mean']:.3f} "
        f"({summary['gc_failures']} diverged)"
    )
    big = summary["large_yaw_error"]
    print(
        f"  initial yaw error > {big['threshold_rad']:g} rad ({big['episodes']} episodes; "
        f"the yaw moment alone turns {big['threshold_rad']:g} rad in "
        f"{big['yaw_moment_only_turn_s']:.2f} s): |yaw error| 0.5 s in, median: RL "
        f"{big['rl_yaw_error_after_0p5s_median']:.2f} rad, GC "
        f"{big['gc_yaw_error_after_0p5s_median']:.2f}; lowest R_zz in the first s, median: "
        f"RL {big['rl_lowest_rzz_first_s_median']:.2f}, GC "
        f"{big['gc_lowest_rzz_first_s_median']:.2f}; tilted past 60°: RL "
        f"{100 * big['rl_tilted_share']:.0f} % (other episodes "
        f"{100 * big['rl_tilted_share_rest']:.0f} %), GC {100 * big['gc_tilted_share']:.0f} % "
        f"({100 * big['gc_tilted_share_rest']:.0f} %); RL failures {big['rl_failures']} "
        f"there, {big['rl_failures_rest']} elsewhere"
    )
    for r in rows:
        print(
            f"  episode {r['episode']:5d}: step {r['diverged_at_step']:3d}, initial yaw error "
            f"{r['initial_yaw_error_rad']:.2f} rad, peak reference accel "
            f"{r['peak_reference_accel_norm_mps2']:.1f} m/s², yaw error after 0.5 s "
            f"{r['yaw_error_after_0p5s_rad']:.2f} rad, lowest R_zz in the first s "
            f"{r['lowest_body_z_up_first_s']:.2f}, overall "
            f"{r['lowest_body_z_up']:.2f}, max |ω| {r['highest_omega_radps']:.0f} rad/s; "
            f"{r['gc']} {r['gc_reward']:.2f}{' (failed)' if r['gc_failed'] else ''}"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    file = Path(args.model)
    label = f"{file.parent.name}_{file.stem}" if file.suffix == ".pt" else args.model
    path = args.out / f"rl_failures_{label}_{args.episodes}val.json"
    path.write_text(
        json.dumps(
            {
                "model": args.model,
                "purpose": "val",
                "seed": 0,
                **summary,
                "loadavg": load,
                "rows": rows,
            },
            indent=1,
        )
        + "\n"
    )
    print(f"wrote {path} (load {load[0]:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
