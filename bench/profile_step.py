#!/usr/bin/env python3
"""Where one control step's time goes (issue 25, "profile before changing anything").

    flock /work/main/.git/heavy.lock python bench/profile_step.py [--steps 200] [--no-ros]

Offline (float32, CPU, GC-Opt-Liss-FF on the quadrotor, Lissajous):
* kernel launches per control step of quad_eval.rollout at N = 1 and N = 4096 and of the RL
  environment step (training.vec_env) at N = 4096, each kernel's launches and the wall time
  spent inside its launches (quad_sim.warp_core.count_launches), beside the step's total time;
* a cProfile of the N = 1 rollout loop (top functions by own time).

ROS (float64, batch 1, as the nodes run it; no executor): the per-node parts of one lockstep
control step timed one by one on real messages — take (CDR -> Python message), message <->
tensor conversion, compute, publish (with no subscriber matched) — and a cProfile of a
single-process lockstep benchmark (`quad_eval.benchmark.cli --single-process`), whose
measured control steps/s give what the parts leave to the executor and DDS.

Writes bench/results/profile_step.json (quad_eval.run_metadata.write_bench_record) with the
load average before and after. Figures taken beside other work are provisional.
"""

import argparse
import cProfile
import json
import os
import subprocess
import sys
import tempfile
from functools import partial
from pathlib import Path

import torch

from quad_eval.profiling import launches_of, per_call_us, top_functions

ROOT = Path(__file__).resolve().parents[1]


