"""The seed experiment: RL-Opt-Liss-FF of each training seed against GC-Opt-Liss-FF on the same
'eval' episodes; a missing seed names the campaign command that trains it."""

import csv
import shutil

import pytest

from quad_eval.experiments.registry import EXPERIMENTS, SEEDS
from quad_eval.experiments_cli import main

TINY = ["--episodes", "8", "--steps", "40", "--no-progress"]


@pytest.fixture
def seed_copies(monkeypatch, tmp_path):
    """Every seed 'trained': a policy directory holding the shipped quadrotor RL-Opt-Liss-FF
    under each seed's name, searched before the shipped policies (whose own seed files, once
    the campaign ships them, it shadows)."""
    import quad_rl.policy

    shipped = quad_rl.policy.resolve_policy_path("RL-Opt-Liss-FF", "quadrotor")
    extra = tmp_path / "policies"
    (extra / "quadrotor").mkdir(parents=True)
    for k in SEEDS:
        shutil.copy(shipped, extra / "quadrotor" / f"RL-Opt-Liss-FF-s{k}.pt")
    dirs = quad_rl.policy.policy_search_dirs()
    monkeypatch.setattr(quad_rl.policy, "policy_search_dirs", lambda: [extra, *dirs])


def test_the_experiment_pairs_each_seed_with_the_same_gc_set():
    exp = EXPERIMENTS["seeds"]
    assert [m.name for m in exp.models] == [
        "RL-Opt-Liss-FF-s0",
        "RL-Opt-Liss-FF-s1",
        "RL-Opt-Liss-FF-s2",
        "GC-Opt-Liss-FF",
    ]
    assert {c.b[0].name for c in exp.comparisons} == {"GC-Opt-Liss-FF"}
    assert {c[1].name for c in exp.cells} == {"quadrotor · lissajous · simple · DR 0 %"}


def test_a_missing_seed_names_its_campaign_run(tmp_path, capsys, monkeypatch):
    import quad_rl.policy

    empty = tmp_path / "no-policies"
    empty.mkdir()
    monkeypatch.setattr(quad_rl.policy, "policy_search_dirs", lambda: [empty])
    assert main(["--experiment", "seeds", "--out", str(tmp_path), *TINY]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == len(SEEDS)  # one line per missing seed; the GC set is shipped
    for k, line in zip(SEEDS, err, strict=True):
        assert f"missing model RL-s{k}: quadrotor policy 'RL-Opt-Liss-FF-s{k}'" in line
        assert (
            f"nice -n 19 python -m training.campaign --only RL-Opt-Liss-FF_quadrotor-s{k}" in line
        )
    assert not (tmp_path / "seeds").exists()


def test_each_seed_gets_its_paired_test_and_the_forest_plot(seed_copies, tmp_path):
    out = tmp_path / "out"
    assert main(["--experiment", "seeds", "--out", str(out), *TINY]) == 0
    d = out / "seeds"
    assert (d / "advantage.png").stat().st_size > 10_000
    rows = [r for r in csv.DictReader(open(d / "stats.csv")) if r["measure"] == "reward"]
    assert [r["a"] for r in rows] == ["RL-s0", "RL-s1", "RL-s2"]
    # the three copies are one network flown on the same episodes: one paired difference,
    # and it is the shipped model's against the GC in the best-of-the-best experiment
    assert len({r["mean_advantage_a"] for r in rows}) == 1
    assert main(["--experiment", "best", "--out", str(out), *TINY]) == 0
    best = next(
        r
        for r in csv.DictReader(open(out / "best" / "stats.csv"))
        if r["comparison"] == "RL vs GC (Opt, Liss, FF), quadrotor" and r["measure"] == "reward"
    )
    assert float(rows[0]["mean_advantage_a"]) == pytest.approx(
        float(best["mean_advantage_a"]), abs=1e-9
    )
    assert float(rows[0]["ci95_low"]) <= float(rows[0]["mean_advantage_a"])
    assert float(rows[0]["mean_advantage_a"]) <= float(rows[0]["ci95_high"])
    assert "RL-s1 vs GC (Opt, Liss, FF), quadrotor" in (d / "README.md").read_text()
