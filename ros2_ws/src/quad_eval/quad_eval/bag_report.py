"""Rendering of bag metrics (quad_eval.bag_metrics) for `analyze` and `benchmark`: the
Markdown tables (accuracy per controller, the real-time loop, ball catching), metrics.csv
(quad_eval.metrics_csv), summary.md and figures/ (error over time, 3-D path)."""

from pathlib import Path

import torch

from quad_eval.bag_metrics import BagResult, EpisodeRecord, run_label, timing_summary
from quad_eval.ball_analysis import catch_summary, format_catch_table
from quad_eval.metrics import summarize
from quad_eval.metrics_csv import write_metrics_csv
from quad_sim.ball import task_episodes


def format_timing_table(summaries: list[dict]) -> str:
    fmt = lambda v: "n/a" if v is None else f"{v:.2f}"  # noqa: E731
    lines = ["| controller | episodes | control steps | dropped commands | dropped (%) | "
             "latency p99 (ms, worst episode) | jitter p99 (ms, worst episode) |",
             "|" + "---|" * 7]
    for s in summaries:
        lines.append(f"| {s['label']} | {s['episodes']} | {s['control_steps']} | "
                     f"{s['dropped_commands']} | {100 * s['dropped_fraction']:.1f} | "
                     f"{fmt(s['latency_p99_ms'])} | {fmt(s['jitter_p99_ms'])} |")
    return "\n".join(lines)


def summary_rows(metrics: dict) -> list[dict]:
    return [{"label": label, **summarize(m)} for label, m in metrics.items()]


def format_table(summaries: list[dict]) -> str:
    """Markdown table: mean ± std, median [IQR] of reward, position and yaw RMSE."""
    head = ("| controller | episodes | failures | reward mean ± std | reward median [IQR] | "
            "pos RMSE (m) mean ± std | pos RMSE median [IQR] | yaw RMSE (rad) mean ± std | "
            "yaw RMSE median [IQR] |")
    lines = [head, "|" + "---|" * 9]
    for s in summaries:
        cells = [s["label"], str(s["episodes"]), str(s["failures"])]
        for name, fmt in (("reward", "{:.3f}"), ("pos_rmse", "{:.4f}"), ("yaw_rmse", "{:.4f}")):
            lo, hi = s[f"{name}_iqr"]
            cells.append(f"{fmt.format(s[name + '_mean'])} ± {fmt.format(s[name + '_std'])}")
            cells.append(f"{fmt.format(s[name + '_median'])} [{fmt.format(lo)}, "
                         f"{fmt.format(hi)}]")
        lines.append("| " + " | ".join(cells) + " |")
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
    traj = task_episodes(s["task"], s["seed"], [s["index"]], s["purpose"],
                         dtype=torch.float64).trajectory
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
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_report(results: list[BagResult], out: Path, title: str = "Run summary") -> str:
    """metrics.csv, summary.md and figures/ for one or several bags; returns the table."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "figures").mkdir(exist_ok=True)
    several = len(results) > 1
    metrics = {}
    for res in results:
        prefix = f"{res.label or run_label(res.path)}: " if several else ""
        for label, m in res.metrics.items():
            metrics[prefix + label] = m
    rows = metrics_rows(results)
    write_metrics_csv(rows, out / "metrics.csv")
    table = format_table(summary_rows(metrics))
    timing = timing_summary([r | {"label": (f"{r['run']}: " if several else "") + r["label"]}
                             for r in rows])
    if timing:
        table += ("\n\nReal-time loop (dropped commands, odometry -> command latency, physics "
                  "period jitter):\n\n" + format_timing_table(timing))
    catch_rows = catch_summary({k: v for res in results for k, v in res.catches.items()})
    if catch_rows:
        table += "\n\nBall catching (catches counted from the bag):\n\n" + format_catch_table(
            catch_rows)
    lines = [f"# {title}", "", table, ""]
    for res in results:
        run = res.run
        lines += [f"- bag `{res.path}`: task {run.get('task', '?')}, vehicle "
                  f"{run.get('vehicle', '?')}, dynamics {run.get('dynamics', '?')}, clock "
                  f"{run.get('clock_mode', '?')}, commit {run.get('commit', '?')}"]
        lines += [f"  - ERROR: {e}" for e in res.errors]
        lines += [f"  - warning: {w}" for w in res.warnings]
    if metrics:
        from quad_eval.plots import plot_error_over_time

        dt = float(results[0].episodes[0].start["control_dt"])
        plot_error_over_time({label: m.error_history for label, m in metrics.items()}, dt,
                             out / "figures" / "error_over_time.png")
        lines += ["", "![error over time](figures/error_over_time.png)"]
    for res in results:
        scored = [e for e in res.episodes if e.status in ("completed", "failed")]
        if scored:
            safe = "".join(c if c.isalnum() or c in "-_." else "_"
                           for c in (res.label or run_label(res.path)))
            name = f"path_3d_{safe}.png" if several else "path_3d.png"
            plot_path_3d(scored[0], out / "figures" / name)
            lines += [f"![3-D path](figures/{name})"]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    return table
