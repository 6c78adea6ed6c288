"""Issue 26, the pure side of the benchmark's reliability: which episodes that ran a bag lacks
(benchmark and analyze), when a lagging recorder has caught up, stale commands, the node named
for a silent lockstep step, the real-time failure line without latency samples, a reused run
folder, the domain lock file and the nodes' DDS environment. No ROS node is started here."""

import os
import stat
from pathlib import Path

import pytest

from quad_eval.bag_metrics import BagResult
from quad_eval.bag_report import lost_episodes, without_lost
from quad_eval.benchmark import cli as benchmark_cli
from quad_eval.benchmark.orchestration import abort_reason, recorder_lag, stale_commands
from quad_eval.benchmark.report import dropped_failures
from quad_eval.run_isolation import DomainLease, default_lock_dir, node_environment

BAG = Path("/runs/r/bag")


def _row(eid, status, label="gc", index=None):
    return {
        "episode_id": eid,
        "label": label,
        "index": eid if index is None else index,
        "status": status,
    }


def _result(rows, warnings=()):
    return BagResult(BAG, {}, [], rows, {}, list(warnings))


def _end(eid, status="completed", label="gc", end_ns=None):
    return {
        "episode_id": eid,
        "status": status,
        "label": label,
        "index": eid,
        "end_ns": 1000 * (eid + 1) if end_ns is None else end_ns,
    }


def test_every_episode_that_ran_must_be_whole_in_the_bag():
    # the frozen-recorder case: episode 1 lost odometry, episode 2 is not in the bag at all
    lacking = (
        f"bag '{BAG}': episode 1 (gc, index 1) lacks the odometry of 40 control steps "
        "(first: 3): the recording lost messages — not scored"
    )
    res = _result([_row(0, "completed"), _row(1, "incomplete_recording")], [lacking, "other"])
    ran = [_end(0), _end(1), _end(2)]
    lost = lost_episodes(res, ran)
    assert len(lost) == 2
    assert lost[0].startswith(f"bag '{BAG}': episode 1 (gc, index 1) ran but the bag lacks")
    assert lost[1].startswith(
        f"bag '{BAG}': episode 2 (gc, index 2) ran (completed) but is missing from the bag"
    )
    assert without_lost(res.warnings, lost) == ["other"]  # one line per lost episode
    # an end event the bag lost: the benchmark saw it completed, the bag holds no end
    assert "holds it as incomplete" in lost_episodes(_result([_row(0, "incomplete")]), [_end(0)])[0]
    # an expected episode without a start event is already an error of the bag: named once
    missing = {"episode_id": "", "label": "gc", "index": 2, "status": "missing"}
    assert len(lost_episodes(_result(res.rows + [missing]), ran)) == 1
    # a corrupt episode is already an error of the bag (not named twice), a whole one is fine
    assert (
        lost_episodes(
            _result([_row(0, "corrupt"), _row(1, "failed")]), [_end(0), _end(1, "failed")]
        )
        == []
    )


def test_analyze_names_the_episodes_the_bag_shows_were_lost():
    rows = [
        _row(0, "completed"),
        _row(2, "incomplete"),
        _row(3, "incomplete_recording"),
        _row(4, "incomplete"),
    ]
    lost = lost_episodes(_result(rows))
    assert len(lost) == 3
    assert "episode 1 is missing" in lost[0]
    assert "episode 2 (gc, index 2) has no end event although a later episode" in lost[1]
    assert "episode 3 (gc, index 3) lacks part of its odometry" in lost[2]
    # the last episode without an end was cut (an interrupted run), not lost: not an error
    assert not any("episode 4" in line for line in lost)
    assert lost_episodes(_result([_row(5, "completed"), _row(6, "aborted")])) == []


def test_the_recorder_has_caught_up_only_with_the_last_message_of_the_last_episode():
    ends = {0: _end(0), 1: _end(1, end_ns=5000)}
    assert recorder_lag({"last_end_id": -1, "odom_ns": -1}, {}) is None
    assert "end event of episode 1 of gc" in recorder_lag({"last_end_id": 0, "odom_ns": 9000}, ends)
    assert "last odometry of episode 1 of gc (stamp 5000 ns)" in recorder_lag(
        {"last_end_id": 1, "odom_ns": 4980}, ends
    )
    assert recorder_lag({"last_end_id": 1, "odom_ns": 5000}, ends) is None


def test_stale_commands_fail_a_lockstep_episode():
    end = _end(0) | {"faults": {"stale": 998, "non_finite": 0}}
    assert "998 stale commands" in stale_commands(end, lockstep=True)
    assert stale_commands(end, lockstep=False) is None  # real time: before-episode commands
    assert stale_commands(_end(0) | {"faults": {"stale": 0}}, lockstep=True) is None


def test_the_silent_node_is_named_not_guessed():
    end = _end(3, "aborted", end_ns=7000) | {
        "error": "no command on /quad/cmd_wrench for control step 3 within 1.0 s (controller "
        "silent or dead?)"
    }
    frozen_reference = abort_reason(end, 6980, "trajectory_node", "gc_node")
    assert "trajectory_node silent or dead?" in frozen_reference
    assert "controller silent" not in frozen_reference
    assert "(gc_node silent or dead?)" in abort_reason(end, 7000, "trajectory_node", "gc_node")


