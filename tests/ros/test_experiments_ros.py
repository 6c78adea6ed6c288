"""`experiments --experiment best --ros`: the same episodes through the nodes, bag-based metrics
equal to the offline ones (the parity table of the report)."""

import json

import pytest
from ros_helpers import new_domain, run_cli

pytestmark = pytest.mark.ros


def test_best_of_the_best_ros_parity(tmp_path):
    out = tmp_path / "results"
    res = run_cli(
        "quad_eval.experiments_cli",
        [
            "--experiment",
            "best",
            "--episodes",
            "4",
            "--steps",
            "30",
            "--ros",
            "--ros-episodes",
            "2",
            "--out",
            str(out),
            "--no-progress",
        ],
        new_domain(),
        timeout=400,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    parity = json.loads((out / "best" / "ros_parity.json").read_text())
    assert len(parity) == 4  # RL and GC on the quadrotor and the aerial manipulator
    for entry in parity.values():
        assert entry["passed"] and entry["episodes"] == 2
        assert max(entry["max_relative_difference"].values()) <= 1e-6
    text = (out / "best" / "README.md").read_text()
    assert "Through the ROS nodes (parity)" in text and "FAIL" not in text
