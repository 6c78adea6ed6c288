"""Catches counted from a bag (pure): the end-effector from the recorded odometry, the throws
regenerated from the episode's (task, seed, index, purpose) by quad_sim.ball, the catch rule of
quad_sim.ball (the same code as the batched ball-catching evaluation), and a check that the
recorded ball odometry is the closed-form flight."""

import math

import numpy as np
import torch

from quad_sim.ball import make_throws, miss_distances, parse_task
from quad_sim.ros.conversions import odometry_arrays, stamp_to_ns, state_from_arrays
from quad_sim.state import point_state

BALL_TOLERANCE = 1e-6
"""Largest accepted distance (m) between the recorded ball and its closed-form flight."""


def is_ball(record) -> bool:
    return parse_task(record.start["task"]) is not None


def episode_catches(record, ball_msgs=()) -> tuple[dict, list]:
    """({'distances' (J,) m, 'caught' (J,) bool, 'observed' (J,) bool}, warnings) of one
    ball-catching episode record (quad_eval.bag_metrics.EpisodeRecord). `observed`: the crossing
    lies inside the recorded episode (a throw crossing after its end is not counted)."""
    s = record.start
    config = parse_task(s["task"])
    throws = make_throws(config, s["seed"], [s["index"]], s["purpose"])
    dt = float(s["control_dt"])
    ks = sorted(record.odom)
    if record.status == "failed":
        ks = [k for k in ks if k <= record.end["failed_step"]]
    offset = s["vehicle_params"]["ee_offset"] if s["track"] == "ee" else (0.0, 0.0, 0.0)
    ee = (
        point_state(
            state_from_arrays([record.odom[k] for k in ks]),
            torch.tensor(offset, dtype=torch.float64),
        )
        .position_w[:, :2]
        .numpy()
    )
    times = np.array(ks, dtype=np.float64) * dt
    dist = miss_distances(times, ee[None], throws)[0]
    observed = throws.crossing_time <= s["steps"] * dt + 1e-9
    with np.errstate(invalid="ignore"):
        caught = np.isfinite(dist) & (dist <= config.catch_radius) & observed
    warnings = []
    start, end = int(s["start_ns"]), int(s["start_ns"]) + round(s["steps"] * dt * 1e9)
    worst, n = 0.0, 0
    for msg in ball_msgs:
        stamp = stamp_to_ns(msg.header.stamp)
        if not start <= stamp <= end:
            continue
        pos = np.array(odometry_arrays(msg)[0])
        want, _, _ = throws.ball_at((stamp - start) * 1e-9)
        worst, n = max(worst, float(np.linalg.norm(pos - want[0]))), n + 1
    if n == 0:
        warnings.append(
            f"episode {s['episode_id']} ({record.label}, {s['task']}): no ball "
            "odometry recorded (was ball_node running?)"
        )
    elif not worst <= BALL_TOLERANCE:
        warnings.append(
            f"episode {s['episode_id']} ({record.label}): the recorded ball is "
            f"{worst:.3g} m off its closed-form flight"
        )
    return {"distances": dist, "caught": caught, "observed": observed}, warnings


def catch_summary(per_episode: dict) -> list:
    """Rows {label, task, evaluations, throws, catches, success_rate} from
    {(label, task): [episode_catches dicts]}."""
    rows = []
    for (label, task), eps in per_episode.items():
        throws = int(sum(e["observed"].sum() for e in eps))
        catches = int(sum(e["caught"].sum() for e in eps))
        rows.append(
            {
                "label": label,
                "task": task,
                "evaluations": len(eps),
                "throws": throws,
                "catches": catches,
                "success_rate": catches / throws if throws else math.nan,
            }
        )
    return rows


def format_catch_table(rows: list) -> str:
    lines = [
        "| controller | task | evaluations | throws | catches | success rate |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['label']} | {r['task']} | {r['evaluations']} | {r['throws']} | "
            f"{r['catches']} | {r['success_rate']:.1%} |"
        )
    return "\n".join(lines)
