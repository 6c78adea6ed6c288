#!/usr/bin/env python3
"""Write docs/performance.md from the benchmark records (never by hand).

    python bench/performance_page.py [--results bench/results] [--out docs/performance.md]

Reads bench/results/kernels.json and ros_loop.json (issue 25's rows, before and after, from
bench/kernels.py / bench/ros_loop.py --baseline) and profile_step.json /
profile_step-before.json (bench/profile_step.py: launches per control step, where the time
goes). For each row: before, after, target, met or not, and for a miss the measured reason
from the profile. Every figure carries the load average and machine it was taken under.
"""

import argparse
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _load(results: Path, name: str) -> dict | None:
    path = results / f"{name}.json"
    return json.loads(path.read_text()) if path.exists() else None


def _fmt(x) -> str:
    if x is None:
        return "—"
    if isinstance(x, int) or (isinstance(x, float) and x.is_integer() and abs(x) < 1e4):
        return f"{x:.0f}"
    if abs(x) >= 1e5:
        return f"{x / 1e6:.2f} M"
    return f"{x:.3g}"


def _met(row: dict) -> str:
    target, after = row.get("target"), row.get("after")
    if target is None or after is None:
        return ""
    ok = after <= target if row["target_is"] == "max" else after >= target
    return "met" if ok else "**missed**"


def _load_text(record: dict) -> str:
    before = record.get("load_average_before") or []
    after = record.get("load_average_after") or record.get("loadavg_at_end") or []
    return (
        f"load average {', '.join(f'{x:.2f}' for x in before)} at the start, "
        f"{', '.join(f'{x:.2f}' for x in after)} at the end"
    )


def offline_reasons(profile: dict | None) -> dict:
    """Measured reason per offline row key, from profile_step.json."""
    if not profile:
        return {}
    off = profile["offline"]
    out = {}
    n1 = off["rollout_N1"]
    top = sorted(n1["kernels"].items(), key=lambda kv: -kv[1]["us_per_launch"])
    out["closed_loop_n1_us"] = (
        f"{n1['launches_per_control_step']:.1f} kernel launches per control step, "
        f"{n1['us_in_launches_per_control_step']:.0f} us inside them (slowest: "
        + ", ".join(f"{k} {v['us_per_launch']:.0f} us" for k, v in top[:3])
        + f"), {n1['us_outside_launches_per_control_step']:.0f} us of Python and torch "
        "around them (controller, tensors, metrics): the per-launch cost of a batch of one "
        "(argument packing, the call into the compiled kernel) and the interpreter bound it"
    )
    n4 = off["rollout_N4096"]
    top = sorted(n4["kernels"].items(), key=lambda kv: -kv[1]["us_per_launch"])
    share = n4["us_in_launches_per_control_step"] / n4["us_per_control_step"]
    out["closed_loop_n4096_env_steps_per_s"] = (
        f"{share:.0%} of a control step is inside {n4['launches_per_control_step']:.1f} kernel "
        "launches: compute-bound, mostly "
        + ", ".join(f"{k} {v['us_per_launch']:.0f} us" for k, v in top[:3])
    )
    env = off["vec_env_N4096"]
    top = sorted(env["kernels"].items(), key=lambda kv: -kv[1]["us_per_launch"])
    out["rl_env_n4096_env_steps_per_s"] = (
        f"{env['launches_per_control_step']:.1f} launches per step take "
        f"{env['us_in_launches_per_control_step']:.0f} us (mostly "
        + ", ".join(f"{k} {v['us_per_launch']:.0f} us" for k, v in top[:2])
        + f"); {env['us_outside_launches_per_control_step']:.0f} us are torch outside them "
        "(action scaling, reward bookkeeping, auto-reset, TensorDict)"
    )
    return out


