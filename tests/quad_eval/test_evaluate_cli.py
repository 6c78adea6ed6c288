"""`ros2 run quad_eval evaluate` end to end on a few episodes."""

import csv
import json

import pytest

from quad_eval import evaluate_cli
from quad_eval.controllers import build_controller
from quad_sim.vehicles import QUADROTOR

SUMMARY_KEYS = {"episodes", "reward_mean", "reward_std", "pos_rmse_mean", "pos_rmse_std",
                "yaw_rmse_mean", "yaw_rmse_std", "failures"}


def test_evaluate_writes_metrics_summary_and_figure(tmp_path, capsys):
    out = tmp_path / "run"
    rc = evaluate_cli.main(["--controller", "gc", "--gains", "GC-Man", "--task", "hover",
                            "--vehicle", "aerial_manipulator", "--dynamics", "realistic",
                            "--dr", "0.2", "--episodes", "3", "--seed", "7", "--out", str(out),
                            "--steps", "60", "--no-progress"])
    assert rc == 0
    rows = list(csv.DictReader(open(out / "metrics.csv")))
    assert [r["episode"] for r in rows] == ["0", "1", "2"]
    assert set(rows[0]) == {"episode", "reward", "pos_rmse", "yaw_rmse", "failed"}
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == SUMMARY_KEYS and summary["episodes"] == 3
    run = json.loads((out / "run.json").read_text())
    assert run["purpose"] == "eval" and run["dynamics"] == "realistic" and run["seed"] == 7
    assert "--dr 0.2" in run["command"]
    png = (out / "errors.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(printed) == SUMMARY_KEYS


def test_gains_file_and_shipped_name_give_the_same_result(tmp_path):
    from quad_gc.gains import find_gains
    path = find_gains("GC-Man", "quadrotor")
    res = []
    for i, src in enumerate(("GC-Man", str(path))):
        evaluate_cli.main(["--controller", "gc", "--gains", src, "--episodes", "2", "--steps", "20",
                           "--out", str(tmp_path / str(i)), "--no-progress"])
        res.append(json.loads((tmp_path / str(i) / "summary.json").read_text())["reward_mean"])
    assert res[0] == res[1]


def test_cli_errors_are_clear(tmp_path):
    with pytest.raises(SystemExit):
        evaluate_cli.main(["--controller", "gc", "--out", str(tmp_path)])     # no --gains
    with pytest.raises(ValueError, match="key 'vehicle' is 'quadrotor'"):
        evaluate_cli.main(["--controller", "gc", "--gains",
                           str(__import__("quad_gc.gains").gains.find_gains("GC-Man", "quadrotor")),
                           "--vehicle", "aerial_manipulator", "--episodes", "1", "--steps", "2",
                           "--out", str(tmp_path), "--no-progress"])
    with pytest.raises(ValueError, match="unknown controller kind"):
        build_controller("lqr", "x", QUADROTOR)
