"""Faults and bad input of the node stack: NaN commands, a silent controller, an invalid
parameter at run time, a node dying mid-run, start-up errors, a hard-killed recorder."""

import json
import signal

import pytest
from mcap.stream_reader import StreamReader
from ros_helpers import Client, new_domain, run_cli, start_node, stop

pytestmark = pytest.mark.ros
NS = "/quad"


def _mcap_holds(bag, needle: bytes) -> bool:
    """The recorder has flushed a message containing `needle` (chunks are uncompressed)."""
    return any(needle in f.read_bytes() for f in bag.glob("*.mcap"))


@pytest.fixture(scope="module")
def faulty_stack(tmp_path_factory):
    """One node stack, driven by hand through every fault: parameters refused at run time, an
    episode of NaN commands from control step 5 on, then the controller killed (the simulator
    waits a bounded time and aborts), then the recorder killed with SIGKILL. Returns what the
    client saw and the bag."""
    tmp = tmp_path_factory.mktemp("faults")
    domain, logs, bag = new_domain(), tmp / "logs", tmp / "bag"
    common = {"clock_mode": "lockstep"}
    rec = start_node(
        "quad_eval.ros.recorder_node",
        {"bag": str(bag), "metadata": '{"test": 1}', "flush_period": 0.2},
        domain,
        logs,
        "recorder",
    )
    sim = start_node(
        "quad_sim.ros.sim_node",
        common | {"steps": 20, "lockstep_timeout": 1.5, "min_subscribers": 2},
        domain,
        logs,
        "sim",
    )
    traj = start_node("quad_sim.ros.trajectory_node", common, domain, logs, "traj")
    ctl = start_node(
        "quad_sim.ros.controller_node",
        common | {"factory": "pd_controller:make_nan", "min_command_subscribers": 2},
        domain,
        logs,
        "ctl",
    )
    procs = [rec, sim, traj, ctl]
    client = Client(domain)
    seen = {}
    try:
        for topic in ("odom", "cmd_wrench", "reference"):
            assert client.wait_subscribers(f"{NS}/{topic}", 2, procs=procs), topic
        assert client.spin_until(
            lambda: any(e.get("kind") == "controller_ready" for e in client.events), 60, procs
        )
        seen["dr_level"] = client.set_params("sim_node", dr_level=2.0)[0]
        seen["vehicle"] = client.set_params("sim_node", vehicle="no_such_vehicle")[0]
        assert client.spin_until(lambda: client.reset().success, 30, procs)
        assert client.spin_until(
            lambda: any(e["event"] == "end" for e in client.episodes), 60, procs
        )
        # the fault event comes on its own topic: no order with the episode's end is promised
        assert client.spin_until(
            lambda: any(e.get("kind") == "non_finite_command" for e in client.events), 10, procs
        )
        stop(ctl, signal.SIGKILL)
        assert client.reset().success
        assert client.spin_until(
            lambda: sum(e["event"] == "end" for e in client.episodes) == 2, 30, [rec, sim, traj]
        )
        assert client.spin_until(lambda: any(e.get("kind") == "timeout" for e in client.events), 5)
        assert client.spin_until(
            lambda: (
                _mcap_holds(bag, b'"kind": "timeout"') and _mcap_holds(bag, b'"status": "aborted"')
            ),
            30,
            [rec],
        )
        seen["ends"] = [e for e in client.episodes if e["event"] == "end"]
    finally:
        client.close()
        stop(rec, signal.SIGKILL)  # hard kill: the bag must still open
        for p in (sim, traj, ctl):
            stop(p)
    return seen, bag


def test_an_invalid_parameter_at_run_time_is_refused_with_the_reason(faulty_stack):
    seen, _ = faulty_stack
    assert not seen["dr_level"].successful and "dr_level" in seen["dr_level"].reason
    assert not seen["vehicle"].successful and "no_such_vehicle" in seen["vehicle"].reason


