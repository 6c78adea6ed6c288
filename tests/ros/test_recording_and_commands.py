"""Issue 26 through the node stack: a frozen recorder is drained before it is stopped (no
episode lost), one frozen past --drain-timeout fails the run naming the lost episodes, a
foreign `cmd_wrench` publisher is refused and named, a frozen trajectory node is named as the
silent one. Every ERROR line is printed once."""

import csv
import os
import signal
import subprocess
import threading

import pytest
from ros_helpers import Client, new_domain, popen_benchmark

pytestmark = pytest.mark.ros
NS = "/quad"
ARGS = ["--controllers", "factory:pd_controller:make", "--steps", "100", "--no-report"]


def _node_pid(run_dir, module: str) -> int:
    out = subprocess.run(["ps", "-eww", "-o", "pid=,args="], capture_output=True, text=True).stdout
    (pid,) = [
        int(line.split()[0])
        for line in out.splitlines()
        if str(run_dir) in line and f"-m {module} " in line
    ]
    return pid


def _resume(pid: int):
    try:
        os.kill(pid, signal.SIGCONT)
    except ProcessLookupError:  # stopped by the benchmark already
        pass


def _run_and_signal(args, domain, run_dir, module, on_line, sig, cont_on=None):
    """Run the benchmark; send `sig` to node `module` once a progress line starts with
    `on_line`, SIGCONT once a line contains `cont_on`; returns (code, stderr, stdout)."""
    proc = popen_benchmark(args, domain)
    lines, pid = [], None
    try:
        for line in proc.stderr:
            lines.append(line)
            if pid is None and line.startswith(on_line):
                pid = _node_pid(run_dir, module)
                os.kill(pid, sig)
            if cont_on is not None and pid is not None and cont_on in line:
                _resume(pid)
        out, err = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            proc.kill()
        if pid is not None:
            _resume(pid)
    assert pid is not None, "".join(lines)
    return proc.returncode, "".join(lines) + err, out


def _errors_once(err: str):
    errors = [line for line in err.splitlines() if "ERROR" in line]
    assert errors and len(errors) == len(set(errors)), err
    return errors


def test_a_frozen_recorder_is_drained_before_it_is_stopped(tmp_path):
    run_dir = tmp_path / "d"
    proc = popen_benchmark(
        ARGS + ["--episodes", "3", "--runs-dir", str(tmp_path), "--name", "d"], new_domain()
    )
    lines, pid, timer = [], None, None
    try:
        for line in proc.stderr:
            lines.append(line)
            if pid is None and line.startswith("[1/3]"):
                pid = _node_pid(run_dir, "quad_eval.ros.recorder_node")
                os.kill(pid, signal.SIGSTOP)  # frozen while episodes 1 and 2 run, then resumed
                timer = threading.Timer(4.0, os.kill, (pid, signal.SIGCONT))
                timer.start()
        out, err = proc.communicate(timeout=300)
    finally:
        if timer is not None:
            timer.join()
        if proc.poll() is None:
            proc.kill()
    err = "".join(lines) + err
    assert proc.returncode == 0, err
    rows = list(csv.DictReader(open(run_dir / "metrics.csv")))
    assert [(r["index"], r["status"]) for r in rows] == [
        ("0", "completed"),
        ("1", "completed"),
        ("2", "completed"),
    ], err
    from quad_eval.bag import read_bag

    assert read_bag(run_dir / "bag").clean


def test_a_recorder_frozen_past_the_drain_timeout_fails_naming_the_lost_episodes(tmp_path):
    run_dir = tmp_path / "f"
    code, err, _ = _run_and_signal(
        ARGS
        + ["--episodes", "3", "--drain-timeout", "2", "--runs-dir", str(tmp_path), "--name", "f"],
        new_domain(),
        run_dir,
        "quad_eval.ros.recorder_node",
        "[1/3]",
        signal.SIGSTOP,
    )
    assert code == 1, err
    errors = _errors_once(err)
    assert any("--drain-timeout" in e for e in errors), err
    for index in (1, 2):  # lost whole (bag_metrics: no start event) or in part (lost_episodes)
        assert any(
            f"index {index}) ran" in e or f"episode {index} of make: missing" in e for e in errors
        ), err


def test_a_foreign_command_publisher_is_refused_and_named(tmp_path):
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry

    from quad_sim.ros.qos import COMMAND_QOS, STATE_QOS

    domain = new_domain()
    client = Client(domain)
    intruder = client.node.create_publisher(WrenchStamped, "cmd_wrench", COMMAND_QOS)

    def answer(msg):  # zero thrust for every state, stamped as the state: a "valid" answer
        cmd = WrenchStamped()
        cmd.header = msg.header
        intruder.publish(cmd)

    client.node.create_subscription(Odometry, "odom", answer, STATE_QOS)
    proc = popen_benchmark(
        ARGS
        + [
            "--episodes",
            "2",
            "--domain-id",
            str(domain),
            "--runs-dir",
            str(tmp_path),
            "--name",
            "x",
        ],
        domain,
    )
    try:
        client.spin_until(lambda: proc.poll() is not None, 300)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
        client.close()
    assert proc.returncode == 1, err
    errors = _errors_once(err)
    assert any(
        "foreign publisher on /quad/cmd_wrench: /quad/test_client" in e
        or ("stale commands" in e and "/quad/test_client" in e)
        for e in errors
    ), err


def test_a_frozen_trajectory_node_is_named_as_the_silent_one(tmp_path):
    run_dir = tmp_path / "t"
    code, err, _ = _run_and_signal(
        ARGS + ["--episodes", "2", "--timeout", "1", "--runs-dir", str(tmp_path), "--name", "t"],
        new_domain(),
        run_dir,
        "quad_sim.ros.trajectory_node",
        "[1/2]",
        signal.SIGSTOP,
        cont_on="aborted",
    )
    assert code == 1, err
    (abort,) = [e for e in _errors_once(err) if "aborted" in e]
    assert "trajectory_node silent or dead?" in abort and "controller silent" not in abort, err
