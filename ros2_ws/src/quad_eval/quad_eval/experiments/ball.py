"""Batched ball catching (SPEC.md experiment 4) on the offline rollout: the throws and the goal
sequence of quad_sim.ball, the same closed loop as every tracking rollout (quad_eval.rollout),
the catch test on the end-effector positions it observes."""

import numpy as np
import torch

from quad_eval.rollout import RolloutConfig, rollout
from quad_sim.ball import BallConfig, GoalSequence, catch_test, make_throws
from quad_sim.episodes import EpisodeBatch
from quad_sim.tasks import CONTROL_DT


def ball_episodes(throws, device=None, dtype=torch.float32) -> EpisodeBatch:
    """Episodes that fly the throws' goal sequence from rest at the configured start (level,
    heading 0); the tracked point (end-effector) starts at `start`."""
    n = throws.crossing_w.shape[0]
    goals = GoalSequence.from_throws(throws, device=device, dtype=dtype)
    start = torch.as_tensor(np.asarray(throws.config.start, dtype=np.float64)).to(device, dtype)
    zeros3 = torch.zeros(n, 3, device=device, dtype=dtype)
    return EpisodeBatch(
        task="ball", seed=0, purpose="eval",
        indices=torch.arange(n, device=device), trajectory=goals,
        position_offset=start - goals.at(0.0)[:, :3], velocity_offset=zeros3,
        yaw=torch.zeros(n, device=device, dtype=dtype), omega_b=zeros3.clone(),
        dr_unit=torch.zeros(n, 5, device=device, dtype=dtype))


def evaluate_ball(controller, vehicle, times_to_catch, evaluations: int, seed: int = 0,
                  device="cpu", progress=None, base: BallConfig | None = None) -> dict:
    """{T: (evaluations, throws) bool catches} for each time-to-catch T (s), all T in one
    batched rollout. Evaluation e has the same horizontal throw velocities for every T."""
    base = base or BallConfig()
    configs = [BallConfig(**{**base.__dict__, "time_to_catch": float(t)}) for t in times_to_catch]
    throws = [make_throws(c, seed, range(evaluations)) for c in configs]
    batches = [ball_episodes(th, device=device) for th in throws]
    episodes = _concat(batches)
    steps = round(base.duration / CONTROL_DT)
    cfg = RolloutConfig(vehicle=vehicle, steps=steps, keep_history=True,
                        track="ee" if vehicle.is_manipulator else "com")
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
        rows = slice(i * evaluations, (i + 1) * evaluations)
        out[float(t)] = catch_test(np.asarray(times), ee_xy[rows], th)
    return out


def _concat(batches) -> EpisodeBatch:
    goals = GoalSequence(torch.cat([b.trajectory.goals for b in batches]),
                         batches[0].trajectory.switch_times)
    cat = {f: torch.cat([getattr(b, f) for b in batches])
           for f in ("position_offset", "velocity_offset", "yaw", "omega_b", "dr_unit")}
    n = sum(b.num for b in batches)
    return EpisodeBatch(task="ball", seed=batches[0].seed, purpose="eval",
                        indices=torch.arange(n, device=goals.goals.device), trajectory=goals,
                        **cat)
