"""Per-episode metrics of run bags alone (no ROS graph): the episodes a bag holds, their
integrity checks, their scores and the real-time loop figures; rendering them (metrics.csv,
summary.md, figures) is quad_eval.bag_report.

The metrics are computed with the same code as the batched offline rollouts
(quad_eval.metrics.EpisodeAccumulator over quad_eval.objective.tracking_errors) and the same
timing convention as quad_eval.rollout: control step k is scored on the state at t_{k+1}
(the odometry stamped start + (k+1) dt) against g(t_{k+1}), the reference regenerated from the
episode (task, seed, index) recorded in the bag by the same pure function (quad_sim.episodes).
"""

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

import torch

from quad_eval.bag import BagError, BagMessages, read_bag, resolve
from quad_eval.ball_analysis import episode_catches, is_ball
from quad_eval.metrics import EpisodeAccumulator, EpisodeMetrics
from quad_eval.metrics_csv import FAULT_KINDS
from quad_eval.objective import ObjectiveConfig, tracking_errors
from quad_sim.ball import GoalSequence, task_episodes
from quad_sim.ros.conversions import odometry_arrays, stamp_to_ns, state_from_arrays
from quad_sim.state import point_state
from quad_sim.tasks import Trajectory
from quad_sim.vehicles import VehicleParams

DEFAULT_NAMESPACE = "/quad"


@dataclass
class EpisodeRecord:
    start: dict
    end: dict | None
    odom: dict
    """control step k -> (position, quaternion, velocity_w, omega_b) at t_k."""
    start_log: int = 0
    last_log: int = 2**63 - 1
    """Log times (ns) of its start event and of its end event (no end: the next start)."""

    @property
    def status(self) -> str:
        return self.end["status"] if self.end else "incomplete"

    @property
    def label(self) -> str:
        return self.start.get("label") or "?"


@dataclass
class BagResult:
    path: Path
    run: dict
    episodes: list
    """EpisodeRecord in order."""
    rows: list
    """per-episode metric rows (dicts) of the scored episodes + unscored ones (status)."""
    metrics: dict
    """label -> EpisodeMetrics (with error_history) of the scored episodes."""
    warnings: list
    catches: dict = dataclasses.field(default_factory=dict)
    """(label, task) -> [per-episode catches] of the ball-catching episodes
    (quad_eval.ball_analysis.episode_catches)."""
    errors: list = dataclasses.field(default_factory=list)
    """What makes the results untrustworthy (a corrupt episode, a damaged bag): the report of
    everything else is still written, and the CLIs exit non-zero."""
    label: str = ""
    """How the bag is named beside others (run name or --label; bag_labels)."""
    not_scored: list = dataclasses.field(default_factory=list)
    """One line per expected episode that has no score: '<label> episode <index>: <why>'."""


def episodes_of(bag: BagMessages, namespace: str = DEFAULT_NAMESPACE) -> list[EpisodeRecord]:
    starts, ends, logged = {}, {}, {}
    for log_ns, msg in bag.get(resolve(namespace, "episode")):
        data = json.loads(msg.data)
        kind = "start" if data.get("event") == "start" else "end"
        (starts if kind == "start" else ends)[data["episode_id"]] = data
        logged[(kind, data["episode_id"])] = log_ns
    records = []
    odoms = bag.get(resolve(namespace, "odom"))
    # group the odometry by episode (stamps are monotonic across episodes)
    spans = sorted((s["start_ns"], eid) for eid, s in starts.items())
    by_episode = {eid: {} for eid in starts}
    j = 0
    for stamp, msg in sorted(
        ((stamp_to_ns(m.header.stamp), m) for _, m in odoms), key=lambda x: x[0]
    ):
        while j + 1 < len(spans) and stamp >= spans[j + 1][0]:
            j += 1
        if not spans or stamp < spans[j][0]:
            continue
        eid = spans[j][1]
        s = starts[eid]
        dt = int(round(s["control_dt"] * 1e9))
        k, rem = divmod(stamp - s["start_ns"], dt)
        if rem == 0 and k <= s["steps"]:
            by_episode[eid][int(k)] = odometry_arrays(msg)
    by_log = sorted(logged[("start", eid)] for eid in starts)
    for _, eid in spans:
        start_log = logged[("start", eid)]
        later = [t for t in by_log if t > start_log]
        last_log = logged.get(("end", eid), later[0] - 1 if later else 2**63 - 1)
        records.append(
            EpisodeRecord(starts[eid], ends.get(eid), by_episode[eid], start_log, last_log)
        )
    return records


