"""The claims of the study (SPEC.md, "Claims"), each tested by paired comparisons of the
experiments: the claims table at the top of the report, generated, never hand-written.

A check names one comparison (experiment, its `what`, a measure) and the outcome the claim
predicts: 'a' (a beats b), 'b' (b beats a), 'not a' (a does not beat b: b at least level) or
'not b'. A check is *confirmed* when the comparison's verdict (stats.Test.verdict: Holm-adjusted
Wilcoxon p < 0.05 and the bootstrap CI of the mean on one side) is what the claim predicts,
*refuted* when it is the opposite significant verdict, *inconclusive* otherwise (not significant,
or mixed). A claim is refuted when any of its checks is (even if others did not run), confirmed
when all are, inconclusive otherwise; 'not tested' when no paired test covers it (the note says
what shows it instead), 'not run' when a comparison did not run (a missing model or experiment)
and none that ran refutes it.
"""

from dataclasses import dataclass

from quad_eval.experiments.registry import SEEDS, seed_comparison
from quad_eval.experiments.stats import NAMES, UNITS, format_p


@dataclass(frozen=True)
class Check:
    experiment: str
    what: str
    """The comparison's `what` (registry.Comparison.what)."""
    expect: str = "a"
    measure: str = "reward"


@dataclass(frozen=True)
class Claim:
    number: int
    text: str
    checks: tuple = ()
    note: str = ""
    """What the checks leave out, or what shows an untested claim."""


def _abl(what: str, task: str = "lissajous", expect: str = "a") -> Check:
    return Check("ablation", f"{what}, evaluated on {task}", expect)


CLAIMS = (
    Claim(
        1,
        "Optimisation matters: GC-Opt beats GC-Man (both tasks).",
        (
            _abl("optimisation: Opt vs Man (GC, Liss, FF)"),
            _abl("optimisation: Opt vs Man (GC, Hover, FF)", "hover"),
        ),
    ),
    Claim(
        2,
        "Data matters: Lissajous-trained beats hover-trained on Lissajous, for RL and GC.",
        (_abl("data: Liss vs Hover (RL, Opt, FF)"), _abl("data: Liss vs Hover (GC, Opt, FF)")),
    ),
    Claim(
        3,
        "Future-reference information matters: FF beats None on Lissajous, for RL and GC.",
        (
            _abl("reference: FF vs None (RL, Opt, Liss)"),
            _abl("reference: FF vs None (GC, Opt, Liss)"),
        ),
    ),
    Claim(
        4,
        "For the GC, an integral (PID) instead of feedforward is worse than no feedforward "
        "at all (None).",
        (_abl("reference: None vs PID (GC, Opt, Liss)"),),
    ),
    Claim(
        5,
        "Best of the best: on the quadrotor RL-Opt-Liss-FF beats GC-Opt-Liss-FF; on the "
        "aerial manipulator GC-Opt-Liss-FF is at least level with RL.",
        (
            Check("best", "RL vs GC (Opt, Liss, FF), quadrotor"),
            *(Check("seeds", seed_comparison(k)) for k in SEEDS),
            Check("best", "RL vs GC (Opt, Liss, FF), aerial_manipulator", "not a"),
        ),
        "the quadrotor check is repeated for each training seed (experiment seeds); "
        "'overall the gap is small' is read from the mean advantages, not tested.",
    ),
    Claim(
        6,
        "Transient vs steady state: RL reduces a large initial error faster; GC converges "
        "to zero error while RL keeps a small steady-state offset.",
        (),
        "no paired test of the error's time course: see the transient experiment's "
        "error-over-time figure.",
    ),
    Claim(
        7,
        "Ball catching: RL-EE catches more than RL-COM, which catches more than GC.",
        (
            Check("ball", "RL-EE vs RL-COM", measure="catches"),
            Check("ball", "RL-COM vs GC", measure="catches"),
        ),
        "'most at short times-to-catch' is read from the per-T success table.",
    ),
    Claim(
        8,
        "Domain randomisation: RL beats GC when evaluated at 20 % DR (and degrades less).",
        tuple(Check("dr", f"RL-{p} vs GC-{p}, evaluated at DR 20 %") for p in (0, 20, 40)),
        "'degrades less' is read from the change table (training -> evaluation DR), not tested.",
    ),
    Claim(
        9,
        "Realistic dynamics: RL trained under Simple collapses under Realistic, RL trained "
        "under Realistic recovers, and the GC is barely affected.",
        (
            Check("dynamics", "change of RL-Simple: evaluation vs training conditions", "b"),
            Check("dynamics", "RL: Realistic vs Simple optimisation, evaluated under Realistic"),
            Check("dynamics", "change of GC-Simple: evaluation vs training conditions", "not b"),
        ),
        "the motor-lag experiment shows at which tau_m each controller breaks.",
    ),
)

