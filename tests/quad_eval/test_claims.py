"""The claims table: a verdict per claim from its comparisons' paired tests, never by hand."""

from types import SimpleNamespace

from quad_eval.experiments import claims
from quad_eval.experiments.stats import Test


def _test(a, b, mean, lo, hi, p, measure="reward"):
    return Test(a, b, measure, 1000, mean, (lo, hi), mean, p, p_adj=p)


def _result(name, tests):
    comps = [(SimpleNamespace(what=what), measure, t) for what, measure, t in tests]
    return SimpleNamespace(experiment=SimpleNamespace(name=name), tests=comps)


def test_check_verdicts_follow_the_prediction():
    assert claims.check_verdict("a", "a") == "confirmed"
    assert claims.check_verdict("b", "a") == "refuted"
    assert claims.check_verdict("not significant", "a") == "inconclusive"
    assert claims.check_verdict("mixed", "b") == "inconclusive"
    assert claims.check_verdict("not significant", "not a") == "confirmed"  # level is enough
    assert claims.check_verdict("a", "not a") == "refuted"
    assert claims.claim_verdict(["confirmed", "refuted"]) == "refuted"
    assert claims.claim_verdict(["confirmed", "inconclusive"]) == "inconclusive"
    assert claims.claim_verdict(["confirmed", "confirmed"]) == "confirmed"
    assert claims.claim_verdict([]) == "not tested"
    assert claims.claim_verdict(["confirmed", "not run"]) == "not run"
    assert claims.claim_verdict(["not run", "refuted"]) == "refuted"  # a refutation stands


def test_rows_carry_each_comparisons_statistic_and_the_claims_verdict():
    best = _result(
        "best",
        [
            (
                "RL vs GC (Opt, Liss, FF), quadrotor",
                "reward",
                _test("RL-Opt-Liss-FF", "GC-Opt-Liss-FF", 0.457, 0.374, 0.546, 1e-9),
            ),
            (
                "RL vs GC (Opt, Liss, FF), aerial_manipulator",
                "reward",
                _test("RL-Opt-Liss-FF", "GC-Opt-Liss-FF", -0.2, -0.4, 0.01, 0.2),
            ),
        ],
    )
    rows = {r["number"]: r for r in claims.claim_rows([best])}
    assert rows[5]["verdict"] == "not run"  # the seed experiment did not run
    assert rows[5]["statistic"][0] == (
        "RL-Opt-Liss-FF − GC-Opt-Liss-FF: +0.457 [+0.374, +0.546], Holm p < 1e-6 → confirmed"
    )
    seeds = [
        (f"RL-s{k} vs GC (Opt, Liss, FF), quadrotor", "reward", _test(f"RL-s{k}", "GC", *s))
        for k, s in enumerate([(0.4, 0.3, 0.5, 1e-6), (0.5, 0.4, 0.6, 1e-7), (0.3, 0.2, 0.4, 1e-4)])
    ]
    rows = {r["number"]: r for r in claims.claim_rows([best, _result("seeds", seeds)])}
    assert rows[5]["verdict"] == "confirmed"  # every seed beats the GC, as the shipped model
    assert len(rows[5]["tests"]) == 5 and "seeds: RL-s2 vs GC" in rows[5]["tests"][3]
    table = claims.claims_markdown([best, _result("seeds", list(seeds))])
    # one seed level with the GC: the claim holds for some seeds only, it is not a finding
    seeds[2] = (seeds[2][0], "reward", _test("RL-s2", "GC", 0.05, -0.05, 0.15, 0.3))
    rows = {r["number"]: r for r in claims.claim_rows([best, _result("seeds", seeds)])}
    assert rows[5]["verdict"] == "inconclusive"
    seeds[2] = (seeds[2][0], "reward", _test("RL-s2", "GC", -0.3, -0.4, -0.2, 1e-5))
    rows = {r["number"]: r for r in claims.claim_rows([best, _result("seeds", seeds)])}
    assert rows[5]["verdict"] == "refuted" and rows[5]["statistic"][3].endswith("refuted")
    # the aerial manipulator's check refuted while the seeds did not run: still refuted
    am = _test("RL-Opt-Liss-FF", "GC-Opt-Liss-FF", 0.8, 0.7, 0.9, 1e-9)
    best.tests[1] = (best.tests[1][0], "reward", am)
    rows = {r["number"]: r for r in claims.claim_rows([best])}
    assert rows[5]["verdict"] == "refuted" and rows[5]["statistic"][1] == "not run"
    assert rows[1]["verdict"] == "not run"  # the ablation did not run
    assert rows[6]["verdict"] == "not tested" and "figure" in rows[6]["tests"][0]
    assert table.count("\n") == 2 + len(claims.CLAIMS)
    assert "| 5 | Best of the best" in table and "**confirmed**" in table


def test_every_check_names_a_comparison_the_experiments_make():
    """A claim's check that names no comparison would stay 'not run' forever."""
    from quad_eval.experiments.registry import EXPERIMENTS

    whats = {(name, c.what) for name, e in EXPERIMENTS.items() for c in e.comparisons}
    for claim in claims.CLAIMS:
        for check in claim.checks:
            assert (check.experiment, check.what) in whats, (claim.number, check.what)
