"""metrics.csv: the one per-episode table that `evaluate`, `benchmark`, `analyze` and
`experiments` write, so that runs of every kind can be concatenated and compared. This module
owns its columns and its writer; nothing else writes a metrics.csv.

One row per episode, the columns always these, in this order (a value that does not apply to
the row is empty):

- run            where the row comes from: the bag's label (`analyze`: the run name or
                 --label; `benchmark`: the run name), the --out folder's name (`evaluate`),
                 the experiment (`experiments`)
- label          the controller: its benchmark label (gain set / policy NAME, factory
                 function), the gain set or policy given to `evaluate`, the SPEC label of an
                 experiment's model
- vehicle, task, seed, index, purpose
                 the episode (quad_sim.episodes: one (task, seed, index, purpose) is one
                 episode everywhere); ball catching: task 'ball-<T>', index the evaluation
- dynamics, dr_level
                 'simple' | 'realistic'; domain-randomisation level (0.2 = 20 %)
- episode_id     the simulator's episode counter in the bag (empty offline)
- status         completed | failed (scored), or why the episode is not scored: incomplete,
                 aborted, corrupt, incomplete_recording, missing (bags only)
- reward, pos_rmse, yaw_rmse, failed
                 average reward (max 15), position RMSE (m) and yaw RMSE (rad), diverged
                 (True / False); empty when not scored; the RMSEs of a failed episode are
                 undefined, empty too (quad_eval.metrics)
- faults_non_finite, faults_out_of_range, faults_stale
                 sim_node's fault counters of the episode (bags only)
- control_steps, dropped_commands, latency_p50_ms, latency_p99_ms, jitter_p99_ms
                 the real-time loop (bags recorded with --clock realtime only): control steps
                 done, commands that missed their step, odometry -> command latency and
                 physics-period jitter percentiles (quad_sim.stats.percentiles, ms)
- throws, catches
                 ball catching: balls thrown and caught in the episode

Floats are written in full precision (Python's shortest round-trip form). The file is written
whole or not at all (quad_sim.atomic_file): a full disk leaves the previous file, never a
truncated one.
"""

import csv
import io
import math
from collections.abc import Iterable, Mapping
from pathlib import Path

from quad_eval.metrics import reported_rmse
from quad_sim.atomic_file import atomic_write_text

FAULT_KINDS = ("non_finite", "out_of_range", "stale")
"""sim_node's per-episode fault counters (the end event's `faults`), one column each."""
TIMING_COLUMNS = (
    "control_steps",
    "dropped_commands",
    "latency_p50_ms",
    "latency_p99_ms",
    "jitter_p99_ms",
)
COLUMNS = (
    "run",
    "label",
    "vehicle",
    "task",
    "seed",
    "index",
    "purpose",
    "dynamics",
    "dr_level",
    "episode_id",
    "status",
    "reward",
    "pos_rmse",
    "yaw_rmse",
    "failed",
    *(f"faults_{k}" for k in FAULT_KINDS),
    *TIMING_COLUMNS,
    "throws",
    "catches",
)
"""The header of every metrics.csv (see the module docstring)."""


def write_metrics_csv(rows: Iterable[Mapping], path: str | Path) -> Path:
    """Write rows (dicts keyed by COLUMNS; a missing key or None is an empty cell) to path as
    metrics.csv, header COLUMNS. A key that is not a column is an error (ValueError)."""
    rows = list(rows)
    extra = sorted({k for r in rows for k in r} - set(COLUMNS))
    if extra:
        raise ValueError(
            f"metrics.csv has no column {extra}: the columns are {list(COLUMNS)} "
            "(quad_eval.metrics_csv)"
        )
    text = io.StringIO(newline="")
    w = csv.DictWriter(text, fieldnames=COLUMNS, restval="")
    w.writeheader()
    w.writerows(rows)
    return atomic_write_text(path, text.getvalue())


def offline_rows(
    metrics,
    *,
    run: str,
    label: str,
    vehicle: str,
    task: str,
    seed: int,
    indices: Iterable[int],
    purpose: str,
    dynamics: str,
    dr_level: float,
) -> list[dict]:
    """Rows of the episodes of one batched offline rollout (quad_eval.metrics.EpisodeMetrics,
    episode i of the batch being episode indices[i])."""
    indices = list(indices)
    rewards = metrics.reward.double().cpu().tolist()
    pos, yaw = (
        ["" if math.isnan(x) else x for x in reported_rmse(metrics, k).tolist()]
        for k in ("pos_rmse", "yaw_rmse")
    )
    failed = metrics.failed.cpu().tolist()
    common = {
        "run": run,
        "label": label,
        "vehicle": vehicle,
        "task": task,
        "seed": seed,
        "purpose": purpose,
        "dynamics": dynamics,
        "dr_level": dr_level,
    }
    return [
        common
        | {
            "index": i,
            "status": "failed" if f else "completed",
            "reward": r,
            "pos_rmse": p,
            "yaw_rmse": y,
            "failed": bool(f),
        }
        for i, r, p, y, f in zip(indices, rewards, pos, yaw, failed, strict=True)
    ]