def test_nan_commands_fail_the_episode_as_in_the_batched_rollouts(faulty_stack):
    """Reported and applied (issue 11: not replaced by the previous command)."""
    end = faulty_stack[0]["ends"][0]
    assert end["status"] == "failed" and end["faults"]["non_finite"] == 1
    assert end["failed_step"] == 5 and "non-finite command" in end["error"]


def test_a_dead_controller_aborts_the_episode_naming_the_topic(faulty_stack):
    end = faulty_stack[0]["ends"][1]
    assert end["status"] == "aborted" and f"{NS}/cmd_wrench" in end["error"]


def test_the_bag_of_a_hard_killed_recorder_still_opens_and_is_analysed(faulty_stack):
    from quad_eval.bag import read_bag
    from quad_eval.bag_metrics import analyze_bag

    _, bag = faulty_stack
    contents = read_bag(bag)
    assert not contents.clean and "not closed cleanly" in contents.warnings[0]
    episodes = [json.loads(m.data)["event"] for _, m in contents.get(f"{NS}/episode")]
    assert episodes == ["start", "end", "start", "end"]
    events = [json.loads(m.data)["kind"] for _, m in contents.get(f"{NS}/events")]
    assert "non_finite_command" in events and "timeout" in events
    assert len(contents.get(f"{NS}/odom")) >= 11
    result = analyze_bag(bag)
    assert [r["status"] for r in result.rows] == ["failed", "aborted"]
    assert any("aborted" in w for w in result.warnings)


def test_an_independent_mcap_reader_reads_the_unclosed_file_record_by_record(faulty_stack):
    mcap = next(faulty_stack[1].glob("*.mcap"))
    with open(mcap, "rb") as f:
        n = 0
        try:
            for _ in StreamReader(f).records:
                n += 1
        except Exception:  # the missing summary / footer of a killed writer
            pass
    assert n > 100


def test_node_dying_mid_run_is_reported_and_the_bag_keeps_everything(tmp_path):
    res = run_cli(
        "quad_eval.benchmark.cli",
        [
            "--controllers",
            "factory:pd_controller:make_crash",
            "--episodes",
            "1",
            "--steps",
            "50",
            "--timeout",
            "3",
            "--runs-dir",
            str(tmp_path),
            "--name",
            "r",
        ],
        new_domain(),
    )
    assert res.returncode == 1
    assert "node 'controller_node'" in res.stderr and "exited with code" in res.stderr
    from quad_eval.bag import read_bag

    contents = read_bag(tmp_path / "r" / "bag")
    assert contents.clean  # the recorder was stopped, not killed: a clean close
    odom = contents.get(f"{NS}/odom")
    assert len(odom) >= 20  # the states before the crash (0.2 s = 10 control steps)
    assert contents.get(f"{NS}/cmd_wrench")


def test_startup_errors_are_clear(tmp_path):
    """Each node refuses bad parameters with exit code 2 and the reason in its log (the
    benchmark's own bad options: tests/quad_eval/test_benchmark_cli.py, in-process)."""
    domain = new_domain()
    logs = tmp_path / "logs"
    cases = {
        "vehicle": ("quad_sim.ros.sim_node", {"vehicle": "no_such_vehicle"}, "no_such_vehicle"),
        "param": ("quad_sim.ros.sim_node", {"bogus_parameter": 3}, "unknown parameter"),
        "range": ("quad_sim.ros.sim_node", {"dr_level": 3.0}, "dr_level"),
        "gains": ("quad_gc.ros.gc_node", {"gains": "NO-SUCH-GAINS"}, "NO-SUCH-GAINS"),
        "policy": ("quad_rl.ros.policy_node", {"policy": "/nonexistent/policy.pt"}, "policy.pt"),
    }
    procs = {k: start_node(m, p, domain, logs, k) for k, (m, p, _) in cases.items()}
    for key, proc in procs.items():
        assert proc.wait(120) == 2, key
        text = (logs / f"{key}.log").read_text()
        assert "ERROR" in text and cases[key][2] in text, text