def damaged_messages(rec: EpisodeRecord, damaged: list) -> int:
    """How many of the bag's damaged log-time ranges (BagMessages.damaged) fall inside the
    episode (from its start event to its end event)."""
    return sum(1 for a, b in damaged if a <= rec.last_log and rec.start_log <= b)


def expected_episodes(run: dict) -> list[tuple[str, int]]:
    """(label, index) of every episode the run metadata says was to be flown (empty when it
    does not say: a bag not written by the benchmark)."""
    eps = run.get("episodes")
    labels = [c.get("label") for c in run.get("controllers") or [] if isinstance(c, dict)]
    if not isinstance(eps, dict) or not labels:
        return []
    try:
        first, count = int(eps["first"]), int(eps["count"])
    except (KeyError, TypeError, ValueError):
        return []
    return [(label, i) for label in labels for i in range(first, first + count)]


def _vehicle(params: dict) -> VehicleParams:
    return VehicleParams(**{k: tuple(v) if isinstance(v, list) else v for k, v in params.items()})


def score(
    records: list[EpisodeRecord],
    objective: ObjectiveConfig | None = None,
    keep_history: bool = True,
) -> EpisodeMetrics:
    """Metrics of episodes of equal length and vehicle/track (batched like a rollout)."""
    objective = objective or ObjectiveConfig()
    first = records[0].start
    steps, dt = first["steps"], float(first["control_dt"])
    vehicle = _vehicle(first["vehicle_params"])
    n = len(records)
    offset = torch.tensor(
        vehicle.ee_offset if first["track"] == "ee" else (0.0, 0.0, 0.0), dtype=torch.float64
    )
    nan_row = ((math.nan,) * 3, (0.0, 0.0, 0.0, 1.0), (math.nan,) * 3, (math.nan,) * 3)
    rows, failed_from = [], []
    for rec in records:
        for k in range(1, steps + 1):
            rows.append(rec.odom.get(k, nan_row))
        failed_from.append(rec.end["failed_step"] if rec.status == "failed" else steps + 1)
    state = state_from_arrays(rows)
    points = point_state(state, offset)
    parts = [
        task_episodes(
            r.start["task"],
            r.start["seed"],
            [r.start["index"]],
            r.start["purpose"],
            dtype=torch.float64,
        ).trajectory
        for r in records
    ]
    if isinstance(parts[0], GoalSequence):
        traj = GoalSequence.cat(parts)
    else:
        traj = Trajectory(
            *(
                torch.cat([getattr(p, f.name) for p in parts])
                for f in dataclasses.fields(Trajectory)
            )
        )
    acc = EpisodeAccumulator(n, objective, keep_history, dtype=torch.float64)
    failed_from = torch.tensor(failed_from)
    for k in range(steps):
        t = torch.full((n,), k * dt, dtype=torch.float64) + dt
        idx = torch.arange(n) * steps + k
        point = dataclasses.replace(
            points, **{f.name: getattr(points, f.name)[idx] for f in dataclasses.fields(points)}
        )
        acc.add(tracking_errors(point, traj.window(t, 0, dt)), failed_from <= k)
    return acc.result()


