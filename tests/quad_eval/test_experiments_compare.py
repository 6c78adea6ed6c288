"""`experiments --controllers`: any controllers (a factory with its parameter file, shipped
gain sets and policies) on the same 'eval' episodes, with the paired statistics of the first
against each of the others."""

import csv

import pytest

from quad_eval import experiments_cli
from quad_sim.controller_factory import write_params_file

SPEC = "examples.cascaded_pid:make_controller"


def test_a_factory_with_its_parameter_file_against_a_gain_set(tmp_path):
    params = tmp_path / "PID-Test.yaml"
    write_params_file(params, SPEC, {"kp_xy": 5.0}, {})
    out = tmp_path / "out"
    code = experiments_cli.main(
        [
            "--controllers",
            f"factory:{params},gc:GC-Opt-Liss-FF,factory:{SPEC}",
            "--episodes",
            "6",
            "--steps",
            "40",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert code == 0
    with open(out / "compare" / "table.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["model"] for r in rows] == ["PID-Test", "GC-Opt-Liss-FF", "make_controller"]
    with open(out / "compare" / "stats.csv") as f:
        tests = list(csv.DictReader(f))
    assert len(tests) == 2 * 3  # first vs each other, reward and both RMSEs
    readme = (out / "compare" / "README.md").read_text()
    assert "PID-Test vs GC-Opt-Liss-FF" in readme and "PID-Test vs make_controller" in readme
    assert str(params.resolve()) in (out / "compare" / "provenance.json").read_text()


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--controllers", "gc:GC-Opt-Liss-FF"], "at least two controllers"),
        (["--controllers", "gc,rl:RL-Opt-Liss-FF"], "'gc' needs its NAME"),
        (["--controllers", f"factory:{SPEC},gc:X", "--experiment", "best"], "one of them"),
        ([], "one of them"),
        (
            ["--controllers", f"factory:{SPEC},gc:GC-Opt-Liss-FF", "--task", "ball"],
            "--task must be lissajous or hover",
        ),
    ],
)
def test_bad_controller_lists_are_one_line(tmp_path, capsys, argv, needle):
    code = experiments_cli.main(argv + ["--out", str(tmp_path / "o"), "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and needle in err and len(err.splitlines()) == 1
