"""`ros2 run quad_eval evaluate` end to end on a few episodes."""

import csv
import json

import pytest
import torch

from quad_eval import evaluate_cli
from quad_eval.controllers import build_controller
from quad_eval.metrics_csv import COLUMNS
from quad_sim.vehicles import QUADROTOR

SUMMARY_KEYS = set(evaluate_cli.SUMMARY_KEYS)


def test_evaluate_writes_metrics_summary_and_figure(tmp_path, capsys):
    out = tmp_path / "run"
    rc = evaluate_cli.main(
        [
            "--controller",
            "gc",
            "--gains",
            "GC-Man",
            "--task",
            "hover",
            "--vehicle",
            "aerial_manipulator",
            "--dynamics",
            "realistic",
            "--dr",
            "0.2",
            "--episodes",
            "3",
            "--seed",
            "7",
            "--out",
            str(out),
            "--steps",
            "60",
            "--no-progress",
        ]
    )
    assert rc == 0
    rows = list(csv.DictReader(open(out / "metrics.csv")))
    assert [r["index"] for r in rows] == ["0", "1", "2"]
    assert list(rows[0]) == list(COLUMNS)
    assert {
        (r["run"], r["label"], r["task"], r["seed"], r["purpose"], r["dynamics"], r["dr_level"])
        for r in rows
    } == {("run", "GC-Man", "hover", "7", "eval", "realistic", "0.2")}
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == SUMMARY_KEYS and summary["episodes"] == 3
    run = json.loads((out / "run.json").read_text())
    assert run["purpose"] == "eval" and run["dynamics"] == "realistic" and run["seed"] == 7
    assert run["dr_level"] == 0.2 and run["point"] == "ee"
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
        evaluate_cli.main(
            [
                "--controller",
                "gc",
                "--gains",
                src,
                "--episodes",
                "2",
                "--steps",
                "20",
                "--out",
                str(tmp_path / str(i)),
                "--no-progress",
            ]
        )
        res.append(json.loads((tmp_path / str(i) / "summary.json").read_text())["reward_mean"])
    assert res[0] == res[1]


def test_point_com_scores_the_manipulators_centre_of_mass(tmp_path):
    """--point com on the manipulator equals evaluate() on that Condition, and differs from
    the default (the end-effector)."""
    from quad_eval.evaluation import Condition, evaluate

    rewards = {}
    for point in ("com", None):
        out = tmp_path / str(point)
        evaluate_cli.main(
            [
                "--controller",
                "gc",
                "--gains",
                "GC-Man",
                "--vehicle",
                "aerial_manipulator",
                "--episodes",
                "2",
                "--steps",
                "20",
                "--dr-level",
                "0.2",
                "--out",
                str(out),
                "--no-progress",
            ]
            + (["--point", point] if point else [])
        )
        rewards[point] = json.loads((out / "summary.json").read_text())["reward_mean"]
    cond = Condition(
        "aerial_manipulator", "lissajous", dr_level=0.2, episodes=2, steps=20, point="com"
    )
    ref = evaluate(build_controller("gc", "GC-Man", cond.vehicle_params), cond).summary()
    assert rewards["com"] == pytest.approx(ref["reward_mean"], rel=1e-12)
    assert abs(rewards["com"] - rewards[None]) > 1e-3


def test_cli_errors_are_clear(tmp_path, capsys):
    with pytest.raises(SystemExit):
        evaluate_cli.main(["--controller", "gc", "--out", str(tmp_path)])  # no --gains
    assert (
        evaluate_cli.main(
            [
                "--controller",
                "gc",
                "--gains",
                str(__import__("quad_gc.gains").gains.find_gains("GC-Man", "quadrotor")),
                "--vehicle",
                "aerial_manipulator",
                "--episodes",
                "1",
                "--steps",
                "2",
                "--out",
                str(tmp_path),
                "--no-progress",
            ]
        )
        == 2
    )
    assert "made for vehicle 'quadrotor', not 'aerial_manipulator'" in capsys.readouterr().err
    with pytest.raises(ValueError, match="unknown controller kind"):
        build_controller("lqr", "x", QUADROTOR)


