"""The variant-sweep runner behind bench/rl_sweep.py and bench/rl_seeds.py: a table row trains
once (train_rl in its own process), is summarised within its budget from its run directory,
is read back instead of retrained, and an interrupted run resumes from its newest checkpoint."""

import subprocess

from training import runs
from training.variant_sweep import Sweep, run_all, variants

TINY = ["--num-envs", "16", "--num-steps-per-env", "8", "--hidden-dims", "16"]


def test_a_row_trains_once_and_is_summarised_within_its_budget(tmp_path, monkeypatch):
    table = variants({"T": ("tiny recipe", TINY), "U": ("not run", ["--gamma", "0.995"])})
    sweep = Sweep(
        "RL-Opt-Hover-None_quadrotor",
        tmp_path,
        budget_min=0.02,
        val_episodes=2,
        val_every_min=0.01,
        threads=1,
    )
    earlier = [{"variant": "U", "seed": 0, "best_val": 1.0}]
    reports = []
    rows = run_all(sweep, table, ["T"], [3], earlier, on_rows=reports.append)
    assert [(r["variant"], r["seed"]) for r in rows] == [("T", 3), ("U", 0)]
    assert reports == [rows]
    row, run_dir = rows[0], tmp_path / "T-s3"
    assert (run_dir / "policy.pt").is_file() and (tmp_path / "T-s3.log").is_file()
    vals = runs.read_jsonl(run_dir / "val.jsonl")
    progress = runs.read_jsonl(run_dir / "progress.jsonl")
    assert row["validations"] == [v for v in vals if v["train_time_s"] <= 0.02 * 60 + 30]
    assert row["best_val"] == max(v["val_reward_mean"] for v in row["validations"])
    assert row["env_steps"] == progress[-1]["env_steps"] == 128 * len(progress)
    assert row["val_episodes"] == 2 and row["wall_time_s"] > 0
    assert (
        "--seed 3 --num-envs 16" in row["commands"][0] and "--eval-episodes 0" in row["commands"][0]
    )
    # trained: read back, not retrained
    monkeypatch.setattr(
        subprocess, "run", lambda *a, **k: (_ for _ in ()).throw(AssertionError("retrained"))
    )
    again = run_all(sweep, table, ["T"], [3], rows)
    assert again[0]["wall_time_s"] is None and again[0]["best_val"] == row["best_val"]


def test_an_interrupted_run_resumes_from_its_newest_checkpoint(tmp_path, monkeypatch):
    sweep = Sweep("RL-Opt-Liss-FF_quadrotor", tmp_path, budget_min=30, val_episodes=1000)
    variant = variants({"L": ("std ceiling", ["--final-max-std", "0.2"])})["L"]
    run_dir = sweep.run_dir(variant, 1)
    run_dir.mkdir(parents=True)
    for it in (5, 40, 12):
        (run_dir / f"model_{it}.pt").write_bytes(b"")
    calls = []
    monkeypatch.setattr(subprocess, "run", lambda argv, **kw: calls.append(argv))
    assert sweep.train(variant, 1) is not None
    argv = calls[0][2:]
    assert calls[0][1].endswith("training/train_rl.py")
    assert argv[:8] == [
        "--config",
        "RL-Opt-Liss-FF_quadrotor",
        "--schedule",
        "cpu",
        "--seed",
        "1",
        "--final-max-std",
        "0.2",
    ]
    assert argv[argv.index("--time-budget-min") + 1] == "30"
    assert argv[-2:] == ["--resume", str(run_dir / "model_40.pt")]
