"""Rendering of bag metrics (quad_eval.bag_metrics) for `analyze` and `benchmark`: the
Markdown tables (accuracy per controller, the real-time loop, ball catching, the episodes not
scored), metrics.csv (quad_eval.metrics_csv), summary.md and figures/ (error over time, 3-D
path). Every file is written whole or not at all (quad_sim.atomic_file)."""

import errno
import math
import os
from pathlib import Path

import torch

from quad_eval.bag_metrics import BagResult, EpisodeRecord, run_label, timing_summary
from quad_eval.ball_analysis import catch_summary, format_catch_table
from quad_eval.metrics import summarize
from quad_eval.metrics_csv import write_metrics_csv
from quad_sim.atomic_file import atomic_write_text
from quad_sim.ball import task_episodes

DISK_FULL = (errno.ENOSPC, errno.EDQUOT)


LOST_STATUSES = ("incomplete_recording",)
"""Row statuses (quad_eval.bag_metrics) of an episode whose recording lost messages."""


def _episode_prefix(path, episode_id, label, index) -> str:
    """How quad_eval.bag_metrics names an episode in its warnings."""
    return f"bag '{path}': episode {episode_id} ({label}, index {index})"


def lost_episodes(result: BagResult, ran: list[dict] | None = None) -> list[str]:
    """One line per episode that ran but is missing or incomplete in the bag.

    ran: the end events of the episodes that ran (the benchmark's view): each must be in the
    bag with the same status and all its odometry. None (`analyze`, the bag alone): an episode
    lacking odometry, an episode id missing between recorded ones, and an episode without its
    end event that a later episode follows (the simulator ends one before the next starts)."""
    rows = {r["episode_id"]: r for r in result.rows if r["episode_id"] != ""}  # "": missing
    # an expected episode without a start event is already an error of the bag (bag_metrics)
    named = {(r["label"], r["index"]) for r in result.rows if r["status"] == "missing"}
    lines = []
    if ran is not None:
        for end in sorted(ran, key=lambda e: e["episode_id"]):
            eid = end["episode_id"]
            name = _episode_prefix(result.path, eid, end.get("label") or "?", end.get("index"))
            row = rows.get(eid)
            if row is None and (end.get("label"), end.get("index")) in named:
                continue
            if row is None:
                lines.append(
                    f"{name} ran ({end['status']}) but is missing from the bag: the "
                    "recording lost it — not scored"
                )
            elif row["status"] in LOST_STATUSES:
                lines.append(
                    f"{name} ran but the bag lacks part of its odometry: the recording "
                    "lost messages — not scored"
                )
            elif row["status"] not in (end["status"], "corrupt"):
                lines.append(
                    f"{name} ran ({end['status']}) but the bag holds it as "
                    f"{row['status']}: the recording lost its end — not scored"
                )
        return lines
    ids = sorted(rows)
    for eid in range(ids[0], ids[-1] + 1) if ids else ():
        row = rows.get(eid)
        if row is None and named:
            continue  # named by the expected episodes of the run metadata (bag_metrics)
        if row is None:
            lines.append(
                f"bag '{result.path}': episode {eid} is missing (the bag holds episodes "
                f"{ids[0]}..{ids[-1]} without it): the recording lost it"
            )
            continue
        name = _episode_prefix(result.path, eid, row["label"], row["index"])
        if row["status"] in LOST_STATUSES:
            lines.append(
                f"{name} lacks part of its odometry: the recording lost messages — not scored"
            )
        elif row["status"] == "incomplete" and eid < ids[-1]:
            lines.append(
                f"{name} has no end event although a later episode started: the "
                "recording lost it — not scored"
            )
    return lines


def without_lost(warnings: list[str], lost: list[str]) -> list[str]:
    """`warnings` less those about an episode a line of `lost` names (one line per episode)."""
    prefixes = [line[: line.index(")") + 1] for line in lost if ")" in line]
    return [w for w in warnings if not any(w.startswith(p) for p in prefixes)]