# ----------------------------------------------------------------------------- issue 11
@pytest.mark.parametrize(
    "extra, needle",
    [
        (["--seed", str(10**20)], "--seed"),
        (["--seed", "-1"], "--seed"),
        (["--episodes", "1000000000000"], "--episodes"),
        (["--steps", "0"], "--steps"),
        (["--dr", "5"], "--dr"),
        (["--device", "banana"], "--device"),
    ],
)
def test_out_of_range_options_are_one_line(tmp_path, capsys, extra, needle):
    with pytest.raises(SystemExit) as exc:
        evaluate_cli.main(
            ["--controller", "gc", "--gains", "GC-Man", "--out", str(tmp_path), *extra]
        )
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert needle in err[-1] and "Traceback" not in "".join(err)


def test_output_path_errors_are_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for out, needle in ((blocker, "is not a folder"), (blocker / "sub", "cannot write there")):
        code = evaluate_cli.main(
            [
                "--controller",
                "gc",
                "--gains",
                "GC-Man",
                "--episodes",
                "1",
                "--steps",
                "2",
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        err = capsys.readouterr().err.strip()
        assert code == 2 and len(err.splitlines()) == 1 and needle in err, err


def _policy_variant(tmp_path, name, edit):
    from quad_rl.policy import resolve_policy_path

    blob = torch.load(resolve_policy_path("RL-Opt-Liss-FF", "quadrotor"), weights_only=True)
    edit(blob)
    path = tmp_path / f"{name}.pt"
    torch.save(blob, path)
    return path


def test_bad_policy_files_are_one_line(tmp_path, capsys):
    from quad_rl.policy import resolve_policy_path

    good = resolve_policy_path("RL-Opt-Liss-FF", "quadrotor").read_bytes()
    (tmp_path / "truncated.pt").write_bytes(good[: len(good) // 2])
    (tmp_path / "random.pt").write_bytes(bytes(range(256)) * 8)

    def three_actions(b):
        b["network"]["num_actions"] = 3
        last = max(k for k in b["state_dict"] if k.startswith("mlp.") and k.endswith("weight"))
        b["state_dict"][last] = b["state_dict"][last][:3]
        b["state_dict"][last.replace("weight", "bias")] = b["state_dict"][
            last.replace("weight", "bias")
        ][:3]

    def wrong_shape(b):
        b["state_dict"]["mlp.0.weight"] = b["state_dict"]["mlp.0.weight"][:, :5]

    def nan_weights(b):
        b["state_dict"]["mlp.0.weight"][0, 0] = float("nan")

    cases = {
        tmp_path / "truncated.pt": "not a readable policy file",
        tmp_path / "random.pt": "not a readable policy file",
        _policy_variant(tmp_path, "three", three_actions): "has 3 actions",
        _policy_variant(tmp_path, "shape", wrong_shape): "do not fit the network",
        _policy_variant(tmp_path, "nan", nan_weights): "non-finite values in the weights",
    }
    for path, needle in cases.items():
        code = evaluate_cli.main(
            [
                "--controller",
                "rl",
                "--policy",
                str(path),
                "--episodes",
                "1",
                "--steps",
                "2",
                "--out",
                str(tmp_path / "o"),
                "--no-progress",
            ]
        )
        err = capsys.readouterr().err.strip()
        assert code == 2 and len(err.splitlines()) == 1 and needle in err, (path, err)
        assert str(path) in err


def test_an_undefined_rmse_is_written_as_null_strict_json():
    """Every episode failed: the RMSE statistics are undefined; summary.json says null, not
    NaN (which is not JSON)."""
    summary = {
        "reward_mean": -100.0,
        "pos_rmse_mean": float("nan"),
        "pos_rmse_iqr": [float("nan"), float("nan")],
    }
    text = json.dumps(evaluate_cli.strict_json(summary), allow_nan=False)
    assert json.loads(text) == {
        "reward_mean": -100.0,
        "pos_rmse_mean": None,
        "pos_rmse_iqr": [None, None],
    }
