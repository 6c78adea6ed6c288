"""training.scoring: the held-out conditions shipped files record, and the re-measuring tool
for gain files (training.evaluate_gains) on top of quad_eval.evaluation."""

import shutil

import pytest
import torch

from quad_eval.controllers import build_controller
from quad_eval.evaluation import Condition, evaluate
from quad_gc.gains import find_gains, load_gains
from training import evaluate_gains
from training.scoring import gains_records, recorded_condition


def test_the_recorded_condition_of_a_gain_file_is_its_held_out_episodes():
    md = load_gains("GC-Opt-Liss-FF-DR20", "quadrotor").metadata
    records = gains_records(md)
    assert sorted(records) == [("lissajous", "float32"), ("lissajous", "float64")]
    assert records[("lissajous", "float64")]["dtype"] == "float64"
    record = records[("lissajous", "float32")]
    cond = recorded_condition(record, "quadrotor", dtype="float64")
    assert (cond.task, cond.purpose, cond.seed, cond.episodes) == ("lissajous", "eval", 0, 1000)
    assert (cond.dynamics, cond.dr_level, cond.objective.delta_p) == ("simple", 0.2, 0.1)
    assert cond.dtype == "float64" and cond.tracked_point == "com"


def test_one_record_per_task_and_precision():
    md = load_gains("GC-Man", "aerial_manipulator").metadata  # eval repeats eval_lissajous
    assert sorted(gains_records(md)) == [
        ("hover", "float32"),
        ("hover", "float64"),
        ("lissajous", "float32"),
        ("lissajous", "float64"),
    ]
    md = {
        "eval": {"task": "hover"},
        "eval_float64_hover": {"task": "hover", "dtype": "float64"},
        "eval_commit": "abc",
    }
    assert sorted(gains_records(md)) == [("hover", "float32"), ("hover", "float64")]


def test_a_record_missing_a_field_is_one_clear_error():
    with pytest.raises(ValueError, match="held-out record lacks 'seed'"):
        recorded_condition(
            {
                "task": "hover",
                "dynamics": "simple",
                "dr": 0.0,
                "purpose": "eval",
                "episodes": 3,
                "delta_p": 0.1,
            },
            "quadrotor",
        )


def test_evaluate_gains_writes_what_evaluate_gives(tmp_path):
    """The tool's summaries (float32 into eval_<task>, float64 into eval_float64_<task>) are
    evaluate() on the file's condition; the gains are untouched."""
    path = tmp_path / "GC-Man.yaml"
    shutil.copy(find_gains("GC-Man", "quadrotor"), path)
    before = load_gains(str(path), "quadrotor")
    for dtype in ("float32", "float64"):
        got = evaluate_gains.evaluate_file(path, ["hover"], episodes=3, dtype=dtype)["hover"]
        cond = Condition("quadrotor", "hover", episodes=3, dtype=dtype)
        ref = evaluate(
            build_controller("gc", str(path), cond.vehicle_params, dtype=getattr(torch, dtype)),
            cond,
        ).summary()
        assert got["reward_mean"] == ref["reward_mean"] and got["dtype"] == dtype
    after = load_gains(str(path), "quadrotor")
    assert after.metadata["eval_hover"]["dtype"] == "float32"
    assert after.metadata["eval_float64_hover"]["dtype"] == "float64"
    assert after.metadata["eval_float64_hover"]["episodes"] == 3
    assert after.with_values(metadata={}) == before.with_values(metadata={})
    assert sorted(gains_records(after.metadata))[:2] == [("hover", "float32"), ("hover", "float64")]