def format_timing_table(summaries: list[dict]) -> str:
    fmt = lambda v: "n/a" if v is None else f"{v:.2f}"  # noqa: E731
    lines = [
        "| controller | episodes | control steps | dropped commands | dropped (%) | "
        "latency p99 (ms, worst episode) | jitter p99 (ms, worst episode) |",
        "|" + "---|" * 7,
    ]
    for s in summaries:
        lines.append(
            f"| {s['label']} | {s['episodes']} | {s['control_steps']} | "
            f"{s['dropped_commands']} | {100 * s['dropped_fraction']:.1f} | "
            f"{fmt(s['latency_p99_ms'])} | {fmt(s['jitter_p99_ms'])} |"
        )
    return "\n".join(lines)


def summary_rows(metrics: dict) -> list[dict]:
    return [{"label": label, **summarize(m)} for label, m in metrics.items()]


def _num(fmt: str, v: float) -> str:
    return fmt.format(v) if math.isfinite(v) else "-"


def format_table(summaries: list[dict]) -> str:
    """Markdown table: mean ± std, median [IQR] of reward, position and yaw RMSE (the RMSEs
    over the episodes that did not fail: '-' when every one failed; quad_eval.metrics)."""
    head = (
        "| controller | episodes | failures | reward mean ± std | reward median [IQR] | "
        "pos RMSE (m) mean ± std | pos RMSE median [IQR] | yaw RMSE (rad) mean ± std | "
        "yaw RMSE median [IQR] |"
    )
    lines = [head, "|" + "---|" * 9]
    for s in summaries:
        cells = [s["label"], str(s["episodes"]), str(s["failures"])]
        for name, fmt in (("reward", "{:.3f}"), ("pos_rmse", "{:.4f}"), ("yaw_rmse", "{:.4f}")):
            lo, hi = s[f"{name}_iqr"]
            if not math.isfinite(s[name + "_mean"]):
                cells += ["-", "-"]
                continue
            cells.append(f"{_num(fmt, s[name + '_mean'])} ± {_num(fmt, s[name + '_std'])}")
            cells.append(f"{_num(fmt, s[name + '_median'])} [{_num(fmt, lo)}, {_num(fmt, hi)}]")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def format_not_scored(results: list[BagResult]) -> str:
    """One 'not scored: <why>' line per expected episode without a score ('' when none)."""
    several = len(results) > 1
    lines = [
        f"- not scored: {(res.label or run_label(res.path)) + ': ' if several else ''}{line}"
        for res in results
        for line in res.not_scored
    ]
    return "\n".join(lines)


def metrics_rows(results: list[BagResult]) -> list[dict]:
    """The metrics.csv rows of one or several bags, `run` being each bag's label."""
    return [{"run": res.label or run_label(res.path)} | r for res in results for r in res.rows]