def ros_reasons(profile: dict | None) -> dict:
    if not profile or "lockstep" not in profile:
        return {}
    lock, budget = profile["lockstep"], profile["ros_per_step_us"]
    text = (
        f"one lockstep control step in one process takes {lock['us_per_control_step']:.0f}"
        f" us; the nodes' own parts (take, conversion, compute, publish, timed one by one)"
        f" sum to {budget['sum_us']:.0f} us (sim {budget['sim_node_us']:.0f}, trajectory "
        f"{budget['trajectory_node_us']:.0f}, GC {budget['gc_node_us']:.0f}); the other "
        f"{lock['us_left_to_executor_and_dds']:.0f} us are the executor, DDS and the "
        "recorder (cProfile: bench/results/profile_step.json)"
    )
    return {
        "lockstep_single_process_steps_per_s": text,
        "lockstep_separate_processes_steps_per_s": text,
    }


def evaluate_reason(kernels: dict | None, profile: dict | None) -> dict:
    """Why evaluate / bare dynamics stays above its target: what the closed loop computes
    per control step beyond the bare kernel's two physics substeps, and the start-up."""
    rows = (kernels or {}).get("rows", {})
    bare, total = rows.get("bare_dynamics_16384_s", {}), rows.get("evaluate_16384_s", {})
    start = rows.get("startup_cached_s", {}).get("after")
    if not profile or bare.get("after") is None or total.get("after") is None:
        return {}
    n4 = profile["offline"]["rollout_N4096"]
    bare_us = bare["after"] / (16384 * 500) * n4["n"] * 1e6  # per control step at N = 4096
    top = sorted(n4["kernels"].items(), key=lambda kv: -kv[1]["us_per_launch"])
    text = (
        f"per control step at N = {n4['n']} the closed loop takes {n4['us_per_control_step']:.0f}"
        f" us ({n4['us_in_launches_per_control_step']:.0f} us in its kernels: "
        + ", ".join(f"{k} {v['us_per_launch']:.0f}" for k, v in top[:3])
        + f") against {bare_us:.0f} us for the bare kernel's two physics substeps "
        f"({n4['us_per_control_step'] / bare_us:.1f}x: the observation, the GC law, the errors"
        " and the reward are compute the bare kernel does not do)"
    )
    if start is not None:
        text += f"; {start:.1f} s of the {total['after']:.1f} s are the cached start-up"
    return {"evaluate_over_bare_dynamics": text}


def realtime_reasons(record: dict | None) -> dict:
    """Why real-time latency and drops miss: the simulator's own timer jitter in the same
    runs shows how long a process waits for a core."""
    details = ((record or {}).get("details") or {}).get("after-0", {}).get("realtime")
    if not details:
        return {}
    jitter = max(d["jitter_p99_ms"] for d in details.values())
    text = (
        f"in the same runs the simulator's own 100 Hz timer fires with a p99 jitter of "
        f"{jitter:.1f} ms (no controller in that figure): the simulator, trajectory, controller"
        " and recorder processes share 2 cores, and an odometry -> command round trip needs two"
        " wake-ups (controller, then simulator)"
    )
    return {
        "realtime_latency_p99_ms": text,
        "realtime_dropped_commands": "a drop is a command later than the next control step "
        "(20 ms): the tail of the same scheduling delays; " + text,
    }


def default_benchmark_reason(record: dict | None) -> dict:
    """Where the default benchmark's wall time went (ros_loop.json details.default)."""
    split = ((record or {}).get("details") or {}).get("after-0", {}).get("default")
    if not split or split.get("episodes_s") is None:
        return {}
    text = f"of {split['total_s']:.0f} s, the 40 episodes (20 GC + 20 RL, 500 lockstep steps each"
    text += f", node start-up included) take {split['episodes_s']:.0f} s"
    if split.get("report_s") is not None:
        text += f" and the report (scoring, figures, the animation) {split['report_s']:.0f} s"
    return {"default_benchmark_s": text + "; the rest is process start and imports"}


