"""The motor-lag tolerance experiment: each model's reward and failures against tau_m, and the
lag at which it breaks (more than BREAK_RATE of its episodes diverge)."""

from quad_eval.metrics import summarize

BREAK_RATE = 0.01
"""A model breaks at the smallest tau_m where more than this fraction of episodes diverge."""


def lag_rows(result) -> list[dict]:
    """One row per (model, tau_m): reward mean, failures, episodes (table order)."""
    rows = []
    for model, cond in result.experiment.cells:
        metrics = result.metrics.get((model.key, cond))
        if metrics is None:
            continue
        s = summarize(metrics)
        rows.append(
            {
                "model": model.label,
                "tau_m_ms": 1000 * cond.motor_time_constant,
                "reward_mean": s["reward_mean"],
                "failures": s["failures"],
                "episodes": s["episodes"],
            }
        )
    return rows


def breaking_lag(rows: list[dict], model: str) -> float | None:
    """The smallest tau_m (ms) at which MODEL diverges in more than BREAK_RATE of its episodes,
    None when it never does in the sweep."""
    for r in sorted((r for r in rows if r["model"] == model), key=lambda r: r["tau_m_ms"]):
        if r["failures"] > BREAK_RATE * r["episodes"]:
            return r["tau_m_ms"]
    return None


def _models(rows: list[dict]) -> list[str]:
    return list(dict.fromkeys(r["model"] for r in rows))


def lag_markdown(rows: list[dict]) -> str:
    """Model x tau_m: 'mean reward (failures)'."""
    taus = sorted({r["tau_m_ms"] for r in rows})
    head = "| model | " + " | ".join(f"τ_m {t:g} ms" for t in taus) + " | breaks at |"
    lines = [head, "|" + "---|" * (len(taus) + 2)]
    for m in _models(rows):
        by = {r["tau_m_ms"]: r for r in rows if r["model"] == m}
        cells = [
            f"{by[t]['reward_mean']:.3f} ({by[t]['failures']})" if t in by else "-" for t in taus
        ]
        lag = breaking_lag(rows, m)
        lines.append(
            f"| {m} | " + " | ".join(cells) + f" | {'-' if lag is None else f'{lag:g} ms'} |"
        )
    return "\n".join(lines) + "\n"


def lag_sentences(rows: list[dict]) -> list[str]:
    out = []
    taus = sorted({r["tau_m_ms"] for r in rows})
    for m in _models(rows):
        lag = breaking_lag(rows, m)
        if lag is None:
            out.append(
                f"{m} holds up to τ_m = {taus[-1]:g} ms (≤ {100 * BREAK_RATE:g} % of "
                "episodes diverge at every lag)."
            )
            continue
        r = next(r for r in rows if r["model"] == m and r["tau_m_ms"] == lag)
        out.append(
            f"{m} breaks at τ_m = {lag:g} ms: {r['failures']} of {r['episodes']} episodes diverge."
        )
    return out