PHYSICAL_LIMITS = {"position": 1e6, "velocity": 1e4, "angular velocity": 1e5}
"""Largest magnitude (m, m/s, rad/s) a recorded state may have: far beyond anything the
platform can reach in an episode (3 g of thrust for 10 s is 300 m/s), far below what a flipped
exponent bit gives (1e80). A value outside is a corrupt recording, never a bad flight."""
QUATERNION_TOLERANCE = 1e-3
REWARD_RANGE = (-100.0, 15.0)
"""The average reward of any episode lies here (SPEC.md: max 15; a crash scores -100)."""


def check_episode_ranges(rec: EpisodeRecord) -> str | None:
    """Why the episode's recorded odometry is physically impossible (None: it is not). A
    non-finite state is legitimate only from a failed episode's failure step on."""
    failed_at = rec.end["failed_step"] if rec.status == "failed" else None
    for k in sorted(rec.odom):
        p, q, v, w = rec.odom[k]
        values = (*p, *q, *v, *w)
        if not all(math.isfinite(x) for x in values):
            if failed_at is not None and k >= failed_at:
                continue
            return f"non-finite odometry at control step {k} of an episode that did not fail"
        for name, vec in (("position", p), ("velocity", v), ("angular velocity", w)):
            norm = math.sqrt(sum(x * x for x in vec))
            if norm > PHYSICAL_LIMITS[name]:
                return (
                    f"odometry {name} of magnitude {norm:.3g} at control step {k} (physical "
                    f"limit {PHYSICAL_LIMITS[name]:g})"
                )
        qn = math.sqrt(sum(x * x for x in q))
        if abs(qn - 1.0) > QUATERNION_TOLERANCE:
            return f"odometry quaternion of norm {qn:.6g} at control step {k} (must be 1)"
    return None


def _episode_name(bag_path, rec: EpisodeRecord) -> str:
    return (
        f"bag '{bag_path}': episode {rec.start['episode_id']} ({rec.label}, index "
        f"{rec.start['index']})"
    )