def test_no_latency_samples_is_said_not_zero():
    timing = [
        {
            "label": "gc",
            "dropped_commands": 9,
            "control_steps": 10,
            "dropped_fraction": 0.9,
            "latency_p99_ms": None,
        }
    ]
    (line,) = dropped_failures(timing, 0.01)
    assert "no latency samples" in line and "0.0 ms" not in line
    (line,) = dropped_failures([timing[0] | {"latency_p99_ms": 31.25}], 0.01)
    assert "latency p99 31.2 ms" in line
    assert dropped_failures(timing, 0.95) == []


def test_a_run_folder_without_a_bag_is_not_reused(tmp_path, capsys):
    run = tmp_path / "r"
    run.mkdir()
    (run / "metrics.csv").write_text("keep me\n")
    code = benchmark_cli.main(["--runs-dir", str(tmp_path), "--name", "r", "--controllers", "gc"])
    err = capsys.readouterr().err
    assert code == 1 and "exists already and is not empty" in err and len(err.splitlines()) == 1
    assert (run / "metrics.csv").read_text() == "keep me\n"


def test_the_domain_lock_never_follows_a_link_nor_truncates_a_file_it_did_not_make(tmp_path):
    locks = tmp_path / "locks"
    locks.mkdir(mode=0o755)
    victim = tmp_path / "victim"
    victim.write_text("precious\n")
    (locks / "domain-150.lock").symlink_to(victim)
    with pytest.raises(RuntimeError, match="symbolic link"):
        DomainLease.acquire(locks, candidates=[150], start=0)
    assert victim.read_text() == "precious\n"
    assert stat.S_IMODE(os.stat(locks).st_mode) == 0o700  # made private
    # an existing lock file (a previous run's) is locked as it is: not truncated
    (locks / "domain-151.lock").write_text("1234567\n")
    lease = DomainLease.acquire(locks, candidates=[151], start=0)
    assert lease.domain_id == 151 and (locks / "domain-151.lock").read_text() == "1234567\n"
    lease.release()
    # a fresh one is created (mode 0600) with the holder's pid
    lease = DomainLease.acquire(locks, candidates=[152], start=0)
    path = locks / "domain-152.lock"
    assert path.read_text() == f"{os.getpid()}\n"
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o600
    lease.release()
    # a lock directory that is a link is refused
    (tmp_path / "linked").symlink_to(locks)
    with pytest.raises(RuntimeError, match="symbolic link"):
        DomainLease.acquire(tmp_path / "linked", candidates=[153], start=0)


def test_the_default_lock_directory_is_per_user_and_private(monkeypatch, tmp_path):
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path))
    monkeypatch.delenv("QUAD_BENCH_LOCK_DIR", raising=False)
    assert default_lock_dir() == tmp_path / f"quad_bench_domains-{os.getuid()}"
    lease = DomainLease.acquire(candidates=[154], start=0)
    assert lease.path.parent == default_lock_dir()
    assert stat.S_IMODE(os.stat(default_lock_dir()).st_mode) == 0o700
    lease.release()


def test_node_environment_keeps_discovery_local_and_dds_on_loopback(tmp_path):
    env = node_environment({"PATH": "/bin"}, tmp_path)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    xml = Path(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).read_text()
    assert "<address>127.0.0.1</address>" in xml and "<type>SHM</type>" in xml
    assert "<useBuiltinTransports>false</useBuiltinTransports>" in xml
    # what the user chose is kept
    mine = node_environment(
        {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "FASTDDS_DEFAULT_PROFILES_FILE": "/my.xml"},
        tmp_path / "x",
    )
    assert mine["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    assert "FASTRTPS_DEFAULT_PROFILES_FILE" not in mine and not (tmp_path / "x").exists()


def test_ctrl_c_inside_a_native_call_unwinds_as_an_interrupt_not_a_node_error():
    """A KeyboardInterrupt raised while pybind11 converts a callback's arguments reaches the
    executor's caller as RuntimeError: after the SIGINT handler ran it is the interrupt (exit
    130, 'interrupted'); without it, the same error is a node's failure, in one line."""
    from quad_eval.benchmark import INTERRUPTED, BenchmarkError, raise_interrupt
    from quad_eval.ros.orchestrator import Orchestrator

    class Executor:
        def spin_once(self, timeout_sec):
            raise RuntimeError("Unable to convert call argument '0' to Python object")

    orch = object.__new__(Orchestrator)
    orch.executor = Executor()
    INTERRUPTED.clear()
    with pytest.raises(BenchmarkError, match="raised RuntimeError: Unable to convert"):
        orch.spin_once(0.0)
    with pytest.raises(KeyboardInterrupt):
        raise_interrupt(2, None)
    try:
        with pytest.raises(KeyboardInterrupt):
            orch.spin_once(0.0)
    finally:
        INTERRUPTED.clear()
