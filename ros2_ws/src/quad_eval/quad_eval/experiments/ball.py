"""Batched ball catching (SPEC.md experiment 4) on the offline rollout: the episodes of the
tasks 'ball-<T>' (quad_sim.ball), the same closed loop as every tracking rollout
(quad_eval.rollout), the catch test on the end-effector positions it observes."""

import dataclasses

import numpy as np
import torch

from quad_eval.rollout import RolloutConfig, rollout
from quad_sim.ball import (
    BallConfig,
    GoalSequence,
    make_throws,
    miss_distances,
    task_episodes,
    task_name,
)
from quad_sim.episodes import EpisodeBatch
from quad_sim.tasks import CONTROL_DT


def evaluate_ball(controller, vehicle, times_to_catch, evaluations: int, seed: int = 0,
                  device="cpu", progress=None, dtype=torch.float32,
                  distances: bool = False, throw_origin: str = "start") -> dict:
    """{T: (evaluations, throws) bool catches} for each time-to-catch T (s), all T in one
    batched rollout (with distances: the horizontal miss distances in m instead). Evaluation e
    has the same horizontal throw velocities for every T. throw_origin: quad_sim.ball's throw
    geometry ('start', the authors', or 'previous')."""
    base = BallConfig(throw_origin=throw_origin)
    batches = [task_episodes(task_name(t, throw_origin), seed, range(evaluations),
                             device=device, dtype=dtype) for t in times_to_catch]
    throws = [make_throws(dataclasses.replace(base, time_to_catch=float(t)), seed,
                          range(evaluations)) for t in times_to_catch]
    episodes = _concat(batches)
    cfg = RolloutConfig(vehicle=vehicle, steps=round(base.duration / CONTROL_DT),
                        keep_history=True, track="ee" if vehicle.is_manipulator else "com")
    times = [0.0]
    start = torch.as_tensor(base.start, dtype=torch.float64).expand(episodes.num, 3)
    samples = [start[:, :2].clone()]

    def observe(k, t, point):
        times.append(t)
        samples.append(point.position_w[:, :2].double().cpu())

    with torch.inference_mode():
        result = rollout(controller, episodes, cfg, progress=progress, observer=observe)
    ee_xy = torch.stack(samples, 1).numpy()
    # a diverged vehicle catches nothing from its failure on (the history is NaN from there)
    gone = torch.isnan(result.metrics.error_history[:, :, 0]).cpu().numpy()
    ee_xy[:, 1:][gone] = np.nan
    out = {}
    for i, (t, th) in enumerate(zip(times_to_catch, throws, strict=True)):
        d = miss_distances(np.asarray(times), ee_xy[i * evaluations:(i + 1) * evaluations], th)
        with np.errstate(invalid="ignore"):
            out[float(t)] = d if distances else np.isfinite(d) & (d <= base.catch_radius)
    return out


def _concat(batches) -> EpisodeBatch:
    cat = {f: torch.cat([getattr(b, f) for b in batches])
           for f in ("indices", "position_offset", "velocity_offset", "yaw", "omega_b", "dr_unit")}
    return EpisodeBatch(task="ball", seed=batches[0].seed, purpose=batches[0].purpose,
                        trajectory=GoalSequence.cat([b.trajectory for b in batches]), **cat)