def plot_path_3d(rec: EpisodeRecord, path: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = rec.start
    steps, dt = s["steps"], float(s["control_dt"])
    traj = task_episodes(
        s["task"], s["seed"], [s["index"]], s["purpose"], dtype=torch.float64
    ).trajectory
    goal = torch.cat([traj.at(k * dt) for k in range(steps + 1)])
    ks = sorted(rec.odom)
    com = torch.tensor([rec.odom[k][0] for k in ks])
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(goal[:, 0], goal[:, 1], goal[:, 2], "--", label="reference g(t)")
    ax.plot(com[:, 0], com[:, 1], com[:, 2], label="vehicle (COM)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(f"{rec.label}: {s['task']} seed {s['seed']} episode {s['index']}")
    ax.legend()
    fig.tight_layout()
    _atomic_figure(path, lambda tmp: fig.savefig(tmp, dpi=120))
    plt.close(fig)


def _atomic_figure(path: Path, save):
    """SAVE(tmp) draws the figure into a temporary file of the same folder, moved onto PATH."""
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    try:
        save(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_report(
    results: list[BagResult], out: Path, title: str = "Run summary", animation=None
) -> str:
    """metrics.csv, summary.md and figures/ for one or several bags, in this order; returns
    the table. `animation` (quad_eval.animation.AnimationRequest, optional): also the flight
    animation figures/<its file_name()>, linked in summary.md. A full disk stops the writing
    with one line in the first result's errors (what was written before is kept, each file
    whole); other OSErrors propagate."""
    several = len(results) > 1
    metrics = {}
    for res in results:
        prefix = f"{res.label or run_label(res.path)}: " if several else ""
        for label, m in res.metrics.items():
            metrics[prefix + label] = m
    rows = metrics_rows(results)
    table = format_table(summary_rows(metrics))
    timing = timing_summary(
        [r | {"label": (f"{r['run']}: " if several else "") + r["label"]} for r in rows]
    )
    if timing:
        table += (
            "\n\nReal-time loop (dropped commands, odometry -> command latency, physics "
            "period jitter):\n\n" + format_timing_table(timing)
        )
    catch_rows = catch_summary({k: v for res in results for k, v in res.catches.items()})
    if catch_rows:
        table += "\n\nBall catching (catches counted from the bag):\n\n" + format_catch_table(
            catch_rows
        )
    unscored = format_not_scored(results)
    if unscored:
        table += "\n\nEpisodes without a score:\n\n" + unscored
    lines = [f"# {title}", "", table, ""]
    for res in results:
        run = res.run
        lines += [
            f"- bag `{res.path}`: task {run.get('task', '?')}, vehicle "
            f"{run.get('vehicle', '?')}, dynamics {run.get('dynamics', '?')}, clock "
            f"{run.get('clock_mode', '?')}, commit {run.get('commit', '?')}"
        ]
        lines += [f"  - ERROR: {e}" for e in res.errors]
        lines += [f"  - warning: {w}" for w in res.warnings]
    figures = []  # (file name, draw(path))
    if metrics:
        from quad_eval.plots import plot_error_over_time

        dt = float(results[0].episodes[0].start["control_dt"])
        history = {label: m.error_history for label, m in metrics.items()}
        figures.append(
            (
                "error_over_time.png",
                lambda path: _atomic_figure(
                    path, lambda tmp: plot_error_over_time(history, dt, tmp)
                ),
            )
        )
        lines += ["", "![error over time](figures/error_over_time.png)"]
    for res in results:
        scored = [e for e in res.episodes if e.status in ("completed", "failed")]
        if scored:
            safe = "".join(
                c if c.isalnum() or c in "-_." else "_" for c in (res.label or run_label(res.path))
            )
            name = f"path_3d_{safe}.png" if several else "path_3d.png"
            figures.append((name, lambda path, rec=scored[0]: plot_path_3d(rec, path)))
            lines += [f"![3-D path](figures/{name})"]
    if animation is not None:
        from quad_eval.animation import render

        name = animation.file_name()
        figures.append(
            (
                name,
                lambda path: _atomic_figure(
                    path, lambda tmp: render(animation.flights, tmp, animation.fps, animation.size)
                ),
            )
        )
        f = animation.flights[0]
        text = f"flight animation: {f.task}, episode {f.index}, " + ", ".join(
            fl.label for fl in animation.flights
        )
        lines += [
            "",
            f"![{text}](figures/{name})"
            if name.endswith(".gif")
            else f"[{text} (MP4)](figures/{name})",
        ]
    written = []
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / "figures").mkdir(exist_ok=True)
        write_metrics_csv(rows, out / "metrics.csv")
        written.append("metrics.csv")
        atomic_write_text(out / "summary.md", "\n".join(lines) + "\n")
        written.append("summary.md")
        for name, draw in figures:
            draw(out / "figures" / name)
            written.append(f"figures/{name}")
    except OSError as exc:
        if exc.errno not in DISK_FULL:
            raise
        results[0].errors.append(
            f"disk full: cannot write the report to '{out}' ({exc.strerror or exc}): "
            + (f"kept {', '.join(written)}, the rest not written" if written else "nothing written")
        )
    return table
