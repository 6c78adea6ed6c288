"""Generated result tables: they match the shipped files and show the numbers they hold."""

from pathlib import Path

from quad_gc.gains import GainSet
from training import results_tables

MAN = dict(kp_xy=16.0, kp_z=25.0, kv_xy=8.0, kv_z=10.0, kR_xy=400.0, kR_z=9.0, kw_xy=40.0, kw_z=6.0)


def _summary(reward):
    return {
        "episodes": 1000,
        "failures": 2,
        "reward_mean": reward,
        "reward_std": 1.25,
        "reward_median": reward + 0.5,
        "reward_iqr": [reward - 1, reward + 1],
        "pos_rmse_mean": 0.1234,
        "pos_rmse_std": 0.01,
        "pos_rmse_median": 0.12,
        "pos_rmse_iqr": [0.1, 0.14],
        "yaw_rmse_mean": 0.2,
        "yaw_rmse_std": 0.02,
        "yaw_rmse_median": 0.2,
        "yaw_rmse_iqr": [0.18, 0.22],
    }


def test_committed_gc_table_matches_the_shipped_gain_files():
    """docs/results/gc.md is exactly what the generator makes of the shipped files today."""
    assert results_tables.GC_TABLE.read_text() == results_tables.render_gc_table()


def test_rows_carry_the_files_numbers_and_one_row_per_task_of_a_task_free_set():
    tuned = GainSet(
        **MAN,
        name="GC-Opt-X",
        metadata={
            "task": "lissajous",
            "dynamics": "simple",
            "dr": 0.2,
            "trials_completed": 250,
            "episodes": 256,
            "objective": 13.4567,
            "val_reward": 13.2109,
            "tuning_wall_time_s": 180.0,
            "commit": "0123456789abcdef",
            "eval": _summary(13.3333),
        },
    )
    man = GainSet(
        **MAN,
        name="GC-Man",
        metadata={
            "dynamics": "simple",
            "dr": 0.0,
            "eval": _summary(12.0),
            "eval_lissajous": _summary(12.0),
            "eval_hover": _summary(11.0),
        },
    )
    text = results_tables.render_gc_table([tuned, man])
    row = next(line for line in text.splitlines() if "GC-Opt-X" in line)
    for piece in (
        "lissajous, simple, DR 20 %",
        "250 × 256",
        "13.457 / 13.211",
        "13.333 ± 1.250",
        "13.833 [12.333, 14.333]",
        "0.123 ± 0.010",
        "| 2 |",
        "| 3.0 |",
        "0123456789",
    ):
        assert piece in row, piece
    man_rows = [line for line in text.splitlines() if "| GC-Man |" in line]
    assert len(man_rows) == 2 and "hand-tuned" in man_rows[0]
    assert "12.000 ± 1.250" in man_rows[0] and "11.000 ± 1.250" in man_rows[1]


def test_committed_rl_table_matches_the_shipped_policy_files():
    assert results_tables.RL_TABLE.read_text() == results_tables.render_rl_table()


def test_gc_counterpart_drops_only_the_observed_point():
    assert (
        results_tables.gc_counterpart("RL-Opt-Hover-None-EE_aerial_manipulator")
        == "GC-Opt-Hover-None"
    )
    assert results_tables.gc_counterpart("RL-Opt-Liss-FF-DR20_quadrotor") == "GC-Opt-Liss-FF-DR20"
    assert (
        results_tables.gc_counterpart("RL-Opt-Liss-FF-Realistic_quadrotor")
        == "GC-Opt-Liss-FF-Realistic"
    )
    assert results_tables.gc_counterpart("RL-Opt-Liss-FF-s2") == "GC-Opt-Liss-FF"  # a seed's copy


def test_rl_rows_carry_training_selection_held_out_and_the_gap_to_gc():
    from types import SimpleNamespace

    policy = SimpleNamespace(
        metadata={
            "name": "RL-Opt-Liss-FF_quadrotor",
            "vehicle": {"name": "quadrotor"},
            "task": "lissajous",
            "dynamics": "simple",
            "dr_level": 0.0,
            "commit": "feedbeef12345",
            "training": {"env_steps": 30_000_000, "train_time_s": 900.0},
            "selection": {"train_time_s": 840.0, "val_reward_mean": 13.4321},
            "eval": _summary(13.5),
        }
    )
    gc = GainSet(**MAN, name="GC-Opt-Liss-FF", metadata={"eval": _summary(13.25)})
    text = results_tables.render_rl_table([policy], [gc])
    row = next(line for line in text.splitlines() if "| RL-Opt-Liss-FF |" in line)
    for piece in (
        "15.0 min, 30.0 M, 33.3 k/s",
        "14.0 min: 13.432",
        "13.500 ± 1.250",
        "GC-Opt-Liss-FF: 13.250 (2 failures)",
        "| +0.250 |",
        "feedbeef12",
    ):
        assert piece in row, piece
    # a training seed's copy (campaign keep_as) is named by its file, beside the same GC set
    seed = SimpleNamespace(metadata=policy.metadata, path=Path("quadrotor/RL-Opt-Liss-FF-s2.pt"))
    row = next(
        line
        for line in results_tables.render_rl_table([seed], [gc]).splitlines()
        if "| RL-Opt-Liss-FF-s2 |" in line
    )
    assert "GC-Opt-Liss-FF: 13.250 (2 failures)" in row and "| +0.250 |" in row
