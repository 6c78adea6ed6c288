"""The figures SPEC.md names (matplotlib, Agg): ablation gap bars, error over time per
controller (quad_eval.plots.plot_error_over_time), ball success rates, train -> eval change."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from quad_eval.experiments.registry import tags  # noqa: E402
from quad_eval.experiments.stats import wilson  # noqa: E402
from quad_eval.objective import MAX_REWARD  # noqa: E402
from quad_eval.plots import plot_error_over_time  # noqa: E402
from quad_sim.tasks import CONTROL_DT  # noqa: E402

COLORS = {"RL": "tab:blue", "GC": "tab:orange"}


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def normalised_gap(reward: np.ndarray) -> np.ndarray:
    """(15 - reward) / 15 per episode: 0 is perfect tracking, > 1 a net negative reward."""
    return (MAX_REWARD - np.asarray(reward, dtype=np.float64)) / MAX_REWARD


def ablation_gap(result, path: Path) -> Path:
    """Bars of the normalised gap (median, IQR whiskers) per model, one panel per evaluation
    task; bars grouped by data and reference information (SPEC order), colour = controller,
    hatched = hand-tuned (optimisation Man)."""
    exp = result.experiment
    conds = exp.conditions
    fig, axes = plt.subplots(1, len(conds), figsize=(6 * len(conds), 5.5), sharey=True)
    for ax, cond in zip(np.atleast_1d(axes), conds, strict=True):
        models = [m for m, c in exp.cells if c == cond]
        x, labels, prev = 0.0, [], None
        for m in models:
            t = tags(m.label)
            group = (t["data"], t["reference"])
            x += 1.6 if prev is not None and group != prev else 1.0
            prev = group
            labels.append((x, m.label))
            if not result.has(m):
                ax.text(
                    x,
                    0.02,
                    "missing",
                    rotation=90,
                    ha="center",
                    va="bottom",
                    fontsize=7,
                    transform=ax.get_xaxis_transform(),
                )
                continue
            gap = normalised_gap(result.metrics[(m.key, cond)].reward.cpu().numpy())
            q25, med, q75 = np.quantile(gap, [0.25, 0.5, 0.75])
            ax.bar(
                x,
                med,
                color=COLORS[t["controller"]],
                edgecolor="black",
                hatch="//" if t["optimisation"] == "Man" else None,
            )
            ax.errorbar(x, med, yerr=[[med - q25], [q75 - med]], color="black", capsize=3)
        ax.set_xticks(
            [p for p, _ in labels], [lbl for _, lbl in labels], rotation=60, ha="right", fontsize=8
        )
        ax.set_title(f"evaluated on {cond.task}")
        ax.set_yscale("log")
        ax.grid(True, axis="y", which="both", alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("normalised gap to max reward (median, IQR)")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in COLORS.values()]
    handles.append(plt.Rectangle((0, 0), 1, 1, facecolor="white", edgecolor="black", hatch="//"))
    fig.legend(handles, [*COLORS, "Man (hand-tuned)"], loc="upper center", ncol=3)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return _save(fig, path)


def errors_over_time(result, cond, path: Path) -> Path | None:
    """Position and yaw error over time, median and IQR band, per controller, on cond."""
    histories = {
        m.label: result.metrics[(m.key, cond)].error_history
        for m, c in result.experiment.cells
        if c == cond and result.has(m)
    }
    if not histories:
        return None
    return plot_error_over_time(histories, CONTROL_DT, path)


def ball_success(result, path: Path) -> Path:
    """Success rate (Wilson 95 % bars) against time-to-catch, per controller."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for m in result.experiment.models:
        if not result.has(m):
            continue
        per_t = result.ball[m.key]
        ts = sorted(per_t)
        rate = np.array([per_t[t].mean() for t in ts])
        ci = np.array([wilson(int(per_t[t].sum()), per_t[t].size) for t in ts])
        ax.errorbar(
            ts,
            rate,
            yerr=[rate - ci[:, 0], ci[:, 1] - rate],
            marker="o",
            capsize=3,
            label=f"{m.label} ({m.name})",
        )
    ax.set_xlabel("time-to-catch T (s)")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title("ball catching: catches / throws (Wilson 95 %)")
    return _save(fig, path)


def change(rows, path: Path, what: str) -> Path:
    """Mean reward of each model under its training conditions and under the evaluation
    conditions (arrow from the first to the second)."""
    fig, ax = plt.subplots(figsize=(7, 1.6 + 0.5 * max(len(rows), 1)))
    for i, r in enumerate(rows):
        a, b = r["reward_training"], r["reward_evaluation"]
        color = COLORS.get(r["model"].split("-")[0], "gray")
        ax.annotate(
            "", xy=(b, i), xytext=(a, i), arrowprops=dict(arrowstyle="->", color=color, lw=2)
        )
        ax.plot([a], [i], "o", color=color, mfc="white")
        ax.plot([b], [i], "o", color=color)
    ax.set_yticks(range(len(rows)), [r["model"] for r in rows])
    ax.set_xlabel("mean reward (○ training conditions → ● evaluation conditions)")
    ax.set_title(what)
    ax.grid(True, axis="x", alpha=0.3)
    ax.set_ylim(-0.6, len(rows) - 0.4)
    return _save(fig, path)


