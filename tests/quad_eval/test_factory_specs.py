"""`--controllers factory:...` with a parameter file: parsing, labels, the node parameters,
the offline build (quad_eval.controllers) and the one-line errors of benchmark and evaluate
before anything starts. No ROS node is started here."""

from pathlib import Path

import pytest
import torch

from quad_eval.benchmark import BenchmarkError
from quad_eval.benchmark import cli as benchmark_cli
from quad_eval.benchmark.specs import parse_controllers
from quad_eval.controllers import build_controller
from quad_sim.controller_factory import write_params_file
from quad_sim.vehicles import QUADROTOR

SPEC = "examples.cascaded_pid:make_controller"


@pytest.fixture
def params_file(tmp_path) -> Path:
    path = tmp_path / "PID-Opt-Liss-FF.yaml"
    write_params_file(path, SPEC, {"kp_xy": 3.0, "kd_xy": 2.5}, {"note": "test"})
    return path


def test_the_three_factory_forms(params_file):
    specs = parse_controllers(
        f"factory:{SPEC},factory:{SPEC}={params_file},factory:{params_file},gc",
        "GC-Opt-Liss-FF",
        "RL-Opt-Liss-FF",
    )
    assert [s.label for s in specs] == [
        "make_controller",
        "PID-Opt-Liss-FF",
        "PID-Opt-Liss-FF#2",
        "GC-Opt-Liss-FF",
    ]
    assert [s.node for s in specs[:3]] == ["controller_node"] * 3
    assert specs[0].params() == {"factory": SPEC, "params_file": ""}
    assert specs[1].params() == {"factory": SPEC, "params_file": str(params_file.resolve())}
    assert specs[2].params() == {"factory": "", "params_file": str(params_file.resolve())}
    assert specs[3].params() == {"gains": "GC-Opt-Liss-FF"}


def test_the_file_params_reach_the_offline_controller(params_file):
    ctl = build_controller("factory", f"{SPEC}={params_file}", QUADROTOR, dtype=torch.float64)
    assert ctl.gains["kp_xy"] == 3.0 and ctl.gains["kd_xy"] == 2.5
    assert ctl.gains["kp_z"] == 8.0  # the factory's default
    assert ctl.kp.dtype == torch.float64
    ctl = build_controller("factory", str(params_file), QUADROTOR, kp_xy=1.0)
    assert ctl.gains["kp_xy"] == 1.0 and ctl.gains["kd_xy"] == 2.5  # options override the file


@pytest.mark.parametrize("item", ["factory:nocolon", "factory:", f"factory:{SPEC}="])
def test_malformed_factory_items(item):
    with pytest.raises(BenchmarkError, match="factory"):
        parse_controllers(item, "g", "p")


def _write(tmp_path, text) -> Path:
    path = tmp_path / "p.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "make, needle",
    [
        (lambda d: f"factory:{SPEC}={d / 'missing.yaml'}", "missing.yaml' does not exist"),
        (
            lambda d: f"factory:{_write(d, f'factory: {SPEC}' + chr(10) + 'params: {kq: 1}')}",
            "does not accept parameter 'kq'",
        ),
        (
            lambda d: f"factory:{_write(d, f'factory: {SPEC}' + chr(10) + 'params: {kp_xy: -1}')}",
            "gain 'kp_xy' must be a finite number >= 0",
        ),
        (
            lambda d: f"factory:pd_controller:make={_write(d, f'factory: {SPEC}')}",
            f"is for factory '{SPEC}', not 'pd_controller:make'",
        ),
        (lambda d: "factory:no_such_module_q:make", "no module named 'no_such_module_q'"),
    ],
)
def test_benchmark_refuses_a_bad_factory_in_one_line(tmp_path, capsys, make, needle):
    code = benchmark_cli.main(
        ["--controllers", make(tmp_path), "--runs-dir", str(tmp_path / "runs"), "--name", "r"]
    )
    err = capsys.readouterr().err.strip()
    assert code == 1
    assert len(err.splitlines()) == 1 and needle in err and err.startswith("benchmark: ERROR")
    assert not (tmp_path / "runs").exists()


def test_evaluate_runs_a_factory_with_its_parameter_file(tmp_path, params_file, capsys):
    import json

    from quad_eval import evaluate_cli

    code = evaluate_cli.main(
        [
            "--controller",
            f"factory:{params_file}",
            "--episodes",
            "4",
            "--steps",
            "50",
            "--out",
            str(tmp_path / "eval"),
            "--no-progress",
        ]
    )
    assert code == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["episodes"] == 4 and summary["failures"] == 0
    assert 0 < summary["reward_mean"] <= 15
    bad = evaluate_cli.main(
        [
            "--controller",
            f"factory:{SPEC}=nope.yaml",
            "--out",
            str(tmp_path / "e2"),
            "--episodes",
            "1",
            "--steps",
            "1",
            "--no-progress",
        ]
    )
    assert bad == 2 and "nope.yaml' does not exist" in capsys.readouterr().err