def analyze_bag(
    path, namespace: str = DEFAULT_NAMESPACE, objective: ObjectiveConfig | None = None
) -> BagResult:
    """Per-episode metrics of every completed (or failed) episode of a bag, by label."""
    bag = read_bag(
        path,
        topics=[resolve(namespace, t) for t in ("odom", "episode", "ball/odom")]
        + [resolve(namespace, "run_metadata")],
    )
    run_msgs = bag.get(resolve(namespace, "run_metadata"))
    run = (
        json.loads(run_msgs[0][1].data)
        if run_msgs
        else json.loads(bag.custom_data.get("quad_bench_run", "{}"))
    )
    records = episodes_of(bag, namespace)
    if not records:
        raise BagError(
            f"bag '{bag.path}' holds no episode (no '{resolve(namespace, 'episode')}' start event)"
        )
    warnings = list(bag.warnings)
    errors = list(bag.errors)
    rows, metrics, not_scored = [], {}, []
    groups = {}

    def unscored(rec, why, status=None, error=True):
        """Leave REC out of the scores, saying why (an error, or a warning)."""
        (errors if error else warnings).append(
            f"{_episode_name(bag.path, rec)}: {why} — not scored"
        )
        not_scored.append(
            f"{rec.label} episode {rec.start['index']} (id {rec.start['episode_id']}): {why}"
        )
        rows.append(_row(rec, None, None) | ({"status": status} if status else {}))

    for rec in records:
        hits = damaged_messages(rec, bag.damaged)
        if hits:
            unscored(
                rec,
                f"{hits} damaged message(s) (CRC mismatch) were logged during it: the "
                "recording is corrupt",
                "corrupt",
            )
            continue
        why = check_episode_ranges(rec)
        if why is not None:
            unscored(rec, f"{why}: the recording is corrupt", "corrupt")
            continue
        last = (
            rec.start["steps"]
            if rec.status == "completed"
            else (rec.end or {}).get("failed_step", -1)
        )
        missing = [k for k in range(1, last + 1) if k not in rec.odom]
        if rec.status in ("completed", "failed") and missing:
            lost = (
                f"lacks the odometry of {len(missing)} control steps (first: "
                f"{missing[0]}): the recording lost messages"
            )
            if bag.damaged:
                unscored(rec, lost + " (the bag is damaged)", "corrupt")
            else:
                unscored(rec, lost, "incomplete_recording", error=False)
            continue
        if rec.status in ("completed", "failed"):
            key = (
                rec.label,
                rec.start["steps"],
                rec.start["vehicle"],
                rec.start["track"],
                is_ball(rec),
            )
            groups.setdefault(key, []).append(rec)
        else:
            unscored(
                rec, rec.status + (f": {rec.end.get('error')}" if rec.end else ""), error=False
            )
    for (label, *_), recs in groups.items():
        m = score(recs, objective)
        lo, hi = REWARD_RANGE
        bad = [i for i in range(len(recs)) if not lo - 1e-6 <= float(m.reward[i]) <= hi + 1e-6]
        for i in bad:
            unscored(
                recs[i],
                f"average reward {float(m.reward[i]):.6g} outside [{lo:g}, "
                f"{hi:g}]: the recording is corrupt",
                "corrupt",
            )
        if bad:
            keep = torch.tensor([i for i in range(len(recs)) if i not in bad], dtype=torch.long)
            m = EpisodeMetrics(
                *(
                    None if getattr(m, f.name) is None else getattr(m, f.name)[keep]
                    for f in dataclasses.fields(EpisodeMetrics)
                )
            )
            recs = [r for i, r in enumerate(recs) if i not in bad]
            if not recs:
                continue
        metrics[label] = m if label not in metrics else _concat(metrics[label], m)
        for i, rec in enumerate(recs):
            rows.append(_row(rec, m, i))
    present = {(r.label, r.start["index"]) for r in records}
    for label, index in expected_episodes(run):
        if (label, index) in present:
            continue
        why = "missing from the bag (no start event" + (
            "; the bag is damaged)" if bag.errors else ")"
        )
        errors.append(f"bag '{bag.path}': episode {index} of {label}: {why} — not scored")
        not_scored.append(f"{label} episode {index}: {why}")
        rows.append(
            {
                "label": label,
                "vehicle": run.get("vehicle", ""),
                "task": run.get("task", ""),
                "seed": run.get("seed", ""),
                "index": index,
                "dynamics": run.get("dynamics", ""),
                "dr_level": run.get("dr_level", ""),
                "episode_id": "",
                "status": "missing",
            }
        )
    balls = [m for _, m in bag.get(resolve(namespace, "ball/odom"))]
    catches, by_id = {}, {r.start["episode_id"]: r for r in records}
    for row in rows:
        if row["status"] in ("completed", "failed") and is_ball(rec := by_id[row["episode_id"]]):
            c, w = episode_catches(rec, balls)
            warnings += w
            catches.setdefault((rec.label, rec.start["task"]), []).append(c)
            row |= {"throws": int(c["observed"].sum()), "catches": int(c["caught"].sum())}
    rows.sort(key=lambda r: (r["episode_id"] == "", r["episode_id"] or 0, r["label"], r["index"]))
    return BagResult(
        bag.path,
        run,
        records,
        rows,
        metrics,
        warnings,
        catches,
        errors,
        label=run_label(bag.path),
        not_scored=not_scored,
    )


