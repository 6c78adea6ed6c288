"""The example cascaded PID through the ROS nodes: a short lockstep benchmark of the factory
with a parameter file (the node receives it as `params_file`) beside the GC; the bag equals
the batched rollout with the file's gains, and `analyze --animate` animates that real bag
(GC and PID side by side): the file decodes, has the expected frame count and size, and the
first frame draws the bag's first odometry."""

import json

import numpy as np
import pytest
import torch
from ros_helpers import new_domain, run_cli, start_node

from quad_sim.controller_factory import write_params_file

pytestmark = pytest.mark.ros

SPEC = "examples.cascaded_pid:make_controller"
GAINS = {"kp_xy": 4.0, "kd_xy": 3.0, "katt_xy": 200.0}
STEPS = 100
NS = "/quad"
SIZE = (320, 180)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("example")
    params = out / "PID-Test.yaml"
    write_params_file(params, SPEC, GAINS, {"purpose": "test"})
    res = run_cli(
        "quad_eval.benchmark.cli",
        [
            "--controllers",
            f"factory:{SPEC}={params},gc:GC-Opt-Liss-FF",
            "--episodes",
            "1",
            "--steps",
            str(STEPS),
            "--runs-dir",
            str(out),
            "--name",
            "r",
            "--no-report",
        ],
        new_domain(),
    )
    assert res.returncode == 0, res.stdout + res.stderr
    return {"bag": out / "r" / "bag", "dir": out, "params": params}


def _rollout(gains):
    from examples.cascaded_pid import make_controller
    from quad_eval.rollout import RolloutConfig, rollout
    from quad_sim.episodes import make_episodes
    from quad_sim.vehicles import QUADROTOR

    episodes = make_episodes("lissajous", 0, range(1), dtype=torch.float64)
    ctl = make_controller(QUADROTOR, torch.float64, **gains)
    return rollout(ctl, episodes, RolloutConfig(QUADROTOR, steps=STEPS)).metrics


def test_the_node_flies_the_parameter_files_gains(run):
    from quad_eval.bag_metrics import analyze_bag

    ros = analyze_bag(run["bag"], NS).metrics["PID-Test"]
    tuned, default = _rollout(GAINS), _rollout({})
    torch.testing.assert_close(ros.reward, tuned.reward, rtol=1e-6, atol=0)
    torch.testing.assert_close(ros.pos_rmse, tuned.pos_rmse, rtol=1e-6, atol=0)
    assert (ros.reward - default.reward).abs().item() > 1e-3  # not the factory's defaults


def test_the_node_announces_the_parameter_file(run):
    from quad_eval.bag import read_bag

    bag = read_bag(run["bag"], topics=[f"{NS}/events"])
    ready = [json.loads(m.data) for _, m in bag.get(f"{NS}/events")]
    ready = [
        e["controller"]
        for e in ready
        if e.get("kind") == "controller_ready" and e["controller"].get("kind") == "factory"
    ]
    assert ready == [
        {"kind": "factory", "source": SPEC, "params_file": str(run["params"].resolve())}
    ]


def test_analyze_animates_the_recorded_bag(run, tmp_path):
    import imageio_ffmpeg

    from quad_eval import animation as anim
    from quad_eval.bag import read_bag
    from quad_sim.ros.conversions import odometry_arrays

    out = tmp_path / "anim"
    res = run_cli(
        "quad_eval.analyze_cli",
        [str(run["bag"]), "--animate", "--out", str(out), "--size", f"{SIZE[0]}x{SIZE[1]}"],
        new_domain(),
    )
    assert res.returncode == 0, res.stderr
    video = out / "figures" / "flight_lissajous_episode0.mp4"
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = next(reader)
    frames = list(reader)
    ks, _ = anim.frame_steps(STEPS, 0.02, 25)
    assert meta["size"] == SIZE and len(frames) == len(ks) == STEPS // 2 + 1
    assert all(len(f) == SIZE[0] * SIZE[1] * 3 for f in frames)

    flights = anim.load_flights(run["bag"])
    assert sorted(f.label for f in flights) == ["GC-Opt-Liss-FF", "PID-Test"]
    starts = [
        json.loads(m.data)
        for _, m in read_bag(run["bag"], topics=[f"{NS}/episode"]).get(f"{NS}/episode")
    ]
    odom = read_bag(run["bag"], topics=[f"{NS}/odom"]).get(f"{NS}/odom")
    fig = anim.FlightFigure(flights, size=SIZE)
    try:
        fig.draw(0)
        assert len(fig.panels) == 2
        for flight, panel in zip(flights, fig.panels, strict=True):
            start = next(
                s["start_ns"]
                for s in starts
                if s.get("event") == "start" and s["label"] == flight.label
            )
            first = next(
                m for _, m in odom if m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == start
            )
            p, _, _, _ = odometry_arrays(first)
            assert np.allclose(np.ravel(panel["com"].get_data_3d()), p, atol=1e-12)
    finally:
        fig.close()


def test_the_node_refuses_a_bad_parameter_file_in_its_log(tmp_path):
    """Exit code 2 and the reason, naming the file and the parameter, in the node's log."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"factory: {SPEC}\nparams: {{kp_xy: 1.0, kq: 2.0}}\n")
    other = tmp_path / "other.yaml"
    write_params_file(other, SPEC, {}, {})
    cases = {
        "unknown": ({"params_file": str(bad)}, "does not accept parameter 'kq'"),
        "missing": (
            {"factory": SPEC, "params_file": str(tmp_path / "none.yaml")},
            "none.yaml' does not exist",
        ),
        "mismatch": (
            {"factory": "pd_controller:make", "params_file": str(other)},
            f"is for factory '{SPEC}', not 'pd_controller:make'",
        ),
        "neither": ({}, "give factory:=module:function or params_file:=PARAMS.yaml"),
    }
    domain, logs = new_domain(), tmp_path / "logs"
    procs = {
        k: start_node("quad_sim.ros.controller_node", p, domain, logs, k)
        for k, (p, _) in cases.items()
    }
    for key, proc in procs.items():
        assert proc.wait(120) == 2, key
        text = (logs / f"{key}.log").read_text()
        assert "ERROR" in text and cases[key][1] in text, text
