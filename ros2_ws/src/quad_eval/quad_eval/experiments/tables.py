"""Tables of an experiment: per cell failures, RMSEs and the reward at two position tolerances
(experiment_table), ball success rates, changes and the paired statistics;
the per-episode rows of its metrics.csv (quad_eval.metrics_csv)."""

import csv
import math
from pathlib import Path

import numpy as np

from quad_eval.experiments.stats import NAMES, describe, wilson
from quad_eval.metrics import mean_rmse, summarize
from quad_eval.metrics_csv import offline_rows
from quad_eval.objective import REWARD_TERMS
from quad_sim.ball import task_name

MEASURE_KEYS = ("reward", "pos_rmse", "yaw_rmse")


def cell_rows(result) -> list:
    """One dict per cell (CSV row): condition, model, file, summary; missing models marked."""
    rows = []
    for model, cond in result.experiment.cells:
        row = {
            "experiment": result.experiment.name,
            "condition": cond.name,
            "model": model.label,
            "kind": model.kind,
            "vehicle": model.vehicle,
            "file": model.name,
        }
        if not result.has(model):
            rows.append(row | {"status": "missing", "command": model.command})
            continue
        row |= {"status": "ok", "sha256": result.models[model.key]["sha256"][:12]}
        if cond.task == "ball":
            for t, c in sorted(result.ball[model.key].items()):
                lo, hi = wilson(int(c.sum()), c.size)
                rows.append(
                    row
                    | {
                        "time_to_catch_s": t,
                        "evaluations": c.shape[0],
                        "throws": c.size,
                        "catches": int(c.sum()),
                        "success_rate": c.mean(),
                        "success_ci95": f"{lo:.3f}-{hi:.3f}",
                    }
                )
            continue
        s = summarize(result.metrics[(model.key, cond)])
        row |= {"episodes": s["episodes"], "failures": s["failures"]}
        for k in MEASURE_KEYS:
            row |= {
                f"{k}_mean": s[f"{k}_mean"],
                f"{k}_std": s[f"{k}_std"],
                f"{k}_median": s[f"{k}_median"],
                f"{k}_q25": s[f"{k}_iqr"][0],
                f"{k}_q75": s[f"{k}_iqr"][1],
            }
        row |= {"delta_p": result.options.delta_p}
        for d, mean in s.get("reward_mean_at", {}).items():
            row[f"reward_mean_at_delta_p_{d}"] = mean
        rows.append(row)
    return rows


def episode_rows(result) -> list[dict]:
    """metrics.csv rows: every episode of every cell that ran (ball catching: one row per
    evaluation and time-to-catch, with its throws and catches)."""
    name, seed = result.experiment.name, result.options.seed
    rows = []
    for model, cond in result.experiment.cells:
        if not result.has(model):
            continue
        common = dict(
            run=name,
            label=model.label,
            vehicle=cond.vehicle,
            seed=seed,
            purpose="eval",
            dynamics=cond.dynamics,
            dr_level=cond.dr_level,
        )
        if cond.task == "ball":
            for t, c in sorted(result.ball[model.key].items()):
                rows += [
                    common
                    | {
                        "task": task_name(t),
                        "index": e,
                        "status": "completed",
                        "throws": int(c.shape[1]),
                        "catches": int(c[e].sum()),
                    }
                    for e in range(c.shape[0])
                ]
            continue
        m = result.metrics[(model.key, cond)]
        rows += offline_rows(m, task=cond.task, indices=range(len(m.reward)), **common)
    return rows


def write_csv(rows: list[dict], path: Path):
    """A table (table.csv, stats.csv, change.csv) as CSV: the union of the rows' keys, in
    first-seen order."""
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)


def metrics_markdown(result) -> str:
    """Per condition, the table of every model (missing ones named with their command)."""
    out = []
    for cond in result.experiment.conditions:
        cells = [m for m, c in result.experiment.cells if c == cond]
        out.append(f"**{cond.name}**\n")
        if cond.task == "ball":
            out.append(ball_markdown(result, cells))
            continue
        summaries = [
            {"label": m.label, **summarize(result.metrics[(m.key, cond)])}
            for m in cells
            if result.has(m)
        ]
        lines = experiment_table(summaries, result.options.delta_p).splitlines()
        for m in cells:
            if not result.has(m):
                lines.append(f"| {m.label} | missing | | make it with `{m.command}` |" + " |" * 5)
        out.append("\n".join(lines) + "\n")
    return "\n".join(out) + DELTA_P_NOTE.format(delta_p=result.options.delta_p)