def lag_tolerance(rows, path: Path) -> Path:
    """Mean reward and diverged episodes against the motor time constant, one line per model."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for k, model in enumerate(dict.fromkeys(r["model"] for r in rows)):
        pts = sorted(
            (r["tau_m_ms"], r["reward_mean"], r["failures"] / r["episodes"])
            for r in rows
            if r["model"] == model
        )
        taus, reward, failed = zip(*pts, strict=True)
        style = "-" if model.startswith("RL") else "--"  # RL solid, GC dashed
        top.plot(taus, reward, style, marker="o", color=f"C{k}", label=model)
        bottom.plot(taus, [100 * f for f in failed], style, marker="o", color=f"C{k}")
    top.set_ylabel("mean reward ('eval' episodes)")
    top.legend(fontsize=8)
    top.grid(True, alpha=0.3)
    bottom.set_ylabel("diverged episodes (%)")
    bottom.set_xlabel("motor time constant τ_m (ms)")
    bottom.grid(True, alpha=0.3)
    top.set_title("Motor-lag tolerance, quadrotor Lissajous, Realistic dynamics")
    return _save(fig, path)


def ball_approach(result, path: Path) -> Path | None:
    """Along-track error over the throw distance against time since the throw (median and IQR
    over the throws of at least 0.2 m), the catch radius over the median distance as a band,
    and the four times-to-catch."""
    if not result.approach:
        return None
    fig, ax = plt.subplots(figsize=(8, 4.5))
    radius, dists = None, []
    for k, (key, (tau, e, dist)) in enumerate(result.approach.items()):
        keep = (dist >= 0.2) & np.isfinite(e).all(1)
        q = np.quantile(e[keep], [0.25, 0.5, 0.75], axis=0)
        label = key.split("/", 1)[1]
        ax.plot(tau, q[1], color=f"C{k}", label=label)
        ax.fill_between(tau, q[0], q[2], color=f"C{k}", alpha=0.15)
        dists.append(np.median(dist[keep]))
    from quad_sim.ball import BallConfig

    radius = BallConfig().catch_radius / float(np.median(dists))
    ax.axhspan(
        -radius,
        radius,
        color="gray",
        alpha=0.25,
        label=f"catch radius / median throw distance ({100 * radius:.1f} %)",
    )
    for t in result.options.times_to_catch:
        ax.axvline(t, color="black", lw=0.8, ls=":")
        ax.text(
            t,
            1.02,
            f"T = {t:g} s",
            ha="center",
            va="bottom",
            fontsize=8,
            transform=ax.get_xaxis_transform(),
        )
    ax.axhline(0, color="black", lw=0.8)
    ax.set_xlabel("time since the throw (s)")
    ax.set_ylabel("along-track error / throw distance")
    ax.set_ylim(-0.25, 1.05)
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(True, alpha=0.3)
    ax.set_title("Ball catching: flying to the crossing point (median, IQR)", pad=18)
    return _save(fig, path)


def paired_advantages(result, path: Path, measure: str = "reward") -> Path | None:
    """Mean advantage of a over b on MEASURE with its bootstrap 95 % CI, one row per comparison
    (a forest plot: a CI clear of 0 is a difference; the seed experiment's RL − GC per seed)."""
    tests = [t for _, m, t in result.tests if m == measure]
    if not tests:
        return None
    fig, ax = plt.subplots(figsize=(7, 1.4 + 0.5 * len(tests)))
    for i, t in enumerate(tests):
        lo, hi = t.ci
        color = COLORS["RL"] if t.mean_diff > 0 else COLORS["GC"]
        ax.errorbar(
            [t.mean_diff],
            [i],
            xerr=[[t.mean_diff - lo], [hi - t.mean_diff]],
            fmt="o",
            color=color,
            capsize=4,
        )
    ax.axvline(0.0, color="gray", lw=1)
    ax.set_yticks(
        range(len(tests)),
        [f"{t.a} − {t.b}\n{t.mean_diff:+.3f} [{t.ci[0]:+.3f}, {t.ci[1]:+.3f}]" for t in tests],
    )
    ax.set_ylim(-0.6, len(tests) - 0.4)
    ax.invert_yaxis()
    ax.set_xlabel(f"mean {measure} advantage over the same episodes (bootstrap 95 % CI)")
    ax.set_title(result.experiment.title)
    ax.grid(True, axis="x", alpha=0.3)
    return _save(fig, path)
