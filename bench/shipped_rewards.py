#!/usr/bin/env python3
"""Do the shipped gain sets and policies reproduce their recorded rewards with the Warp kernels?

* Gain sets: every recorded held-out summary (`metadata.eval`, `eval_<task>`: 1000 'eval'
  episodes, seed 0, under the set's task / dynamics / DR), recomputed with the kernels in
  float32 (what tune_gc ran) and in float64.
* Policies: the recorded held-out mean reward (1000 'eval' episodes, seed 0), recomputed with
  the kernels in float32 (training.train_rl.evaluate).

Each is also recomputed with the eager-torch oracle (tests/oracle, what main ran before the
kernels) in float32, from the same initial states: the episodes where kernels and oracle differ
by more than 1e-3 are listed (float32 rounding moves single chaotic episodes), and the kernel
and oracle means are compared. Float64 kernels vs float64 oracle: the parity tests
(tests/quad_gc/test_geometric_kernel.py). Heavy (~10^7 vehicle-steps): run under the lock.

    flock /work/main/.git/heavy.lock python bench/shipped_rewards.py
"""

import json
import os
from pathlib import Path

import torch

from quad_gc.gains import list_gains, load_gains
from quad_rl.policy import list_policies, load_policy
from training.tune_gc import Evaluator, TuneConfig

ROOT = Path(__file__).resolve().parents[1]

TOL = 1e-3


def oracle_rewards(act, episodes, vehicle, dynamics, dr, horizon, track_ee):
    """Per-episode average reward (N,) of a closed loop on the eager-torch oracle: reference
    window, point kinematics, dynamics and objective of tests/oracle; act(Observation) ->
    wrench. Mirrors quad_eval.rollout (the initial state is the kernels', the same as there)."""
    from quad_eval import metrics
    from quad_eval.objective import ObjectiveConfig
    from quad_sim.control_interface import Observation
    from quad_sim.dynamics import DynamicsConfig
    from tests.oracle import dynamics_torch, objective_torch, state_torch, tasks_torch

    plant = episodes.plant(vehicle, dr)
    offset = plant.ee_offset_b if track_ee else torch.zeros_like(plant.ee_offset_b)
    state = episodes.initial_state(plant, track_ee=track_ee)
    traj, n = episodes.trajectory, episodes.num
    saved = metrics.reward_rate, metrics.diverged
    metrics.reward_rate, metrics.diverged = objective_torch.reward_rate, objective_torch.diverged
    try:
        acc = metrics.EpisodeAccumulator(n, ObjectiveConfig())
        dyn = DynamicsConfig(model=dynamics)
        zero = torch.zeros_like(plant.ee_offset_b)
        for k in range(500):
            t = torch.full((n,), k * 0.02, dtype=state.position_w.dtype)
            com = state_torch.point_state(state, zero)
            ee = state_torch.point_state(state, plant.ee_offset_b) if vehicle.is_manipulator \
                else com
            command = act(Observation(state, com, ee, tasks_torch.window(traj, t, horizon), t))
            state = dynamics_torch.step(plant, state, command, dyn, 2)
            errors = objective_torch.tracking_errors(state_torch.point_state(state, offset),
                                                     tasks_torch.window(traj, t + 0.02, 0))
            acc.add(errors, state.failed)
        return acc.result().reward
    finally:
        metrics.reward_rate, metrics.diverged = saved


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
                from quad_sim.episodes import make_episodes
                from quad_sim.vehicles import load_vehicle
                from tests.oracle import gc_controller_torch

                veh = load_vehicle(vehicle)
                eps = make_episodes(rec["task"], rec["seed"], range(rec["episodes"]),
                                    purpose=rec["purpose"])
                oracle_ctrl = gc_controller_torch.GeometricController(gains, veh)
                oracle_ctrl.reset(torch.ones(eps.num, dtype=torch.bool))
                with torch.inference_mode():
                    oracle = oracle_rewards(oracle_ctrl.act, eps, veh, rec["dynamics"],
                                            float(rec["dr"]), 10, veh.is_manipulator).double()
                diff = (per["float32"] - oracle).abs()
                row = {"kind": "gains", "vehicle": vehicle, "name": name, "task": rec["task"],
                       "recorded": rec["reward_mean"], "kernels_f32": summary["reward_mean"],
                       "kernels_f64": per["float64"].mean().item(),
                       "oracle_f32": oracle.mean().item(),
                       "recorded_failures": rec["failures"], "failures": summary["failures"],
                       "episodes_kernels_vs_oracle_over_1e-3": {
                           int(i): [round(float(per["float32"][i]), 4), round(float(oracle[i]), 4)]
                           for i in (diff > TOL).nonzero().flatten()},
                       "mean_without_those": [
                           per["float32"][diff <= TOL].mean().item(),
                           oracle[diff <= TOL].mean().item()]}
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
        oracle = oracle_policy(policy, cfg, recorded)
        row = {"kind": "policy", "vehicle": vehicle, "name": name,
               "recorded": recorded["reward_mean"], "kernels_f32": got["reward_mean"],
               "oracle_f32": oracle.mean().item(),
               "recorded_failures": recorded["failures"], "failures": got["failures"],
               "policy_commit": policy.metadata["commit"]}
        row["delta_f32"] = row["kernels_f32"] - row["recorded"]
        rows.append(row)
        print(json.dumps(row), flush=True)
    return rows


def oracle_policy(policy, cfg, recorded):
    """Per-episode rewards of a policy on the torch oracle (observation of tests/oracle)."""
    from quad_rl.action import ActionScaling
    from quad_sim.episodes import make_episodes
    from quad_sim.vehicles import load_vehicle
    from tests.oracle import observation_torch

    vehicle = load_vehicle(cfg.env.vehicle)
    layout = observation_torch.ObservationLayout(policy.layout.mode, policy.layout.point,
                                                 policy.layout.horizon)
    scaling = ActionScaling.for_vehicle(vehicle)
    offset = torch.tensor(vehicle.ee_offset)
    network = policy.network.float()

    def act(obs):
        return scaling.to_wrench(network(observation_torch.build_observation(obs, layout,
                                                                             offset)))

    eps = make_episodes(cfg.env.task, recorded["seed"], range(recorded["episodes"]),
                        purpose="eval")
    horizon = policy.layout.horizon if policy.layout.mode == "ff" else 0
    with torch.inference_mode():
        return oracle_rewards(act, eps, vehicle, cfg.env.dynamics, cfg.env.dr_level, horizon,
                              vehicle.is_manipulator).double()


def main():
    torch.set_num_threads(int(os.environ.get("QUAD_BENCH_THREADS", torch.get_num_threads())))
    rows = gain_rows() + policy_rows()
    out = ROOT / "bench" / "results" / "shipped_rewards.json"
    out.write_text(json.dumps(rows, indent=2) + "\n")
    worst = max(abs(r["delta_f32"]) for r in rows)
    print(f"largest |kernels (float32) - recorded| = {worst:.2e} (target 1e-3); wrote {out}")


if __name__ == "__main__":
    main()
