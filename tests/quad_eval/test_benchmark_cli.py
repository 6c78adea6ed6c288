"""The benchmark's checks before anything starts, its episode deadline, the domain lease and
the child-process hooks (issue 11). No ROS node is started here."""

import os
import signal
import subprocess
import sys
import time

import pytest

from quad_eval.benchmark import cli as benchmark_cli
from quad_eval.benchmark.cli import build_parser
from quad_eval.benchmark.orchestration import episode_deadline
from quad_eval.run_isolation import DomainLease, child_preexec, owner_alive


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--task", "spiral"], "--task"),
        (["--task", "ball-99"], "--task"),
        (["--seed", "-1"], "--seed"),
        (["--seed", str(2**64)], "--seed"),
        (["--steps", "0"], "--steps"),
        (["--dr-level", "5"], "--dr-level"),
        (["--dr-level", "nan"], "--dr-level"),
        (["--timeout", "0"], "--timeout"),
        (["--timeout", "inf"], "--timeout"),
        (["--episodes", "0"], "--episodes"),
        (["--episodes", "10000000"], "--episodes"),
        (["--episodes", "1000000000000"], "--episodes"),
        (["--first-episode", "-3"], "--first-episode"),
        (["--max-dropped", "2"], "--max-dropped"),
        (["--domain-id", "999"], "--domain-id"),
        (["--namespace", "quad"], "--namespace"),
        (["--name", "a/b"], "--name"),
        (["--vehicle", "no_such_vehicle"], "no_such_vehicle"),
        (["--controllers", "gc:NOPE"], "no gain set named 'NOPE'"),
    ],
)
def test_bad_options_fail_in_one_line_before_anything_starts(tmp_path, capsys, argv, needle):
    code = benchmark_cli.main(
        argv + ["--runs-dir", str(tmp_path / "runs"), "--name", "r"]
        if "--name" not in argv
        else argv + ["--runs-dir", str(tmp_path / "runs")]
    )
    err = capsys.readouterr().err.strip()
    assert code == 1
    assert len(err.splitlines()) == 1 and needle in err and err.startswith("benchmark: ERROR")
    assert not (tmp_path / "runs").exists()  # no run directory blocks the name


def test_existing_bag_is_refused_before_anything_starts(tmp_path, capsys):
    (tmp_path / "r" / "bag").mkdir(parents=True)
    code = benchmark_cli.main(["--runs-dir", str(tmp_path), "--name", "r", "--controllers", "gc"])
    assert code == 1 and "exists already" in capsys.readouterr().err


def test_a_runs_dir_that_is_a_file_or_unwritable_is_one_line(tmp_path, capsys):
    """Issue 26: both were tracebacks after the checks, when the run folder was made."""
    afile = tmp_path / "afile"
    afile.write_text("")
    for runs, needle in (
        (afile, f"--runs-dir '{afile}' is a file, not a folder"),
        (afile / "below", "cannot write the run folder"),
    ):
        code = benchmark_cli.main(
            ["--runs-dir", str(runs), "--name", "r", "--controllers", "gc", "--episodes", "1"]
        )
        err = capsys.readouterr().err.strip()
        assert code == 1 and len(err.splitlines()) == 1 and needle in err, err


def test_episode_deadline_allows_every_step_its_timeout():
    p = build_parser()
    args = p.parse_args(["--steps", "50", "--timeout", "3"])
    # a controller answering each of the 50 steps in 2.9 s (within --timeout) needs 145 s
    assert episode_deadline(args) >= 50 * 3
    assert episode_deadline(p.parse_args(["--episode-timeout", "7"])) == 7
    rt = p.parse_args(["--clock", "realtime", "--steps", "500"])
    assert episode_deadline(rt) >= 500 * 0.02


def test_domain_leases_are_exclusive_and_released(tmp_path):
    a = DomainLease.acquire(tmp_path, candidates=range(150, 153), start=0)
    b = DomainLease.acquire(tmp_path, candidates=range(150, 153), start=0)
    assert a.domain_id != b.domain_id
    # another process cannot take a held id (flock is per open file, held until close/exit)
    code = (
        "from quad_eval.run_isolation import DomainLease; import sys;"
        f"l = DomainLease.acquire({str(tmp_path)!r}, candidates=range(150, 152), start=0)"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=os.environ.copy()
    )
    assert res.returncode == 1 and "no free ROS domain id" in res.stderr
    a.release()
    c = DomainLease.acquire(tmp_path, candidates=range(150, 153), start=0)
    assert c.domain_id == a.domain_id
    b.release()
    c.release()


def test_child_dies_with_its_parent(tmp_path):
    """The preexec hook (process group + PR_SET_PDEATHSIG) and the owner heartbeat."""
    script = (
        "import subprocess, sys, time\n"
        "from quad_eval.run_isolation import child_preexec\n"
        "import os\n"
        "p = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'],"
        " preexec_fn=child_preexec(os.getpid()))\n"
        f"open({str(tmp_path / 'pid')!r}, 'w').write(str(p.pid))\n"
        "time.sleep(60)\n"
    )
    parent = subprocess.Popen([sys.executable, "-c", script], env=os.environ.copy())
    pidfile = tmp_path / "pid"
    deadline = time.monotonic() + 30
    while not pidfile.exists() or not pidfile.read_text():
        assert time.monotonic() < deadline
        time.sleep(0.05)
    child = int(pidfile.read_text())
    assert os.getpgid(child) == child  # its own process group
    assert owner_alive(parent.pid)
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    assert not owner_alive(parent.pid)
    deadline = time.monotonic() + 10
    while owner_alive(child):
        assert time.monotonic() < deadline, "the child outlived its kill -9ed parent"
        time.sleep(0.05)
    assert child_preexec  # imported for the hook under test
