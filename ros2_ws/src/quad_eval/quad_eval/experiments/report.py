"""Outputs of the experiments: per experiment <out>/<name>/ (README.md, table.md, table.csv,
stats.csv, metrics.csv, figures, provenance.json) and, for several, the report
<out>/README.md."""

import json
import os
import re
from pathlib import Path

from quad_eval.experiments import figures
from quad_eval.experiments.claims import claims_markdown
from quad_eval.experiments.lag import lag_markdown, lag_rows, lag_sentences
from quad_eval.experiments.stats import ALPHA, BOOTSTRAP
from quad_eval.experiments.tables import (
    approach_markdown,
    cell_rows,
    change_markdown,
    change_rows,
    episode_rows,
    metrics_markdown,
    sentences,
    terms_markdown,
    test_rows,
    tests_markdown,
    write_csv,
)
from quad_eval.metrics_csv import write_metrics_csv
from quad_eval.run_metadata import run_metadata

STATS_NOTE = (
    "How to read the statistics: every comparison is paired over the same episodes (same "
    "indices, same 'eval' seed). *Mean advantage of a* is the mean over episodes of a − b for "
    "the reward (b − a for an RMSE, so > 0 always means a is better), with a percentile "
    f"bootstrap 95 % CI ({BOOTSTRAP} resamples); *median* is the median of the same per-episode "
    "advantage; *Holm p* is the two-sided Wilcoxon signed-rank p (scipy.stats.wilcoxon: exact "
    "up to 50 distinct non-zero differences, else the normal approximation), Holm-Bonferroni "
    "adjusted over every comparison × measure of the experiment. A controller "
    f"*wins* a measure when Holm p < {ALPHA} and the whole CI is on its side (and the median "
    "agrees); *mixed* when the test rejects but the mean's CI or the median disagree; otherwise "
    "*not significant*."
)


THROWN_FROM = {"start": "the start position", "previous": "the previous crossing point"}


def _provenance(result, meta: dict) -> dict:
    o = result.options
    return meta | {
        "experiment": result.experiment.name,
        "episodes": {
            "purpose": "eval",
            "seed": o.seed,
            "indices": f"0..{o.episodes - 1}",
            "steps": o.steps,
            "ball_evaluations": o.ball_evaluations,
            "times_to_catch": list(o.times_to_catch),
            "ball_throw_origin": o.ball_throw_origin,
        },
        "conditions": [c.name for c in result.experiment.conditions],
        "models": result.models,
        "missing": [str(m) for m in result.missing],
    }


_LINK = re.compile(r"\]\(([^)\s]*)\)")


def links_from(markdown: str, folder: str) -> str:
    """Rewrite the relative links of markdown written for <out>/ so that they resolve from
    <out>/<folder>/: 'folder/x' becomes 'x', 'folder/' becomes './', anything else '../x'."""

    def move(match: re.Match) -> str:
        target = match.group(1)
        if target.startswith(("http://", "https://", "mailto:", "#", "/")):
            return match.group(0)
        if target == f"{folder}/":
            return "](./)"
        if target.startswith(f"{folder}/"):
            return f"]({target[len(folder) + 1 :]})"
        return f"](../{target})"

    return _LINK.sub(move, markdown)


