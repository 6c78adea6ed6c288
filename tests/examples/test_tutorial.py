"""docs/your_controller.md cannot rot: its commands (each ```bash block after a
`<!-- ci: STEP -->` marker) are read from the page and run in order, in a scratch folder,
with a tiny budget (a few trials, episodes and steps) in place of the page's, and what each
writes is checked."""

import csv
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from ros_helpers import ROOT, child_env, new_domain

DOC = ROOT / "docs" / "your_controller.md"
STEPS = ["evaluate", "tune", "benchmark", "animate", "statistics"]
PROGRAMS = {
    ("ros2", "run", "quad_eval", "evaluate"): "quad_eval.evaluate_cli",
    ("ros2", "run", "quad_eval", "benchmark"): "quad_eval.benchmark.cli",
    ("ros2", "run", "quad_eval", "analyze"): "quad_eval.analyze_cli",
    ("ros2", "run", "quad_eval", "experiments"): "quad_eval.experiments_cli",
    ("python", "-m", "training.tune"): "training.tune",
}
TINY = {
    "quad_eval.evaluate_cli": {"--episodes": "4", "--steps": "50", "--no-progress": None},
    "training.tune": {
        "--trials": "3",
        "--episodes": "8",
        "--batch": "3",
        "--steps": "50",
        "--val-top-k": "2",
        "--val-episodes": "8",
        "--eval-episodes": "8",
        "--no-progress": None,
    },
    "quad_eval.benchmark.cli": {"--episodes": "1", "--steps": "50", "--quiet": None},
    "quad_eval.analyze_cli": {"--size": "320x180"},
    "quad_eval.experiments_cli": {"--episodes": "8", "--steps": "50", "--no-progress": None},
}
"""Per program: the options replaced (or added) to make the run tiny."""
FULL_BUDGET = {
    "training.tune": {"--trials": "250", "--episodes": "256"},
    "quad_eval.experiments_cli": {"--episodes": "1000"},
    "quad_eval.evaluate_cli": {"--episodes": "1000"},
}
"""What the page itself must say (the study's scale)."""


def tutorial_commands(text: str) -> dict:
    """{step: [argv, ...]} of the ```bash blocks that follow a `<!-- ci: STEP -->` marker."""
    out = {}
    for step, block in re.findall(r"<!-- ci: (\w+) -->\s*```bash\n(.*?)```", text, re.S):
        lines = block.replace("\\\n", " ").splitlines()
        out[step] = [shlex.split(line) for line in lines if line.strip()]
    return out


def program(argv: list) -> tuple[str, list]:
    """(module, its arguments) of a tutorial command."""
    for prefix, module in PROGRAMS.items():
        if tuple(argv[: len(prefix)]) == prefix:
            return module, argv[len(prefix) :]
    raise AssertionError(f"the tutorial runs a program this test does not know: {argv}")


def option(args: list, name: str):
    return args[args.index(name) + 1] if name in args else None


def tiny(module: str, args: list) -> list:
    args = list(args)
    for name, value in TINY[module].items():
        if name in args:
            i = args.index(name)
            if value is not None:
                args[i + 1] = value
        else:
            args += [name] if value is None else [name, value]
    return args


def test_the_page_has_every_step_at_the_studys_scale():
    commands = tutorial_commands(DOC.read_text())
    assert list(commands) == STEPS
    for step, argvs in commands.items():
        assert len(argvs) == 1, step
        module, args = program(argvs[0])
        for name, value in FULL_BUDGET.get(module, {}).items():
            assert option(args, name) == value, f"{step}: {name} should be {value}"
    assert tiny("training.tune", ["--trials", "250"])[:2] == ["--trials", "3"]


@pytest.mark.ros
def test_the_tutorial_runs_with_a_tiny_budget(tmp_path):
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    env = child_env(new_domain())
    done = {}
    for step, (argv,) in tutorial_commands(DOC.read_text()).items():
        module, args = program(argv)
        cmd = [sys.executable, "-m", module, *tiny(module, args)]
        res = subprocess.run(
            cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900
        )
        assert res.returncode == 0, f"{step}: {shlex.join(cmd)}\n{res.stdout}\n{res.stderr}"
        done[step] = res
    from quad_sim.controller_factory import load_params_file

    params = tmp_path / "runs" / "tuning" / "PID-Opt-Liss-FF.yaml"
    spec, values, meta = load_params_file(params)
    assert spec == "examples.cascaded_pid:make_controller" and values["mode"] == "ff"
    assert meta["trials_completed"] == 3 and meta["eval"]["episodes"] == 8
    with open(tmp_path / "runs" / "pid-vs-gc-rl" / "metrics.csv") as f:
        labels = [row["label"] for row in csv.DictReader(f)]
    assert labels == ["PID-Opt-Liss-FF", "GC-Opt-Liss-FF", "RL-Opt-Liss-FF"]
    video = (
        tmp_path
        / "runs"
        / "pid-vs-gc-rl"
        / "analysis"
        / "figures"
        / "flight_lissajous_episode0.mp4"
    )
    assert video.is_file() and os.path.getsize(video) > 0
    readme = (tmp_path / "runs" / "your_controller" / "compare" / "README.md").read_text()
    assert "PID-Opt-Liss-FF vs GC-Opt-Liss-FF" in readme
    assert "PID-Opt-Liss-FF vs RL-Opt-Liss-FF" in readme
    assert (tmp_path / "runs" / "your_controller" / "untuned" / "summary.json").is_file()


def test_the_pages_links_exist():
    for target in re.findall(r"\]\((\.\./[^)#]+)\)", DOC.read_text()):
        assert (DOC.parent / target).resolve().exists(), target
    assert Path(ROOT / "examples" / "cascaded_pid_space.yaml").is_file()
