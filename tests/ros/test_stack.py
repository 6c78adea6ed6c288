"""The node stack end to end: a lockstep benchmark run (separate processes) of two episodes per
controller, its bag read with an independent MCAP reader and with rosbags, message counts,
frames, stamps, quaternions, the analysis and its parity with the batched offline rollout."""

import json
import math
import shutil
from collections import defaultdict

import pytest
import torch
from ros_helpers import new_domain, run_cli

pytestmark = pytest.mark.ros

STEPS = 100
EPISODES = 2
NS = "/quad"


def _policy_available():
    try:
        from quad_rl.policy import resolve_policy_path

        resolve_policy_path("RL-Opt-Liss-FF", "quadrotor")
        return True
    except Exception:
        return False


def _controllers():
    specs = ["factory:pd_controller:make", "gc:GC-Opt-Liss-FF"]
    if _policy_available():
        specs.append("rl:RL-Opt-Liss-FF")
    return specs


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    specs = _controllers()
    res = run_cli(
        "quad_eval.benchmark.cli",
        [
            "--controllers",
            ",".join(specs),
            "--episodes",
            str(EPISODES),
            "--steps",
            str(STEPS),
            "--runs-dir",
            str(out),
            "--name",
            "r",
        ],
        new_domain(),
    )
    assert res.returncode == 0, res.stdout + res.stderr
    return {
        "dir": out / "r",
        "bag": out / "r" / "bag",
        "specs": specs,
        "stdout": res.stdout,
        "stderr": res.stderr,
    }


