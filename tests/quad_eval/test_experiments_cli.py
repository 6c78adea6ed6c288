"""`experiments`: every experiment writes its table and figure; a missing model is an error
naming it and its command (exit 2), or, with --skip-missing, listed in the outputs."""

import csv
import hashlib
import json

import pytest

from quad_eval.experiments_cli import main

TINY = ["--episodes", "8", "--steps", "20", "--ball-evaluations", "2", "--no-progress"]


@pytest.fixture
def no_policies(monkeypatch, tmp_path):
    """No RL policy is shipped (an empty policy directory)."""
    import quad_rl.policy

    empty = tmp_path / "no-policies"
    empty.mkdir()
    monkeypatch.setattr(quad_rl.policy, "policy_search_dirs", lambda: [empty])


def test_missing_policy_is_an_error_naming_it_and_its_training_command(
    no_policies, tmp_path, capsys
):
    rc = main(["--experiment", "best", "--out", str(tmp_path / "out"), *TINY])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2
    assert len(err) == 2  # one line per missing model: the two RL-Opt-Liss-FF
    assert "missing model RL-Opt-Liss-FF" in err[0] and "quadrotor" in err[0]
    assert "python training/train_rl.py --config RL-Opt-Liss-FF_quadrotor" in err[0]
    assert "--config RL-Opt-Liss-FF_aerial_manipulator" in err[1]
    assert not (tmp_path / "out" / "best").exists()


def test_missing_gain_set_names_the_tuning_command(monkeypatch, tmp_path, capsys):
    import quad_gc.gains

    empty = tmp_path / "no-gains"
    empty.mkdir()
    monkeypatch.setattr(quad_gc.gains, "gains_dirs", lambda: [empty])
    assert main(["--experiment", "transient", "--out", str(tmp_path), *TINY]) == 2
    err = capsys.readouterr().err
    assert "missing model GC: aerial_manipulator gain set 'GC-Opt-Hover-None'" in err
    assert "training/tune_all.sh aerial_manipulator/GC-Opt-Hover-None" in err


def test_skip_missing_runs_the_rest_and_lists_the_missing(no_policies, tmp_path):
    out = tmp_path / "out"
    assert main(["--experiment", "best", "--out", str(out), "--skip-missing", *TINY]) == 0
    text = (out / "best" / "README.md").read_text()
    assert "train_rl.py --config RL-Opt-Liss-FF_quadrotor" in text
    assert "RL vs GC (Opt, Liss, FF), quadrotor: not run" in text
    rows = list(csv.DictReader(open(out / "best" / "table.csv")))
    assert {r["status"] for r in rows} == {"ok", "missing"}
    prov = json.loads((out / "best" / "provenance.json").read_text())
    gc = prov["models"]["quadrotor/GC-Opt-Liss-FF"]
    assert gc["sha256"] == hashlib.sha256(open(gc["file"], "rb").read()).hexdigest()
    assert prov["commit"] and len(prov["missing"]) == 2


def test_all_experiments_write_tables_figures_and_the_report(tmp_path):
    out = tmp_path / "results"
    assert main(["--experiment", "all", "--out", str(out), "--skip-missing", *TINY]) == 0
    figures = {
        "ablation": ["gap.png"],
        "ball": ["success_rate.png", "approach.png"],
        "best": [
            "errors_quadrotor-lissajous-simple-dr0.png",
            "errors_aerial_manipulator-lissajous-simple-dr0.png",
        ],
        "transient": ["errors_aerial_manipulator-hover-simple-dr0.png"],
        "dr": ["change.png"],
        "dynamics": ["change.png"],
        "lag": ["lag_tolerance.png"],
    }
    report = (out / "README.md").read_text()
    for name, figs in figures.items():
        d = out / name
        for f in ("table.md", "table.csv", "provenance.json", "README.md", *figs):
            assert (d / f).is_file() and (d / f).stat().st_size > 0, d / f
        for f in figs:
            assert f"({name}/{f})" in report
    rows = list(csv.DictReader(open(out / "ablation" / "table.csv")))
    ok = [r for r in rows if r["status"] == "ok"]
    assert all(int(r["episodes"]) == 8 for r in ok)
    # GC-Man-Liss-FF and GC-Man-Hover-FF are the one GC-Man set: identical rows per task
    man = [(r["condition"], r["reward_mean"]) for r in ok if r["file"] == "GC-Man"]
    assert len(man) == 4 and len(set(man)) == 2
    # every cell scored at both tolerances: 0.8 forgives more than the primary 0.1
    assert all(r["delta_p"] == "0.1" for r in ok)
    assert all(float(r["reward_mean_at_delta_p_0.8"]) >= float(r["reward_mean"]) for r in ok)
    assert "reward at δ_p 0.8 (authors' evaluation)" in (out / "ablation" / "table.md").read_text()
    # the authors' None rates: the same gain file, its own (different) rows
    for base in ("GC-Opt-Liss-None", "GC-Opt-Hover-None"):
        pair = [r for r in ok if r["model"] in (base, f"{base}-w0")]
        assert len(pair) == 4 and {r["file"] for r in pair} == {base}
        for cond in {r["condition"] for r in pair}:
            derived, zero = (
                next(r for r in pair if r["condition"] == cond and r["model"] == m)
                for m in (base, f"{base}-w0")
            )
            assert derived["reward_mean"] != zero["reward_mean"]
    ball = [r for r in csv.DictReader(open(out / "ball" / "table.csv")) if r["status"] == "ok"]
    assert {float(r["time_to_catch_s"]) for r in ball} == {0.79, 1.09, 1.53, 1.99}
    assert all(int(r["throws"]) == 10 for r in ball)
    assert "beats" in report or "no significant difference" in report
    # the claims table heads the report: a generated verdict for each of SPEC.md's nine claims
    claims = [line for line in report.splitlines() if line[:4] in {f"| {k} " for k in range(10)}]
    assert report.index("## The claims of the study") < report.index("Contents:")
    assert len(claims) == 9 and all("**" in line for line in claims)
    # the best-of-the-best section breaks the reward into its terms at both tolerances
    best = (out / "best" / "README.md").read_text()
    terms = [
        line
        for line in best.splitlines()
        if line.startswith(
            ("| GC-Opt-Liss-FF | quadrotor |", "| GC-Opt-Liss-FF | aerial_manipulator |")
        )
    ]
    assert {line.split(" | ")[2] for line in terms} == {"0.1", "0.8"} and len(terms) == 4
    # the lag sweep: every model at every tau_m, and a verdict per model
    lag = list(csv.DictReader(open(out / "lag" / "lag.csv")))
    assert len(lag) == 5 * 6 and {float(r["tau_m_ms"]) for r in lag} == {0, 2, 5, 10, 17, 30}
    section = (out / "lag" / "README.md").read_text()
    assert section.count(" breaks at τ_m = ") + section.count(" holds up to τ_m = ") == 5