def offline(steps: int) -> dict:
    from quad_eval.controllers import build_controller
    from quad_eval.rollout import RolloutConfig, rollout
    from quad_sim.episodes import make_episodes
    from quad_sim.vehicles import QUADROTOR
    from training.env_config import EnvConfig
    from training.vec_env import QuadTrackingEnv

    out = {}
    for n in (1, 4096):
        ctrl = build_controller("gc", "GC-Opt-Liss-FF", QUADROTOR)
        eps = make_episodes("lissajous", 0, range(n), purpose="val")
        config = RolloutConfig(QUADROTOR, steps=steps)
        rollout(ctrl, eps, RolloutConfig(QUADROTOR, steps=5))  # warm
        out[f"rollout_N{n}"] = launches_of(partial(rollout, ctrl, eps, config), steps, n)
        if n == 1:
            prof = cProfile.Profile()
            prof.enable()
            rollout(ctrl, eps, config)
            prof.disable()
            out["rollout_N1_cprofile_top"] = top_functions(prof)
    env = QuadTrackingEnv(EnvConfig(), 4096)
    actions = torch.zeros(4096, 4)
    for _ in range(3):
        env.step(actions)
    env_steps = max(20, steps // 5)

    def run_env():
        for _ in range(env_steps):
            env.step(actions)

    out["vec_env_N4096"] = launches_of(run_env, env_steps, 4096)
    return out


def ros_parts() -> dict:
    """Per-node parts of one lockstep control step (µs each), batch 1, float64."""
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message, serialize_message
    from rosgraph_msgs.msg import Clock
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    from quad_eval.controllers import build_controller
    from quad_sim.control_interface import observe
    from quad_sim.dynamics import DynamicsConfig, step
    from quad_sim.episodes import make_episodes
    from quad_sim.ros import conversions as conv
    from quad_sim.vehicles import QUADROTOR

    f64 = torch.float64
    eps = make_episodes("lissajous", 0, range(1), dtype=f64)
    plant = eps.plant(QUADROTOR)
    state = eps.initial_state(plant)
    offset = plant.ee_offset_b.tolist()
    t = torch.zeros(1, dtype=f64)
    ctrl = build_controller("gc", "GC-Opt-Liss-FF", QUADROTOR, dtype=f64)
    ctrl.reset(torch.ones(1, dtype=torch.bool))
    odom, _ = conv.odometry_pair(state, offset, 10**9)
    window = eps.trajectory.window(t)
    ref = conv.reference_message(window.goals[0].tolist(), window.rate[0].tolist(), 10**9, 0.02)
    obs = observe(state, plant.ee_offset_b, window, t)
    command = torch.tensor([[plant.mass[0] * 9.81, 0.0, 0.0, 0.0]], dtype=f64)
    wrench = conv.wrench_message(10**9, command[0].tolist())
    dyn = DynamicsConfig()
    raw = {
        name: serialize_message(m)
        for name, m in (("odom", odom), ("reference", ref), ("cmd", wrench))
    }
    parts = {
        "sim: physics step (1 substep, 1 launch)": lambda: step(plant, state, command, dyn),
        "sim: odometry_pair (state -> 2 Odometry)": lambda: conv.odometry_pair(
            state, offset, 10**9
        ),
        "sim: take cmd_wrench (CDR -> message)": lambda: deserialize_message(
            raw["cmd"], WrenchStamped
        ),
        "sim: wrench_values + command tensor": lambda: torch.tensor(
            [conv.wrench_values(wrench)[0]], dtype=f64
        ),
        "trajectory: window (1 launch)": lambda: eps.trajectory.window(t),
        "trajectory: reference_message (11 points)": lambda: conv.reference_message(
            window.goals[0].tolist(), window.rate[0].tolist(), 10**9, 0.02
        ),
        "gc: take odom (CDR -> message)": lambda: deserialize_message(raw["odom"], Odometry),
        "gc: take reference (CDR -> message)": lambda: deserialize_message(
            raw["reference"], MultiDOFJointTrajectory
        ),
        "gc: odometry -> State": lambda: conv.state_from_arrays(
            [conv.com_arrays_from_odometry(odom)], f64
        ),
        "gc: reference -> ReferenceWindow": lambda: conv.window_from_reference(ref, 10, f64),
        "gc: observe (1-2 launches)": lambda: observe(state, plant.ee_offset_b, window, t),
        "gc: act (control kernel)": lambda: ctrl.act(obs),
        "gc: wrench tensor -> WrenchStamped": lambda: conv.wrench_message(
            10**9, command[0].tolist()
        ),
    }
    out = {name: per_call_us(fn, 0.5) for name, fn in parts.items()}
    rclpy.init()
    try:
        node = rclpy.create_node("profile_publishers")
        from quad_sim.ros.qos import STATE_QOS

        pubs = {
            "odom": node.create_publisher(Odometry, "odom_p", STATE_QOS),
            "reference": node.create_publisher(MultiDOFJointTrajectory, "ref_p", STATE_QOS),
            "cmd": node.create_publisher(WrenchStamped, "cmd_p", STATE_QOS),
            "clock": node.create_publisher(Clock, "clock_p", STATE_QOS),
        }
        clock = Clock(clock=conv.ns_to_stamp(10**9))
        out["publish Odometry (no subscriber)"] = per_call_us(
            lambda: pubs["odom"].publish(odom), 0.5
        )
        out["publish serialized Odometry (no subscriber)"] = per_call_us(
            lambda: pubs["odom"].publish(raw["odom"]), 0.5
        )
        out["publish reference (no subscriber)"] = per_call_us(
            lambda: pubs["reference"].publish(ref), 0.5
        )
        out["publish WrenchStamped (no subscriber)"] = per_call_us(
            lambda: pubs["cmd"].publish(wrench), 0.5
        )
        out["publish Clock (no subscriber)"] = per_call_us(
            lambda: pubs["clock"].publish(clock), 0.5
        )
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    return out


def per_step_budget(parts: dict) -> dict:
    """The parts one lockstep control step runs, per node (µs): the simulator takes one command
    and runs 2 physics substeps, publishing odom, ee_odom and /clock after each; the trajectory
    node publishes one reference; the controller takes odom + reference, converts, acts and
    publishes cmd_wrench. The recorder takes every message (not counted here)."""
    p = parts
    sim = (
        p["sim: take cmd_wrench (CDR -> message)"]
        + p["sim: wrench_values + command tensor"]
        + 2
        * (
            p["sim: physics step (1 substep, 1 launch)"]
            + p["sim: odometry_pair (state -> 2 Odometry)"]
            + 2 * p["publish Odometry (no subscriber)"]
            + p["publish Clock (no subscriber)"]
        )
    )
    traj = (
        p["trajectory: window (1 launch)"]
        + p["trajectory: reference_message (11 points)"]
        + p["publish reference (no subscriber)"]
    )
    gc = (
        p["gc: take odom (CDR -> message)"]
        + p["gc: take reference (CDR -> message)"]
        + p["gc: odometry -> State"]
        + p["gc: reference -> ReferenceWindow"]
        + p["gc: observe (1-2 launches)"]
        + p["gc: act (control kernel)"]
        + p["gc: wrench tensor -> WrenchStamped"]
        + p["publish WrenchStamped (no subscriber)"]
    )
    return {
        "sim_node_us": sim,
        "trajectory_node_us": traj,
        "gc_node_us": gc,
        "sum_us": sim + traj + gc,
    }


def lockstep_profile(steps: int) -> dict:
    """cProfile of a single-process lockstep benchmark (GC, 1 episode) and the control steps/s
    of an unprofiled one."""
    from quad_eval.bag import read_bag

    out = {}
    with tempfile.TemporaryDirectory(prefix="profile_step-") as runs:
        env = dict(os.environ, ROS_LOG_DIR=str(Path(runs) / "roslog"))
        base = [
            "-m",
            "quad_eval.benchmark.cli",
            "--runs-dir",
            runs,
            "--no-report",
            "--quiet",
            "--controllers",
            "gc",
            "--episodes",
            "2",
            "--steps",
            str(steps),
            "--single-process",
        ]
        prof_file = Path(runs) / "lockstep.prof"
        for name, pre in (("plain", []), ("profiled", ["-m", "cProfile", "-o", str(prof_file)])):
            cmd = [sys.executable, *pre, *base, "--name", name]
            res = subprocess.run(cmd, env=env, capture_output=True, text=True)
            if res.returncode != 0:
                raise SystemExit(f"benchmark failed: {res.stderr[-2000:]}")
            contents = read_bag(Path(runs) / name / "bag", topics=["/quad/episode"])
            ends = [json.loads(m.data) for _, m in contents.get("/quad/episode")]
            ends = [e for e in ends if e["event"] == "end"]
            steps_done = sum(e["steps_done"] for e in ends)
            wall = sum(e["timing"]["wall_s"] for e in ends)
            out[f"{name}_control_steps_per_s"] = steps_done / wall
        out["cprofile_top_own"] = top_functions(str(prof_file), 30)
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=200, help="control steps per measurement")
    p.add_argument("--no-ros", action="store_true", help="offline part only")
    p.add_argument("--out", default=str(ROOT / "bench" / "results"))
    p.add_argument("--name", default="profile_step")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    record = {"load_average_before": os.getloadavg(), "threads": 1}
    record["offline"] = offline(args.steps)
    for key in ("rollout_N1", "rollout_N4096", "vec_env_N4096"):
        r = record["offline"][key]
        print(
            f"{key}: {r['us_per_control_step']:.1f} us/step, "
            f"{r['launches_per_control_step']:.1f} launches/step, "
            f"{r['us_in_launches_per_control_step']:.1f} us inside them"
        )
    if not args.no_ros:
        parts = ros_parts()
        record["ros_parts_us"] = parts
        record["ros_per_step_us"] = per_step_budget(parts)
        for k, v in parts.items():
            print(f"  {k:50s} {v:8.1f} us")
        print(record["ros_per_step_us"])
        record["lockstep"] = lockstep_profile(args.steps)
        rate = record["lockstep"]["plain_control_steps_per_s"]
        record["lockstep"]["us_per_control_step"] = 1e6 / rate
        record["lockstep"]["us_left_to_executor_and_dds"] = (
            1e6 / rate - record["ros_per_step_us"]["sum_us"]
        )
        print(
            f"lockstep single process: {rate:.0f} control steps/s = {1e6 / rate:.0f} us/step; "
            f"parts sum {record['ros_per_step_us']['sum_us']:.0f} us"
        )
    record["load_average_after"] = os.getloadavg()
    from quad_eval.run_metadata import write_bench_record

    write_bench_record(Path(args.out), args.name, record)


if __name__ == "__main__":
    main()
