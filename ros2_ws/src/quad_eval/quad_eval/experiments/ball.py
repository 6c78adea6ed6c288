"""Batched ball catching (SPEC.md experiment 4) on the offline rollout: the episodes of the
tasks 'ball-<T>' (quad_sim.ball), the same closed loop as every tracking rollout
(quad_eval.evaluation, task 'ball'), the catch test on the end-effector positions it observes."""

import dataclasses

import numpy as np
import torch

from quad_eval.evaluation import BALL, Condition, evaluate
from quad_sim.ball import BallConfig, make_throws, miss_distances


def evaluate_ball(
    controller,
    vehicle,
    times_to_catch,
    evaluations: int,
    seed: int = 0,
    device="cpu",
    progress=None,
    dtype=torch.float32,
    distances: bool = False,
    throw_origin: str = "start",
) -> dict:
    """{T: (evaluations, throws) bool catches} for each time-to-catch T (s), all T in one
    batched rollout (with distances: the horizontal miss distances in m instead). Evaluation e
    has the same horizontal throw velocities for every T. throw_origin: quad_sim.ball's throw
    geometry ('start', the authors', or 'previous')."""
    times, paths, throws = fly_ball(
        controller,
        vehicle,
        times_to_catch,
        evaluations,
        seed,
        device,
        progress,
        dtype,
        throw_origin,
    )
    out = {}
    for t, ee_xy, th in zip(times_to_catch, paths, throws, strict=True):
        d = miss_distances(times, ee_xy, th)
        with np.errstate(invalid="ignore"):
            out[float(t)] = d if distances else np.isfinite(d) & (d <= th.config.catch_radius)
    return out


def ball_condition(
    vehicle,
    times_to_catch,
    evaluations: int,
    seed: int = 0,
    device="cpu",
    dtype=torch.float32,
    throw_origin: str = "start",
) -> Condition:
    """The Condition of ball catching: `evaluations` per time-to-catch, every T in one batch."""
    return Condition(
        vehicle,
        BALL,
        purpose="eval",
        seed=seed,
        episodes=evaluations,
        times_to_catch=tuple(float(t) for t in times_to_catch),
        throw_origin=throw_origin,
        dtype=str(dtype).removeprefix("torch."),
        device=str(device),
    )


def fly_ball(
    controller,
    vehicle,
    times_to_catch,
    evaluations: int,
    seed: int = 0,
    device="cpu",
    progress=None,
    dtype=torch.float32,
    throw_origin: str = "start",
):
    """Fly the ball-catching evaluations of every T in one batched rollout: (times (S,) s,
    [end-effector x, y (evaluations, S, 2) m per T; NaN from a failure on], [Throws per T])."""
    cond = ball_condition(vehicle, times_to_catch, evaluations, seed, device, dtype, throw_origin)
    base = BallConfig(throw_origin=throw_origin)
    throws = [
        make_throws(dataclasses.replace(base, time_to_catch=float(t)), seed, range(evaluations))
        for t in times_to_catch
    ]
    times = [0.0]
    start = torch.as_tensor(base.start, dtype=torch.float64).expand(evaluations * len(throws), 3)
    samples = [start[:, :2].clone()]

    def observe(k, t, point):
        times.append(t)
        samples.append(point.position_w[:, :2].double().cpu())

    result = evaluate(controller, cond, keep_history=True, observer=observe, progress=progress)
    ee_xy = torch.stack(samples, 1).numpy()
    # a diverged vehicle catches nothing from its failure on (the history is NaN from there)
    gone = torch.isnan(result.metrics.error_history[:, :, 0]).cpu().numpy()
    ee_xy[:, 1:][gone] = np.nan
    paths = [ee_xy[i * evaluations : (i + 1) * evaluations] for i in range(len(times_to_catch))]
    return np.asarray(times), paths, throws


def along_track(times: np.ndarray, ee_xy: np.ndarray, throws, window: float | None = None):
    """The approach of every throw: (tau (K,) s since the throw, e (N * J, K), distance (N * J,)
    m). e is the end-effector's along-track error divided by the throw distance D: the
    remaining horizontal way to the crossing point projected on the line from where the
    end-effector was at the throw, over D; 1 at the throw, 0 on the goal, < 0 past it
    (overshoot). window: seconds after the throw (default: the throw period)."""
    period = throws.config.period
    window = period if window is None else window
    dt = float(times[1] - times[0])
    k = int(round(window / dt))
    curves, dists = [], []
    for j, t0 in enumerate(throws.throw_time):
        i0 = int(round(t0 / dt))
        if i0 + k >= len(times):
            continue
        goal = throws.crossing_w[:, j, :2]
        at_throw = ee_xy[:, i0]
        way = goal - at_throw
        dist = np.linalg.norm(way, axis=1)
        u = way / np.maximum(dist, 1e-12)[:, None]
        remaining = ((goal[:, None, :] - ee_xy[:, i0 : i0 + k + 1]) * u[:, None, :]).sum(2)
        curves.append(remaining / np.maximum(dist, 1e-12)[:, None])
        dists.append(dist)
    return np.arange(k + 1) * dt, np.concatenate(curves), np.concatenate(dists)


def approach_summary(
    tau: np.ndarray, e: np.ndarray, dist: np.ndarray, min_distance: float = 0.2
) -> dict:
    """Medians over the throws at least MIN_DISTANCE (m) long (shorter ones are dominated by
    the catch radius): first zero crossing of e (s after the throw; NaN when it never crosses)
    and peak overshoot (max of -e after the crossing, fraction of D), and the throw distances'
    median."""
    keep = (dist >= min_distance) & np.isfinite(e).all(1)
    e = e[keep]
    crossing = np.full(len(e), np.nan)
    overshoot = np.zeros(len(e))
    for i, row in enumerate(e):
        below = np.nonzero(row <= 0)[0]
        if below.size:
            crossing[i] = tau[below[0]]
            overshoot[i] = max(0.0, float(-row[below[0] :].min()))
    return {
        "throws": int(keep.sum()),
        "distance_median_m": float(np.median(dist[keep])),
        "first_zero_crossing_s": float(np.nanmedian(crossing))
        if np.isfinite(crossing).any()
        else float("nan"),
        "never_crossing": int(np.isnan(crossing).sum()),
        "peak_overshoot": float(np.median(overshoot)),
    }