def _concat(a: EpisodeMetrics, b: EpisodeMetrics) -> EpisodeMetrics:
    cat = lambda x, y: None if x is None or y is None else torch.cat((x, y))  # noqa: E731
    return EpisodeMetrics(
        *(cat(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(EpisodeMetrics))
    )


def _row(rec: EpisodeRecord, m: EpisodeMetrics | None, i: int | None) -> dict:
    """The episode's metrics.csv row (quad_eval.metrics_csv.COLUMNS, less `run`, which the
    report fills in with the bag's label)."""
    s = rec.start
    row = {
        "label": rec.label,
        "vehicle": s["vehicle"],
        "task": s["task"],
        "seed": s["seed"],
        "index": s["index"],
        "purpose": s.get("purpose", ""),
        "dynamics": s.get("dynamics", ""),
        "dr_level": s.get("dr_level", ""),
        "episode_id": s["episode_id"],
        "status": rec.status,
        "reward": "",
        "pos_rmse": "",
        "yaw_rmse": "",
        "failed": "",
    }
    if m is not None:
        failed = bool(m.failed[i])  # a failed episode's RMSEs are undefined (quad_eval.metrics)
        row |= {
            "reward": float(m.reward[i]),
            "failed": failed,
            "pos_rmse": "" if failed else float(m.pos_rmse[i]),
            "yaw_rmse": "" if failed else float(m.yaw_rmse[i]),
        }
    faults = (rec.end or {}).get("faults", {})
    row |= {f"faults_{k}": faults[k] for k in FAULT_KINDS if k in faults}
    timing = (rec.end or {}).get("timing") or {}
    if "dropped_commands" in timing:  # real time: what the deployment loop lost
        row |= {
            "control_steps": rec.end.get("steps_done", 0),
            "dropped_commands": timing["dropped_commands"],
            "latency_p50_ms": (timing.get("latency_ms") or {}).get("p50"),
            "latency_p99_ms": (timing.get("latency_ms") or {}).get("p99"),
            "jitter_p99_ms": (timing.get("jitter_ms") or {}).get("p99"),
        }
    return row


# ----------------------------------------------------------------------------- labels
def run_label(path) -> str:
    """A bag's name beside others: its run's name for runs/<name>/bag, else the folder's."""
    path = Path(path)
    return path.parent.name if path.name == "bag" and path.parent.name else path.name


def bag_labels(paths, explicit=None) -> list[str]:
    """Unique labels of several bags: `explicit` (one per bag, unique) or the run names,
    lengthened with parent folders until they differ (runs/A/bag, other/A/bag -> runs/A,
    other/A); the same bag given twice gets '#2'."""
    paths = [Path(p).resolve() for p in paths]
    if explicit:
        if len(explicit) != len(paths):
            raise ValueError(f"--label: {len(explicit)} label(s) for {len(paths)} bag(s)")
        if len(set(explicit)) != len(explicit):
            raise ValueError(f"--label: labels must be unique, got {list(explicit)}")
        return list(explicit)
    parts = [p.parts[:-1] if p.name == "bag" and len(p.parts) > 2 else p.parts for p in paths]
    distinct = list(dict.fromkeys(parts))
    depth = 1
    while True:
        names = {q: "/".join(q[-depth:]) for q in distinct}
        if len(set(names.values())) == len(distinct) or depth >= max(len(q) for q in distinct):
            break
        depth += 1
    labels = [names[q] for q in parts]
    seen, out = {}, []
    for label in labels:
        seen[label] = seen.get(label, 0) + 1
        out.append(label if seen[label] == 1 else f"{label}#{seen[label]}")
    return out


# ----------------------------------------------------------------------------- timing
def timing_summary(rows: list[dict]) -> list[dict]:
    """Per controller label, over its real-time episodes: control steps, dropped commands and
    their fraction, the worst episode's latency p99 and jitter p99 (ms)."""
    out = {}
    for r in rows:
        if "dropped_commands" not in r:
            continue
        s = out.setdefault(
            r["label"],
            {
                "label": r["label"],
                "episodes": 0,
                "control_steps": 0,
                "dropped_commands": 0,
                "latency_p99_ms": None,
                "jitter_p99_ms": None,
            },
        )
        s["episodes"] += 1
        s["control_steps"] += int(r.get("control_steps") or 0)
        s["dropped_commands"] += int(r["dropped_commands"] or 0)
        for key in ("latency_p99_ms", "jitter_p99_ms"):
            if r.get(key) is not None:
                s[key] = r[key] if s[key] is None else max(s[key], r[key])
    for s in out.values():
        s["dropped_fraction"] = s["dropped_commands"] / max(s["control_steps"], 1)
    return list(out.values())