DELTA_P_NOTE = (
    "\nThe RMSEs and failures do not depend on the reward's position tolerance δ_p; the reward "
    "does. *Reward* is at δ_p = {delta_p:g} (SPEC.md; every statistic and sentence uses it); "
    "*reward at δ_p 0.8* is the same flights as the authors' evaluation scores them (their "
    "environment recomputes δ_p from its curriculum and a fresh evaluation process stays at "
    "0.8).\n"
)


def experiment_table(summaries: list[dict], delta_p: float) -> str:
    """Markdown table of an experiment's condition: the δ_p-free measures first (failures,
    RMSEs over the episodes that did not fail), then the reward at DELTA_P (mean ± std, median
    [IQR]) and at the authors' 0.8."""
    head = (
        "| controller | episodes | failures | pos RMSE (m) mean ± std | yaw RMSE (rad) "
        f"mean ± std | reward (δ_p {delta_p:g}) mean ± std | median [IQR] | reward at δ_p "
        "0.8 (authors' evaluation) |"
    )
    lines = [head, "|" + "---|" * 8]

    def pm(s, name, fmt):
        if not math.isfinite(s[f"{name}_mean"]):
            return "-"
        return f"{s[f'{name}_mean']:{fmt}} ± {s[f'{name}_std']:{fmt}}"

    for s in summaries:
        lo, hi = s["reward_iqr"]
        authors = s.get("reward_mean_at", {}).get("0.8")
        lines.append(
            f"| {s['label']} | {s['episodes']} | {s['failures']} | {pm(s, 'pos_rmse', '.4f')} | "
            f"{pm(s, 'yaw_rmse', '.4f')} | {pm(s, 'reward', '.3f')} | "
            f"{s['reward_median']:.3f} [{lo:.3f}, {hi:.3f}] | "
            f"{'-' if authors is None else f'{authors:.3f}'} |"
        )
    return "\n".join(lines)


def ball_markdown(result, cells) -> str:
    times = result.options.times_to_catch
    lines = [
        "| controller | " + " | ".join(f"T = {t:g} s" for t in times) + " |",
        "|---|" + "---|" * len(times),
    ]
    for m in cells:
        if not result.has(m):
            lines.append(
                f"| {m.label} | missing: make it with `{m.command}` |" + " |" * (len(times) - 1)
            )
            continue
        cells_txt = []
        for t in times:
            c = result.ball[m.key][float(t)]
            lo, hi = wilson(int(c.sum()), c.size)
            cells_txt.append(f"{c.mean():.1%} [{lo:.1%}, {hi:.1%}] ({int(c.sum())}/{c.size})")
        lines.append(f"| {m.label} | " + " | ".join(cells_txt) + " |")
    return (
        "\n".join(lines) + "\n\nSuccess rate (catches / throws) with its Wilson 95 % "
        "interval; each cell is the evaluations x 5 throws of that time-to-catch.\n"
    )


def test_rows(result) -> list:
    rows = []
    for comp, measure, t in result.tests:
        rows.append(
            {
                "experiment": result.experiment.name,
                "comparison": comp.what,
                "a": t.a,
                "a_condition": comp.a[1].name,
                "b": t.b,
                "b_condition": comp.b[1].name,
                "measure": measure,
                "n": t.n,
                "mean_advantage_a": t.mean_diff,
                "ci95_low": t.ci[0],
                "ci95_high": t.ci[1],
                "median_advantage_a": t.median_diff,
                "wilcoxon_p": t.p,
                "holm_p": t.p_adj,
                "verdict": t.winner or t.verdict,
            }
        )
    return rows


