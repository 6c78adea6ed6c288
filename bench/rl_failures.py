#!/usr/bin/env python3
"""How a shipped RL policy fails: its diverged 'val' episodes, one row each, beside GC-Opt.

    python bench/rl_failures.py [--model RL-Opt-Liss-FF_quadrotor] [--episodes 2000]

Runs the policy on 'val' episodes 0..N-1 (seed 0, δ_p = 0.1; never 'eval') and, for every
diverged one: the control step it diverged at, the initial yaw error (rad), the reference's peak
acceleration (per axis A·ω², its norm, m/s²), the lowest R_zz of the body z axis before the
divergence (< 0: upside down) and the highest |ω| (rad/s), and the GC-Opt set of the same task
(training.results_tables.gc_counterpart) on the same episode; and the mean and median reward of
both over all N episodes. Prints the table and writes
<out>/rl_failures_<model>_<N>val.json with the load average. Light: one batched rollout of each.
"""

import argparse
import json
import os
import sys
from pathlib import Path

import torch

from quad_eval.controllers import build_controller
from quad_eval.rollout import RolloutConfig, rollout
from quad_rl.controller import PolicyController
from quad_rl.policy import load_policy, resolve_policy_path
from quad_sim.dynamics import DynamicsConfig
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import load_vehicle
from training.results_tables import gc_counterpart
from training.rl_configs import config_from_dict

REPO = Path(__file__).resolve().parents[1]


def failure_rows(model: str, episodes: int) -> tuple[list[dict], dict]:
    """One row per diverged 'val' episode of the shipped `model`, and a summary."""
    policy = load_policy(resolve_policy_path(model))
    cfg = config_from_dict(policy.metadata["config"])
    vehicle = load_vehicle(cfg.env.vehicle)
    eps = make_episodes(cfg.env.task, 0, range(episodes), purpose="val")
    rc = RolloutConfig(vehicle=vehicle, dynamics=DynamicsConfig(model=cfg.env.dynamics),
                       dr_level=cfg.env.dr_level, keep_history=True)
    lowest_rzz = torch.full((episodes,), 1.0, dtype=torch.float64)
    highest_omega = torch.zeros(episodes, dtype=torch.float64)

    def watch(k, t, point):  # attitude of the flying vehicles (a failed one is frozen/NaN)
        rzz = point.rotation_wb[:, 2, 2].double()
        omega = point.omega_w.double().norm(dim=1)
        ok = torch.isfinite(rzz) & torch.isfinite(omega)
        lowest_rzz[ok] = torch.minimum(lowest_rzz[ok], rzz[ok])
        highest_omega[ok] = torch.maximum(highest_omega[ok], omega[ok])

    with torch.inference_mode():
        m = rollout(PolicyController(policy, vehicle), eps, rc, observer=watch).metrics
    failed = torch.nonzero(m.failed).flatten().tolist()
    gains = gc_counterpart(model)
    with torch.inference_mode():
        gc = rollout(build_controller("gc", gains, vehicle), eps,
                     RolloutConfig(vehicle=vehicle, dynamics=rc.dynamics, dr_level=rc.dr_level))
    traj = eps.trajectory
    peak = (traj.amplitude.abs() * traj.frequency ** 2)[:, :3].double()
    summary = {"episodes": episodes, "failures": len(failed),
               "rl_reward_mean": float(m.reward.double().mean()),
               "rl_reward_median": float(m.reward.double().median()),
               "gc": gains, "gc_reward_mean": float(gc.metrics.reward.double().mean()),
               "gc_failures": int(gc.metrics.failed.sum()),
               "peak_accel_norm_p99": float(torch.quantile(peak.norm(dim=1), 0.99))}
    rows = []
    for i in failed:
        pos_err = m.error_history[i, :, 0]
        rows.append({
            "episode": i,
            "diverged_at_step": int(torch.isnan(pos_err).nonzero()[0]) if pos_err.isnan().any()
            else len(pos_err) - 1,
            "initial_yaw_error_rad": float(m.error_history[i, 0, 1]),
            "peak_reference_accel_mps2": [round(float(a), 2) for a in peak[i]],
            "peak_reference_accel_norm_mps2": float(peak[i].norm()),
            "lowest_body_z_up": float(lowest_rzz[i]),
            "highest_omega_radps": float(highest_omega[i]),
            "rl_reward": float(m.reward[i]),
            "gc": gains, "gc_reward": float(gc.metrics.reward[i]),
            "gc_failed": bool(gc.metrics.failed[i]),
        })
    return rows, summary


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", default="RL-Opt-Liss-FF_quadrotor", help="NAME_vehicle")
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
    print(f"{args.model}: {summary['failures']} diverged of {args.episodes} 'val' episodes; "
          f"reward mean {summary['rl_reward_mean']:.3f}, median {summary['rl_reward_median']:.3f}"
          f"; {summary['gc']} mean {summary['gc_reward_mean']:.3f} "
          f"({summary['gc_failures']} diverged)")
    for r in rows:
        print(f"  episode {r['episode']:5d}: step {r['diverged_at_step']:3d}, initial yaw error "
              f"{r['initial_yaw_error_rad']:.2f} rad, peak reference accel "
              f"{r['peak_reference_accel_norm_mps2']:.1f} m/s², lowest R_zz "
              f"{r['lowest_body_z_up']:.2f}, max |ω| {r['highest_omega_radps']:.0f} rad/s; "
              f"{r['gc']} {r['gc_reward']:.2f}{' (failed)' if r['gc_failed'] else ''}")
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"rl_failures_{args.model}_{args.episodes}val.json"
    path.write_text(json.dumps({"model": args.model, "purpose": "val", "seed": 0, **summary,
                                "loadavg": load, "rows": rows}, indent=1) + "\n")
    print(f"wrote {path} (load {load[0]:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