def _display_path(file: str) -> str:
    """A model file as a reader can find it: from ros2_ws/ on, or relative to the working
    directory (the checkout) when it lies below it, else as given."""
    if "ros2_ws/" in file:
        return file[file.index("ros2_ws/") :]
    try:
        return str(Path(file).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return file


def _models_markdown(result, commit: str) -> str:
    lines = [f"Commit `{commit}`. Models used (file, SHA-256):", ""]
    for key, m in result.models.items():
        where = _display_path(m["file"])
        lines.append(
            f"- {key.split('/')[1]} ({m['vehicle']}): `{m['kind']}` "
            f"**{m['name']}** (`{where}`), sha256 `{m['sha256'][:16]}`"
        )
    for m in result.missing:
        lines.append(f"- **{m}**")
    return "\n".join(lines) + "\n"


def write_experiment(result, out: Path, meta: dict, number: int) -> str:
    """Write <out>/<name>/ and return its Markdown section (links relative to <out>)."""
    exp = result.experiment
    d = out / exp.name
    d.mkdir(parents=True, exist_ok=True)
    prov = _provenance(result, meta)
    (d / "provenance.json").write_text(json.dumps(prov, indent=2, default=str) + "\n")
    commit = f"{meta.get('commit')}{' (dirty)' if meta.get('dirty') else ''}"
    write_csv(cell_rows(result), d / "table.csv")
    write_metrics_csv(episode_rows(result), d / "metrics.csv")
    if result.tests:
        write_csv(test_rows(result), d / "stats.csv")
    table = metrics_markdown(result)
    (d / "table.md").write_text(f"# {exp.title}\n\n{table}\n{_models_markdown(result, commit)}")
    figs = []
    if exp.name == "ablation":
        figs.append(figures.ablation_gap(result, d / "gap.png"))
    elif exp.name == "ball":
        figs.append(figures.ball_success(result, d / "success_rate.png"))
        figs.append(figures.ball_approach(result, d / "approach.png"))
    elif exp.name == "seeds":
        figs.append(figures.paired_advantages(result, d / "advantage.png"))
    elif exp.name in ("best", "transient"):
        for cond in exp.conditions:
            figs.append(figures.errors_over_time(result, cond, d / f"errors_{cond.short}.png"))
    change = ""
    if exp.name in ("dr", "dynamics"):
        rows = change_rows(result)
        if rows:
            write_csv(rows, d / "change.csv")
            figs.append(
                figures.change(
                    rows,
                    d / "change.png",
                    f"{exp.title}: training → evaluation conditions\n({exp.cells[0][1].name})",
                )
            )
        change = (
            "#### Change between training and evaluation conditions\n\n"
            + change_markdown(rows)
            + "\n"
        )
    if exp.name == "ball" and result.approach:
        change = (
            "#### How each controller flies to the crossing point\n\n"
            "e = the end-effector's remaining way to the crossing point along the line "
            "from where it was at the throw, over that distance: 1 at the throw, 0 on "
            "the goal, negative past it (overshoot); medians over the throws of T = "
            "1.53 s at least 0.2 m long. A ball is caught when |e| × distance ≤ 0.04 m "
            "at T: a controller that overshoots at one T and has settled at a later one "
            "gives a non-monotone success curve.\n\n" + approach_markdown(result) + "\n"
        )
    if exp.name == "best":
        change = (
            "#### Where the reward goes: its terms at both tolerances\n\n"
            "Mean per-step value of each term of r/dt (15 exp(-|e_p|²/δ_p), −4 |e_ψ|, "
            "−0.05 |e_v|, −0.01 |e_ω|) over the episodes; the sum is the reward of the "
            "flown steps. The aerial manipulator tracks its end-effector, 0.16 m from the "
            "COM, so a yaw error e_ψ alone moves it by up to 0.16 m × e_ψ: compare its "
            "tracking term at δ_p 0.1 and 0.8 with the quadrotor's.\n\n"
            + terms_markdown(result)
            + "\n"
        )
    if exp.name == "lag":
        rows = lag_rows(result)
        if rows:
            write_csv(rows, d / "lag.csv")
            figs.append(figures.lag_tolerance(rows, d / "lag_tolerance.png"))
        change = (
            f"#### Mean reward (diverged episodes of {result.options.episodes}) against the "
            "motor lag\n\n"
            + lag_markdown(rows)
            + "\n"
            + "\n".join(f"- {s}" for s in lag_sentences(rows))
            + "\n"
        )
    parts = [
        f"## {number}. {exp.title}\n",
        exp.spec + "\n",
        _models_markdown(result, commit),
        "#### Table\n",
        table,
        change,
    ]
    for f in figs:
        if f is not None:
            parts.append(f"![{exp.title}]({exp.name}/{f.name})\n")
    parts += ["#### What the numbers say\n"]
    parts += [f"- {s}" for s in sentences(result)]
    parts += [
        "",
        "<details><summary>Paired tests</summary>\n",
        tests_markdown(result),
        "</details>\n",
        f"Files: [`{exp.name}/`]({exp.name}/) (table.md, table.csv, "
        "stats.csv, metrics.csv, provenance.json).\n",
    ]
    section = "\n".join(parts)
    (d / "README.md").write_text(links_from(section, exp.name) + "\n" + STATS_NOTE + "\n")
    return section


def write_report(results, sections, out: Path, meta: dict, wall_s: float, command: str) -> Path:
    missing = sorted({str(m) for r in results for m in r.missing})
    o = results[0].options
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    head = [
        "# Results: the experiments of SPEC.md",
        "",
        "## The claims of the study",
        "",
        "Each claim of SPEC.md with the paired comparisons below that test it (generated from "
        "them: quad_eval/experiments/claims.py says how a verdict is reached).",
        "",
        claims_markdown(results),
        f"Regenerate with `{command}` (this page, every table, figure and CSV below). "
        f"Commit `{meta.get('commit')}`{' (dirty tree)' if meta.get('dirty') else ''}, "
        f"{meta.get('created_utc')}; {o.episodes} 'eval' episodes (seed {o.seed}, "
        f"{o.steps} control steps) per cell, {o.ball_evaluations} ball evaluations × 5 throws "
        f"per time-to-catch (thrown from above {THROWN_FROM[o.ball_throw_origin]}); "
        f"wall time {wall_s:.0f} s on {os.cpu_count()} CPU cores "
        f"(load average at the end {load}).",
        "",
        "The models are the shipped gain sets and policies at that commit (file hashes in each "
        "section and in `*/provenance.json`); GC-Man-Liss-FF and GC-Man-Hover-FF are the one "
        "hand-tuned GC-Man set evaluated on each task. Reference information None: both "
        "controllers see g(t) and g'(t) (v_d included, the symmetric choice of SPEC.md); the "
        "GC-None law uses v_d and psi_d' from g', a_d = j_d = s_d = 0, and w_d, dw_d derived "
        "from its desired force's feedback terms (ff_derivatives 'full'); the authors' text "
        "sets w_d = dw_d = 0 instead, which the ablation shows as GC-Opt-*-None-w0.",
        "",
        STATS_NOTE,
        "",
    ]
    if missing:
        head += (
            [
                "**Missing models** (run with `--skip-missing`: their rows and comparisons are "
                "left out, nothing else changes):",
                "",
            ]
            + [f"- {m}" for m in missing]
            + [""]
        )
    head += [
        "Contents: "
        + ", ".join(
            f"[{i}. {r.experiment.title}](#{_slug(i, r)})" for i, r in enumerate(results, 1)
        ),
        "",
    ]
    (out / "README.md").write_text("\n".join(head) + "\n" + "\n".join(sections))
    return out / "README.md"


def _slug(number: int, result) -> str:
    """GitHub's anchor of the section heading '{number}. {title}'."""
    text = f"{number}. {result.experiment.title}".lower()
    return "".join(ch for ch in text if ch.isalnum() or ch in " -").replace(" ", "-")


def metadata() -> dict:
    return run_metadata()