def tests_markdown(result) -> str:
    if not result.tests:
        return "_No comparison could run._\n"
    lines = [
        "| comparison | measure | mean advantage of a [95 % CI] | median | Holm p | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for comp, measure, t in result.tests:
        lines.append(
            f"| {comp.what} (a = {t.a}, b = {t.b}) | {NAMES[measure]} | "
            f"{t.mean_diff:+.4g} [{t.ci[0]:+.4g}, {t.ci[1]:+.4g}] | "
            f"{t.median_diff:+.4g} | {t.p_adj:.2g} | **{t.winner or t.verdict}** |"
        )
    return "\n".join(lines) + "\n"


def sentences(result) -> list:
    """One sentence per comparison: the verdict on each measure."""
    by_comp = {}
    for comp, _, t in result.tests:
        by_comp.setdefault(comp.what, []).append(t)
    out = [
        f"{what}: " + "; ".join(describe(t) for t in tests) + "." for what, tests in by_comp.items()
    ]
    out += [f"{what}: not run (a model is missing)." for what in result.skipped]
    return out


def change_rows(result) -> list:
    """Per model: mean reward and RMSEs at its training conditions and at the evaluation
    conditions (dr / dynamics experiments)."""
    exp = result.experiment
    eval_cond = exp.cells[0][1]
    rows = []
    for m in exp.models:
        if not result.has(m):
            continue
        train = [c for mm, c in exp.cells if mm == m and c != eval_cond]
        tc = train[0] if train else eval_cond
        ev = result.metrics[(m.key, eval_cond)]
        tr = result.metrics[(m.key, tc)]
        row = {"model": m.label, "training": tc.name, "evaluation": eval_cond.name}
        for k in MEASURE_KEYS:  # RMSEs over the episodes that did not fail (quad_eval.metrics)
            a, b = (
                float(np.mean(x.reward.double().cpu().numpy()))
                if k == "reward"
                else mean_rmse(x, k)
                for x in (tr, ev)
            )
            row |= {f"{k}_training": a, f"{k}_evaluation": b, f"{k}_change": b - a}
        rows.append(row)
    return rows


def change_markdown(rows) -> str:
    lines = [
        "| model | trained under | reward: trained → evaluation conditions (Δ) | "
        "pos RMSE (m) (Δ) | yaw RMSE (rad) (Δ) |",
        "|---|---|---|---|---|",
    ]
    num = lambda v, f=".3f": format(v, f) if math.isfinite(v) else "-"  # noqa: E731
    for r in rows:
        cells = [
            f"{num(r[f'{k}_training'])} → {num(r[f'{k}_evaluation'])} "
            f"({num(r[f'{k}_change'], '+.3f')})"
            for k in MEASURE_KEYS
        ]
        lines.append(f"| {r['model']} | {r['training']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def terms_markdown(result) -> str:
    """Per cell and tolerance, the mean per-step value of each term of the reward (tracking
    kernel, yaw, velocity and rate penalties) over the episodes: where the reward goes."""
    head = "| controller | condition | δ_p | " + " | ".join(REWARD_TERMS) + " | sum (flown steps) |"
    lines = [head, "|" + "---|" * (len(REWARD_TERMS) + 4)]
    for model, cond in result.experiment.cells:
        metrics = result.metrics.get((model.key, cond))
        if metrics is None:
            continue
        for d, terms in sorted(metrics.reward_terms.items()):
            mean = terms.double().mean(0).tolist()
            lines.append(
                f"| {model.label} | {cond.vehicle} | {d:g} | "
                + " | ".join(f"{v:.3f}" for v in mean)
                + f" | {sum(mean):.3f} |"
            )
    return "\n".join(lines) + "\n"


def approach_markdown(result) -> str:
    """Per controller, how it flies to a thrown ball's crossing point (experiments.ball):
    first zero crossing of the along-track error, peak overshoot, and the remaining error at
    each time-to-catch (medians over the throws of at least 0.2 m)."""
    from quad_eval.experiments.ball import approach_summary

    times = result.options.times_to_catch
    lines = [
        "| controller | throws | median distance (m) | first zero crossing (s) | peak "
        "overshoot | " + " | ".join(f"e at T = {t:g} s" for t in times) + " |",
        "|---|---|---|---|---|" + "---|" * len(times),
    ]
    for model, _ in result.experiment.cells:
        if model.key not in result.approach:
            continue
        tau, e, dist = result.approach[model.key]
        s = approach_summary(tau, e, dist)
        keep = (dist >= 0.2) & np.isfinite(e).all(1)
        at = [float(np.median(e[keep, int(round(t / (tau[1] - tau[0])))])) for t in times]
        lines.append(
            f"| {model.label} | {s['throws']} | {s['distance_median_m']:.2f} | "
            f"{s['first_zero_crossing_s']:.2f} | {100 * s['peak_overshoot']:.1f} % | "
            + " | ".join(f"{100 * x:+.1f} %" for x in at)
            + " |"
        )
    return "\n".join(lines) + "\n"
