"""bench/rl_curves.py: a shipped policy's 'val' curve comes from its campaign folder when that
holds the shipped checkpoint, and its flatness is the campaign rule's gain in env-steps."""

import importlib.util
import json
from pathlib import Path
from types import SimpleNamespace

import pytest

from training.rl_configs import get_config

_PATH = Path(__file__).resolve().parents[2] / "bench" / "rl_curves.py"
_spec = importlib.util.spec_from_file_location("rl_curves", _PATH)
curves = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(curves)

CFG = get_config("RL-Opt-Liss-FF_quadrotor", "cpu")


def _rows(rewards, every=5_000_000, episodes=1000):
    return [
        {
            "env_steps": every * (k + 1),
            "train_time_s": 120.0 * (k + 1),
            "val_reward_mean": r,
            "val_failures": 0,
            "val_episodes": episodes,
        }
        for k, r in enumerate(rewards)
    ]


def test_the_gain_is_the_best_over_the_last_third_of_the_env_steps():
    # 6 validations to 120 M: best up to 80 M is 13.0, best up to 120 M is 13.04
    rewards = [12.0, 12.5, 13.0, 12.9, 13.04, 12.8]
    c = curves.summarize_curve("m", CFG, _rows(rewards, every=20_000_000), "x")
    assert c["last_third_gain"] == pytest.approx(0.04)
    assert c["flattened"]  # < the rule's 0.05, past its 100 M minimum
    assert c["best"]["env_steps"] == 100_000_000 and c["last"]["reward_mean"] == 12.8
    assert c["env_steps_per_s"] == pytest.approx(120e6 / 720.0)
    rising = [12.0, 12.5, 13.0, 12.9, 13.2, 12.8]
    c = curves.summarize_curve("m", CFG, _rows(rising, every=20_000_000), "x")
    assert c["last_third_gain"] == pytest.approx(0.2) and not c["flattened"]
    # the same curve at 30 M env-steps is short of the rule's minimum: not flat
    c = curves.summarize_curve("m", CFG, _rows(rewards), "x")
    assert c["last_third_gain"] == pytest.approx(0.04) and not c["flattened"]


def test_the_campaign_folder_is_the_first_source_that_holds_the_shipped_checkpoint(
    tmp_path, monkeypatch
):
    monkeypatch.setattr(curves, "CAMPAIGN_DIR", tmp_path / "campaign")
    run = tmp_path / "campaign" / "RL-Opt-Liss-FF_quadrotor-s2"
    run.mkdir(parents=True)
    rows = _rows([12.0, 13.0, 13.5])
    (run / "val.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    md = {
        "name": "RL-Opt-Liss-FF_quadrotor",
        "seed": 2,
        "config": CFG.to_dict(),
        "selection": {"env_steps": 15_000_000, "val_reward_mean": 13.5},
    }
    policy = SimpleNamespace(metadata=md, path=tmp_path / "RL-Opt-Liss-FF-s2.pt")
    # a train_all_rl.sh run dir of the same run, one validation short, ranks second
    runs = tmp_path / "runs" / "RL-Opt-Liss-FF_quadrotor-cpu-s2"
    runs.mkdir(parents=True)
    (runs / "val.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows[1:]))
    c = curves.shipped_curve(policy, tmp_path / "runs", {})
    assert c["source"].endswith("campaign/RL-Opt-Liss-FF_quadrotor-s2/val.jsonl")
    assert [p["reward_mean"] for p in c["points"]] == [12.0, 13.0, 13.5]
    assert curves.curve_label(policy) == "RL-Opt-Liss-FF-s2 (quadrotor)"
    (run / "val.jsonl").unlink()
    assert curves.shipped_curve(policy, tmp_path / "runs", {})["source"].endswith(
        "RL-Opt-Liss-FF_quadrotor-cpu-s2/val.jsonl"
    )
    # a folder of another run (its curve misses the shipped checkpoint) is not the source
    md["selection"] = {"env_steps": 15_000_000, "val_reward_mean": 13.6}
    assert curves.shipped_curve(policy, tmp_path / "runs", {}) is None
    # an earlier rl_curves.json curve that holds it is carried over and re-summarised
    old = curves.summarize_curve("m", CFG, _rows([12.0, 13.6]), "y")
    old["points"][-1]["env_steps"] = 15_000_000
    old.pop("cfg")
    c = curves.shipped_curve(policy, tmp_path / "runs", {"RL-Opt-Liss-FF-s2 (quadrotor)": old})
    assert c["carried_over"] and c["source"] == "y" and c["last_third_gain"] > 0


def test_a_seed_copy_of_the_shipped_file_shares_its_panel():
    rows = _rows([12.0, 13.0, 13.5])
    source = "campaign/RL-Opt-Liss-FF_quadrotor-s1/val.jsonl"
    one = curves.summarize_curve("RL-Opt-Liss-FF_quadrotor", CFG, rows, source)
    other = curves.summarize_curve("RL-Opt-Liss-FF_quadrotor", CFG, rows[:2], source)
    merged = curves.merge_copies(
        [
            {**one, "label": "RL-Opt-Liss-FF-s1 (quadrotor)"},
            {**one, "label": "RL-Opt-Liss-FF (quadrotor)"},
            {**other, "label": "RL-Opt-Liss-FF-s0 (quadrotor)"},  # same folder, other points
        ]
    )
    assert [c["label"] for c in merged] == [
        "RL-Opt-Liss-FF = RL-Opt-Liss-FF-s1 (quadrotor)",
        "RL-Opt-Liss-FF-s0 (quadrotor)",
    ]
    assert merged[0]["labels"] == ["RL-Opt-Liss-FF-s1 (quadrotor)", "RL-Opt-Liss-FF (quadrotor)"]