def _mcap_messages(bag):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    files = list(bag.glob("*.mcap"))
    assert len(files) == 1
    out = defaultdict(list)
    with open(files[0], "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _schema, channel, message, msg in reader.iter_decoded_messages():
            out[channel.topic].append((message.log_time, msg))
    return out


def _stamp(h):
    return h.stamp.sec * 1_000_000_000 + h.stamp.nanosec


def test_outputs_written(run):
    d = run["dir"]
    for name in (
        "metrics.csv",
        "summary.md",
        "figures/error_over_time.png",
        "figures/path_3d.png",
        "bag/metadata.yaml",
    ):
        assert (d / name).is_file(), name
    assert "GC-Opt-Liss-FF" in run["stdout"] and "reward mean" in run["stdout"]
    assert "[1/" in run["stderr"]  # progress


def test_bag_with_independent_mcap_reader(run):
    msgs = _mcap_messages(run["bag"])
    episodes = [json.loads(m.data) for _, m in msgs[f"{NS}/episode"]]
    starts = [e for e in episodes if e["event"] == "start"]
    ends = [e for e in episodes if e["event"] == "end"]
    n = EPISODES * len(run["specs"])
    assert len(starts) == len(ends) == n
    assert all(e["status"] == "completed" and e["steps_done"] == STEPS for e in ends)
    assert len(msgs[f"{NS}/run_metadata"]) == 1
    meta = json.loads(msgs[f"{NS}/run_metadata"][0][1].data)
    assert meta["task"] == "lissajous" and meta["clock_mode"] == "lockstep" and "commit" in meta

    def unique_stamps(topic):
        return sorted({_stamp(m.header) for _, m in msgs[topic]})

    # every physics step of every episode: 2 * STEPS + 1 states
    for topic, child in ((f"{NS}/odom", "base_link"), (f"{NS}/ee_odom", "ee_link")):
        assert len(unique_stamps(topic)) == n * (2 * STEPS + 1)
        for _, m in msgs[topic]:
            assert m.header.frame_id == "world" and m.child_frame_id == child
            q = m.pose.pose.orientation
            assert abs(math.sqrt(q.x**2 + q.y**2 + q.z**2 + q.w**2) - 1) < 1e-9
    clock = sorted({m.clock.sec * 10**9 + m.clock.nanosec for _, m in msgs["/clock"]})
    assert clock == unique_stamps(f"{NS}/odom")
    # stamps on the 10 ms physics grid, monotonic across episodes
    odom = unique_stamps(f"{NS}/odom")
    assert all(s % 10_000_000 == 0 for s in odom)
    # one command per control step, stamped with the odometry it answers
    cmds = msgs[f"{NS}/cmd_wrench"]
    assert len({_stamp(m.header) for _, m in cmds}) == n * STEPS
    assert all(m.header.frame_id == "base_link" for _, m in cmds)
    assert set(_stamp(m.header) for _, m in cmds) <= set(odom)
    refs = msgs[f"{NS}/reference"]
    assert len({_stamp(m.header) for _, m in refs}) == n * (STEPS + 1)
    for _, m in refs[:5]:
        assert len(m.points) == 11 and m.points[0].velocities and m.header.frame_id == "world"


def test_bag_with_rosbags(run):
    import yaml
    from rosbags.rosbag2 import Reader

    info = yaml.safe_load((run["bag"] / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["custom_data"]["quad_bench_state"] == "closed"
    assert json.loads(info["custom_data"]["quad_bench_run"])["vehicle"] == "quadrotor"
    mcap_counts = {t: len(v) for t, v in _mcap_messages(run["bag"]).items()}
    with Reader(run["bag"]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert reader.message_count == sum(mcap_counts.values())
    assert {t: c for t, c in counts.items() if c} == mcap_counts


def _rollout_metrics(spec, position_jitter_m: float = 0.0):
    """The batched float64 rollout of `spec` on the bag's episodes; position_jitter_m shifts
    every initial position by that much (m) to measure the closed loop's round-off sensitivity."""
    import dataclasses

    from pd_controller import PDController

    from quad_eval.controllers import build_controller
    from quad_eval.rollout import RolloutConfig, rollout
    from quad_sim.episodes import make_episodes
    from quad_sim.vehicles import QUADROTOR

    kind, _, source = spec.partition(":")
    if kind == "factory":
        controller = PDController(QUADROTOR, torch.float64)
    else:
        controller = build_controller(kind, source, QUADROTOR, dtype=torch.float64)
    episodes = make_episodes("lissajous", 0, range(EPISODES), dtype=torch.float64)
    if position_jitter_m:
        episodes = dataclasses.replace(
            episodes, position_offset=episodes.position_offset + position_jitter_m
        )
    config = RolloutConfig(QUADROTOR, steps=STEPS, keep_history=True)
    return rollout(controller, episodes, config).metrics


PARITY_RTOL = 1e-6
"""Bag vs batched rollout, float64: the node and the batched path differ only in round-off."""
ROUNDOFF_JITTER_M = 1e-12
"""Initial-position shift (m) that probes whether an episode's closed loop amplifies round-off:
an aggressive policy manoeuvre (turning the heading by tilting) turns 1e-16 differences into
1e-4 of the reward within 2 s, where no two implementations agree to PARITY_RTOL."""
CHAOTIC_RTOL = 1e-2
"""Bag vs rollout on such an episode: the same flight (a different implementation, e.g. a
missing horizon point or a float32 path, moves the reward by far more on the others)."""
HISTORY_ATOL = 1e-10
"""Absolute floor (m, rad) of the per-step error comparison, for errors that pass through 0."""
MIN_STRICT_STEPS = 10
"""Control steps (0.2 s) from each episode's start that round-off cannot have moved yet: there
the bag's per-step errors equal the rollout's to PARITY_RTOL, whatever the controller."""


def test_parity_with_batched_rollout(run):
    """Per episode, the bag equals the batched rollout to PARITY_RTOL — unless a
    ROUNDOFF_JITTER_M shift of the start already moves the rollout by more than that (a chaotic
    episode), which is then held to CHAOTIC_RTOL; and step by step, the bag's errors equal the
    rollout's to PARITY_RTOL for as long as the jittered rollout does too (at least
    MIN_STRICT_STEPS of every episode, so a chaotic controller is still checked strictly)."""
    from quad_eval.bag_metrics import analyze_bag
    from quad_eval.metrics import agreeing_prefix, histories_agree

    result = analyze_bag(run["bag"], NS)
    for spec in run["specs"]:
        label = spec.split(":")[-1]
        ros = result.metrics[label]
        ref = _rollout_metrics(spec)
        jittered = _rollout_metrics(spec, ROUNDOFF_JITTER_M)
        scale = ref.reward.abs().clamp(min=1e-12)
        strict = (jittered.reward - ref.reward).abs() / scale <= PARITY_RTOL
        # the steps before round-off is amplified past PARITY_RTOL: a prefix of each episode
        steps = agreeing_prefix(
            jittered.error_history, ref.error_history, PARITY_RTOL, HISTORY_ATOL
        )
        assert (steps >= MIN_STRICT_STEPS).all(), (
            f"{label}: round-off moves the errors within {MIN_STRICT_STEPS} steps "
            f"(predictable steps {steps.tolist()})"
        )
        assert ros.error_history.shape == ref.error_history.shape
        predictable = torch.arange(STEPS)[None, :] < steps[:, None]
        agree = histories_agree(ros.error_history, ref.error_history, PARITY_RTOL, HISTORY_ATOL)
        assert agree[predictable].all(), (
            f"{label}: the bag's errors leave the rollout's at steps "
            f"{(~agree & predictable).nonzero().tolist()} (predictable to {steps.tolist()})"
        )
        tolerance = torch.where(strict, PARITY_RTOL, CHAOTIC_RTOL)
        for name in ("reward", "pos_rmse", "yaw_rmse"):
            a, b = getattr(ros, name), getattr(ref, name)
            rel = (a - b).abs() / b.abs().clamp(min=1e-12)
            assert (rel <= tolerance).all(), (
                f"{label} {name}: bag {a.tolist()} vs rollout {b.tolist()} (relative "
                f"{rel.tolist()}, allowed {tolerance.tolist()})"
            )
        assert torch.equal(ros.failed, ref.failed)


def test_analyze_cli_side_by_side_and_corrupt_bag(run, tmp_path):
    bag2 = tmp_path / "copy"
    shutil.copytree(run["bag"], bag2)
    res = run_cli(
        "quad_eval.analyze_cli",
        [str(run["bag"]), str(bag2), "--out", str(tmp_path / "out")],
        new_domain(),
    )
    assert res.returncode == 0, res.stderr
    assert "r: GC-Opt-Liss-FF" in res.stdout and "copy: GC-Opt-Liss-FF" in res.stdout
    assert (tmp_path / "out" / "metrics.csv").is_file()
    assert (tmp_path / "out" / "figures" / "error_over_time.png").is_file()
    # truncate the storage of a cleanly closed bag
    mcap = next(bag2.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    res = run_cli("quad_eval.analyze_cli", [str(bag2)], new_domain())
    assert res.returncode == 1
    assert str(bag2) in res.stderr and "truncated or corrupt" in res.stderr
    # garbage in place of the storage
    mcap.write_bytes(b"not a bag at all")
    res = run_cli("quad_eval.analyze_cli", [str(bag2)], new_domain())
    assert res.returncode == 1 and str(bag2) in res.stderr
    res = run_cli("quad_eval.analyze_cli", [str(tmp_path / "nope")], new_domain())
    assert res.returncode == 1 and "nope" in res.stderr


def test_rl_policy_in_the_comparison(run):
    if not _policy_available():
        pytest.skip("no shipped RL-Opt-Liss-FF policy for the quadrotor yet")
    from quad_eval.bag_metrics import analyze_bag

    metrics = analyze_bag(run["bag"], NS).metrics
    rl, gc = metrics["RL-Opt-Liss-FF"], metrics["GC-Opt-Liss-FF"]
    assert len(rl.reward) == EPISODES and torch.isfinite(rl.reward).all()
    assert not torch.equal(rl.reward, gc.reward)  # another controller flew these episodes
    assert "RL-Opt-Liss-FF" in (run["dir"] / "summary.md").read_text()
