"""Tuning across machines on a real database (issue 11): a PostgreSQL server started for the
test (initdb in a temporary folder, loopback port, as the unprivileged `postgres` user when run
as root), two tune_gc processes on one study as two machines would run them, one of them
`kill -9`ed mid-batch: the trials are shared, and none is lost (the killed worker's RUNNING
trials go stale, the survivor marks them FAIL and completes a retry of each with the same
gains, and the study reaches its total of COMPLETE trials).

Needs Debian's `postgresql` package (initdb, pg_ctl; .ci/run installs it) and psycopg2-binary
(requirements.lock); skipped, saying which is missing, without them."""

import glob
import os
import pwd
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


def _pg_binary(name: str) -> str | None:
    found = shutil.which(name)
    if found:
        return found
    matches = sorted(glob.glob(f"/usr/lib/postgresql/*/bin/{name}"))
    return matches[-1] if matches else None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def postgres_url():
    initdb, pg_ctl = _pg_binary("initdb"), _pg_binary("pg_ctl")
    if not initdb or not pg_ctl:
        pytest.skip(
            "PostgreSQL server binaries (initdb, pg_ctl) not found: "
            "apt-get install postgresql (.ci/run does)"
        )
    psycopg2 = pytest.importorskip(
        "psycopg2", reason="psycopg2-binary (requirements.lock) is not installed"
    )
    base = Path(tempfile.mkdtemp(prefix="quad-pg-"))
    as_user = []
    if os.geteuid() == 0:  # initdb and postgres refuse to run as root
        try:
            pw = pwd.getpwnam("postgres")
        except KeyError:
            pytest.skip("running as root without a 'postgres' user to run the server as")
        os.chown(base, pw.pw_uid, pw.pw_gid)
        as_user = ["runuser", "-u", "postgres", "--"]
    data, log, port = base / "data", base / "server.log", _free_port()
    subprocess.run(
        as_user
        + [initdb, "-D", str(data), "-U", "postgres", "--auth=trust", "-E", "UTF8", "--no-sync"],
        check=True,
        capture_output=True,
    )
    subprocess.run(
        as_user
        + [
            pg_ctl,
            "-D",
            str(data),
            "-l",
            str(log),
            "-w",
            "-t",
            "60",
            "-o",
            f"-p {port} -c listen_addresses=127.0.0.1 -k {base}",
            "start",
        ],
        check=True,
        capture_output=True,
    )
    try:
        con = psycopg2.connect(host="127.0.0.1", port=port, user="postgres", dbname="postgres")
        con.autocommit = True
        con.cursor().execute("CREATE DATABASE optuna")
        con.close()
        yield f"postgresql+psycopg2://postgres@127.0.0.1:{port}/optuna"
    finally:
        subprocess.run(
            as_user + [pg_ctl, "-D", str(data), "-m", "immediate", "-w", "stop"],
            capture_output=True,
        )
        shutil.rmtree(base, ignore_errors=True)


def _worker(url: str, index: int, trials: int) -> subprocess.Popen:
    env = dict(os.environ, OMP_NUM_THREADS="1")
    cmd = [
        sys.executable,
        "-m",
        "training.tune_gc",
        "--storage",
        url,
        "--study",
        "shared",
        "--trials",
        str(trials),
        "--episodes",
        "32",
        "--steps",
        "60",
        "--batch",
        "3",
        "--worker-index",
        str(index),
        "--heartbeat",
        "1",
        "--eval-episodes",
        "0",
        "--val-episodes",
        "4",
        "--val-top-k",
        "2",
        "--no-progress",
        "--out",
        str(Path(tempfile.gettempdir()) / f"quad-pg-gains-{os.getpid()}-{index}.yaml"),
    ]
    return subprocess.Popen(
        cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )


def test_two_workers_share_one_postgres_study_and_a_killed_one_loses_no_trial(postgres_url):
    import optuna
    from optuna.storages import RetryFailedTrialCallback
    from optuna.trial import TrialState

    trials = 24
    a, b = _worker(postgres_url, 0, trials), None
    try:
        # kill worker 0 in the middle of a batch: it has told some trials and holds RUNNING
        # ones. Worker 1 joins once worker 0 has begun its trials (so that it cannot take the
        # whole study while worker 0 starts up); from then on worker 0 is looked at only while
        # SIGSTOPped, so the RUNNING trials seen are the ones it dies with, and however fast its
        # batches are it cannot finish between two looks.
        def worker0():
            try:
                study = optuna.load_study(study_name="shared", storage=postgres_url)
            except KeyError:  # the study does not exist yet
                return []
            return [t for t in study.get_trials(deepcopy=False) if t.user_attrs.get("worker") == 0]

        deadline = time.monotonic() + 300
        while True:
            assert a.poll() is None, a.stdout.read()
            assert time.monotonic() < deadline, "worker 0 never had a trial running"
            if b is None:
                if worker0():
                    b = _worker(postgres_url, 1, trials)
            else:
                a.send_signal(signal.SIGSTOP)
                mine = worker0()
                if any(t.state == TrialState.COMPLETE for t in mine) and any(
                    t.state == TrialState.RUNNING for t in mine
                ):
                    break
                a.send_signal(signal.SIGCONT)
            time.sleep(0.05)
        a.send_signal(signal.SIGKILL)
        a.wait(30)
        out, _ = b.communicate(timeout=400)
        assert b.returncode == 0, out
    finally:
        for p in (a, b):
            if p is not None and p.poll() is None:
                p.kill()
    study = optuna.load_study(study_name="shared", storage=postgres_url)
    all_trials = study.get_trials(deepcopy=False)
    complete = [t for t in all_trials if t.state == TrialState.COMPLETE]
    failed = [t for t in all_trials if t.state == TrialState.FAIL]
    assert not [t for t in all_trials if t.state in (TrialState.RUNNING, TrialState.WAITING)]
    assert len(complete) == trials  # the study reached its total
    # shared: both workers completed trials of the one study
    assert {t.user_attrs.get("worker") for t in complete} == {0, 1}
    # none lost: every trial the killed worker left running was retried with its gains
    assert failed, "the killed worker left no RUNNING trial behind"
    retried = {RetryFailedTrialCallback.retried_trial_number(c): c for c in complete}
    for f in failed:
        assert f.number in retried, f"trial {f.number} of the killed worker was not retried"
        assert retried[f.number].params == f.params
    assert "chosen trial" in out
