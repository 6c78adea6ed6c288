"""Ball catching through the nodes: a brief lockstep benchmark of the task ball-1.53 (ball_node
instead of trajectory_node; the nodes in one process, since what is checked is the graph and
its messages, not the processes: tests/ros/test_stack.py runs them apart), its bag (ball
odometry, markers), the catches counted by `analyze` and their parity with the batched
offline ball-catching evaluation."""

import numpy as np
import pytest
import torch
from ros_helpers import new_domain, run_cli

pytestmark = pytest.mark.ros

EVALUATIONS = 2
NS = "/quad"
GC = "GC-Opt-Hover-None"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ball")
    res = run_cli(
        "quad_eval.benchmark.cli",
        [
            "--task",
            "ball-1.53",
            "--vehicle",
            "aerial_manipulator",
            "--controllers",
            f"gc:{GC}",
            "--episodes",
            str(EVALUATIONS),
            "--runs-dir",
            str(out),
            "--name",
            "b",
            "--single-process",
        ],
        new_domain(),
    )
    assert res.returncode == 0, res.stdout + res.stderr
    return {"bag": out / "b" / "bag", "dir": out / "b", "stdout": res.stdout}


def test_bag_holds_the_ball_and_its_markers(run):
    from quad_eval.bag import read_bag
    from quad_sim.ball import BallConfig, make_throws

    bag = read_bag(run["bag"], topics=[f"{NS}/ball/odom", f"{NS}/markers"])
    balls = bag.get(f"{NS}/ball/odom")
    assert len(balls) >= EVALUATIONS * 500
    namespaces = {m.ns for _, msg in bag.get(f"{NS}/markers") for m in msg.markers}
    assert {"ball", "catch_point", "vehicle"} <= namespaces
    # the first ball message of evaluation 0: the launch point, 2 m above the start
    th = make_throws(BallConfig(time_to_catch=1.53), 0, [0])
    first = balls[0][1].pose.pose.position
    assert (first.x, first.y, first.z) == pytest.approx(tuple(th.launch_w[0, 0]), abs=1e-9)


def test_catches_from_the_bag_equal_the_offline_evaluation(run):
    from quad_eval.bag_metrics import analyze_bag
    from quad_eval.controllers import build_controller
    from quad_eval.experiments.ball import evaluate_ball
    from quad_sim.vehicles import load_vehicle

    result = analyze_bag(run["bag"], NS)
    assert result.warnings == []
    ros = np.stack([c["distances"] for c in result.catches[(GC, "ball-1.53")]])
    vehicle = load_vehicle("aerial_manipulator")
    controller = build_controller("gc", GC, vehicle, dtype=torch.float64)
    offline = evaluate_ball(
        controller, vehicle, [1.53], EVALUATIONS, dtype=torch.float64, distances=True
    )[1.53]
    np.testing.assert_allclose(ros, offline, rtol=1e-6, atol=1e-9)
    assert "Ball catching (catches counted from the bag)" in run["stdout"]
    caught = int((offline <= 0.04).sum())
    assert f"| {GC} | ball-1.53 | {EVALUATIONS} | {5 * EVALUATIONS} | {caught} |" in run["stdout"]