def table(record: dict | None, reasons: dict, title: str) -> list:
    if record is None:
        return [f"## {title}", "", "Not measured yet (no record in bench/results).", ""]
    lines = [
        f"## {title}",
        "",
        f"Measured {record.get('created_utc', '?')} on {record.get('host', '?')} "
        f"({record.get('cpus', '?')} CPUs), commit {record.get('commit', '?')}"
        f"{' (dirty)' if record.get('dirty') else ''}; {_load_text(record)}.",
    ]
    base = record.get("baseline")
    if base:
        lines.append(
            f"Before = checkout {base.get('path')} at {base.get('commit')}, measured "
            "alternately with this one in the same run."
        )
    lines += [
        "",
        "| figure | before | after | target | | measured reason for a miss |",
        "|---|---|---|---|---|---|",
    ]
    for key, row in record["rows"].items():
        met = _met(row)
        reason = reasons.get(key, "") if met == "**missed**" else ""
        target = (
            ("≤ " if row["target_is"] == "max" else "≥ ") + _fmt(row["target"])
            if row.get("target") is not None
            else ""
        )
        lines.append(
            f"| {row['label']} | {_fmt(row.get('before'))} | {_fmt(row.get('after'))}"
            f" | {target} | {met} | {reason} |"
        )
    return lines + [""]


def profile_section(after: dict | None, before: dict | None) -> list:
    lines = ["## Launches per control step (bench/profile_step.py)", ""]
    if after is None and before is None:
        return lines + ["Not measured yet.", ""]
    lines += ["| loop | before: launches, us/step | after: launches, us/step |", "|---|---|---|"]
    for key, label in (
        ("rollout_N1", "rollout, N = 1"),
        ("rollout_N4096", "rollout, N = 4096"),
        ("vec_env_N4096", "RL env step, N = 4096"),
    ):
        cells = []
        for rec in (before, after):
            r = rec["offline"].get(key) if rec else None
            cells.append(
                f"{r['launches_per_control_step']:.1f}, {r['us_per_control_step']:.0f}"
                if r
                else "—"
            )
        lines.append(f"| {label} | {cells[0]} | {cells[1]} |")
    if before is None:
        lines.append("\nNo before column: bench/profile_step.py was written after the baseline.")
    for name, rec in (("before", before), ("after", after)):
        if rec:
            lines.append(f"\n{name}: {_load_text(rec)}, commit {rec.get('commit', '?')}.")
    return lines + [""]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--results", type=Path, default=ROOT / "bench" / "results")
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "performance.md")
    args = p.parse_args(argv)
    kernels, ros = _load(args.results, "kernels"), _load(args.results, "ros_loop")
    prof, prof_before = (
        _load(args.results, "profile_step"),
        _load(args.results, "profile_step-before"),
    )
    lines = [
        "# Performance",
        "",
        "Generated by `python bench/performance_page.py` from bench/results (do not edit "
        "by hand). Issue 25's figures, before and after, each with the load and machine "
        "it was measured under; figures taken beside other work (load above ~1 on this "
        "2-core machine) are provisional.",
        "",
        "Rerun on an idle machine (RL campaign paused with `kill -STOP`, resumed with "
        "`kill -CONT`):",
        "",
        "```",
        "flock .git/heavy.lock python bench/profile_step.py",
        "flock .git/heavy.lock python bench/kernels.py --baseline BEFORE_CHECKOUT",
        "flock .git/heavy.lock python bench/ros_loop.py --baseline BEFORE_CHECKOUT",
        "python bench/performance_page.py",
        "```",
        "",
    ]
    offline = {**offline_reasons(prof), **evaluate_reason(kernels, prof)}
    lines += table(kernels, offline, "Offline (bench/kernels.py)")
    ros_why = {**ros_reasons(prof), **realtime_reasons(ros), **default_benchmark_reason(ros)}
    lines += table(ros, ros_why, "ROS (bench/ros_loop.py)")
    lines += profile_section(prof, prof_before)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines).rstrip() + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