OPPOSITE = {"a": "b", "b": "a", "not a": "a", "not b": "b"}
PREDICTS = {"a": "a better", "b": "b better", "not a": "a not better", "not b": "b not better"}


def check_verdict(verdict: str, expect: str) -> str:
    """'confirmed' | 'refuted' | 'inconclusive' of one comparison's stats verdict."""
    if expect.startswith("not "):
        return "refuted" if verdict == OPPOSITE[expect] else "confirmed"
    if verdict == expect:
        return "confirmed"
    return "refuted" if verdict == OPPOSITE[expect] else "inconclusive"


def claim_verdict(check_verdicts: list[str]) -> str:
    if not check_verdicts:
        return "not tested"
    if "refuted" in check_verdicts:  # a refutation stands whatever the checks not run say
        return "refuted"
    if "not run" in check_verdicts:
        return "not run"
    return "confirmed" if all(v == "confirmed" for v in check_verdicts) else "inconclusive"


def _find(results, check: Check):
    for r in results:
        if r.experiment.name != check.experiment:
            continue
        for comp, measure, t in r.tests:
            if comp.what == check.what and measure == check.measure:
                return t
    return None


def _statistic(t) -> str:
    unit = UNITS[t.measure]
    return (
        f"{t.a} − {t.b}: {t.mean_diff:+.3g}{unit} [{t.ci[0]:+.3g}, {t.ci[1]:+.3g}], "
        f"Holm {format_p(t.p_adj)}"
    )


def claim_rows(results) -> list[dict]:
    """One row per claim: number, claim, tests (the comparisons), verdict, statistic."""
    rows = []
    for claim in CLAIMS:
        verdicts, tests, stats = [], [], []
        for check in claim.checks:
            t = _find(results, check)
            name = NAMES[check.measure]
            tests.append(
                f"{check.experiment}: {check.what} ({name}; predicts {PREDICTS[check.expect]})"
            )
            if t is None:
                verdicts.append("not run")
                stats.append("not run")
                continue
            verdicts.append(check_verdict(t.verdict, check.expect))
            stats.append(f"{_statistic(t)} → {verdicts[-1]}")
        rows.append(
            {
                "number": claim.number,
                "claim": claim.text,
                "tests": tests or [claim.note],
                "verdict": claim_verdict(verdicts),
                "statistic": stats,
                "note": claim.note if claim.checks else "",
            }
        )
    return rows


def claims_markdown(results) -> str:
    lines = [
        "| # | claim of the study | tested by | verdict | statistic (mean advantage of a "
        "[95 % CI], Holm p) |",
        "|---|---|---|---|---|",
    ]
    for r in claim_rows(results):
        note = f" ({r['note']})" if r["note"] else ""
        lines.append(
            f"| {r['number']} | {r['claim']} | {'<br>'.join(r['tests'])} | "
            f"**{r['verdict']}** | {'<br>'.join(r['statistic']) or '-'}{note} |"
        )
    return "\n".join(lines) + "\n"
