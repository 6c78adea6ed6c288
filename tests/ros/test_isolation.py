"""Runs isolated from each other and children that die with their parent (issue 11): two
benchmarks at once with default settings give the metrics of a solo run, so do two runs on one
explicit domain in different namespaces (/clock included); a second simulator on the same
domain and namespace is an error; `kill -9` of the benchmark leaves no node behind and the bag
closed; SIGINT still writes metrics.csv and summary.md; real time measures jitter and
latency, and a slow controller fails; a NaN command is scored as offline; an in-process
controller's exception is one line."""

import csv
import json
import os
import signal
import subprocess
import time

import pytest
import torch
from ros_helpers import new_domain, popen_benchmark, run_cli

pytestmark = pytest.mark.ros
NS = "/quad"
ARGS = [
    "--controllers",
    "factory:pd_controller:make",
    "--episodes",
    "2",
    "--steps",
    "40",
    "--no-report",
    "--quiet",
]


def _rewards(run_dir):
    with open(run_dir / "metrics.csv") as f:
        return [(int(r["index"]), float(r["reward"])) for r in csv.DictReader(f)]


def _meta(run_dir):
    from quad_eval.bag import read_bag

    return json.loads(read_bag(run_dir / "bag").custom_data["quad_bench_run"])


def test_parallel_benchmarks_are_isolated_and_match_a_solo_run(tmp_path):
    domain = new_domain()  # both runs inherit the same ROS_DOMAIN_ID, as a user's would
    runs = tmp_path / "runs"
    pairs = {
        "default": [ARGS + ["--name", "a"], ARGS + ["--name", "b"]],
        # one explicit domain, two namespaces: /clock must not be shared either
        "namespaces": [
            ARGS + ["--name", "c", "--domain-id", str(domain), "--namespace", "/q1"],
            ARGS + ["--name", "d", "--domain-id", str(domain), "--namespace", "/q2"],
        ],
    }
    for argvs in pairs.values():
        procs = [popen_benchmark(a + ["--runs-dir", str(runs)], domain) for a in argvs]
        outs = [p.communicate(timeout=400) for p in procs]
        for p, (out, err) in zip(procs, outs, strict=True):
            assert p.returncode == 0, out + err
    solo = run_cli(
        "quad_eval.benchmark.cli", ARGS + ["--name", "solo", "--runs-dir", str(runs)], domain
    )
    assert solo.returncode == 0, solo.stdout + solo.stderr
    expected = _rewards(runs / "solo")
    assert [i for i, _ in expected] == [0, 1]
    for name in "abcd":
        got = _rewards(runs / name)
        assert [i for i, _ in got] == [0, 1], name
        for (_, x), (_, y) in zip(got, expected, strict=True):
            assert abs(x - y) <= 1e-9 * abs(y), (name, got, expected)
    assert _meta(runs / "a")["ros_domain_id"] != _meta(runs / "b")["ros_domain_id"]
    assert _meta(runs / "c")["clock_topic"] == "/q1/clock"


def test_second_simulator_on_the_same_domain_and_namespace_is_an_error(tmp_path):
    domain = new_domain()
    args = [
        "--controllers",
        "factory:pd_controller:make",
        "--episodes",
        "3",
        "--steps",
        "100",
        "--no-report",
        "--quiet",
        "--domain-id",
        str(domain),
        "--runs-dir",
        str(tmp_path),
    ]
    procs = [popen_benchmark(args + ["--name", n], domain) for n in ("x", "y")]
    outs = [p.communicate(timeout=400) for p in procs]
    codes = [p.returncode for p in procs]
    errs = "".join(e for _, e in outs)
    assert 1 in codes, (codes, errs)
    assert "another run shares this ROS domain" in errs or "foreign episode event" in errs, errs


def _children_of(run_dir) -> list[int]:
    out = subprocess.run(
        ["ps", "-eww", "-o", "pid=,args="], capture_output=True, text=True
    ).stdout  # -ww: full command lines, not cut at 80 columns
    return [
        int(line.split()[0])
        for line in out.splitlines()
        if str(run_dir) in line and "--params-file" in line
    ]


def _wait_for(predicate, timeout):
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.2)
    return True


def _long_pd_run(tmp_path, name: str, steps: int):
    """A benchmark of 50 PD-controller episodes of STEPS steps into tmp_path/NAME, started as a
    watched process for a test to interrupt."""
    pd = ["--controllers", "factory:pd_controller:make", "--episodes", "50"]
    return popen_benchmark(
        [*pd, "--steps", str(steps), "--runs-dir", str(tmp_path), "--name", name], new_domain()
    )


def test_kill9_of_the_benchmark_leaves_no_node_and_a_closed_bag(tmp_path):
    from quad_eval.bag import read_bag
    from quad_eval.bag_metrics import analyze_bag

    run_dir = tmp_path / "k"
    proc = _long_pd_run(tmp_path, "k", 100)
    try:
        # wait until the first episode has ended (its end event is flushed to the bag)
        assert _wait_for(
            lambda: (
                b'"event": "end"'
                in b"".join(f.read_bytes() for f in (run_dir / "bag").glob("*.mcap"))
                if (run_dir / "bag").is_dir()
                else False
            ),
            180,
        ), proc.stderr.read()
        assert _children_of(run_dir)
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
        assert _wait_for(lambda: not _children_of(run_dir), 30), _children_of(run_dir)
    finally:
        for pid in _children_of(run_dir):
            os.kill(pid, signal.SIGKILL)
    contents = read_bag(run_dir / "bag")
    assert contents.clean  # the recorder was told to stop, and closed its bag
    result = analyze_bag(run_dir / "bag")
    assert sum(r["status"] == "completed" for r in result.rows) >= 1


def test_sigint_keeps_and_reports_what_was_recorded(tmp_path):
    run_dir = tmp_path / "s"
    proc = _long_pd_run(tmp_path, "s", 60)
    lines = []
    for line in proc.stderr:
        lines.append(line)
        if line.startswith("[2/"):
            break
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    err = "".join(lines) + err
    assert proc.returncode == 130, err
    assert "interrupted" in err and str(run_dir / "bag") in out + err
    rows = list(csv.DictReader(open(run_dir / "metrics.csv")))
    assert sum(r["status"] == "completed" for r in rows) >= 2
    assert (run_dir / "summary.md").is_file()


def test_realtime_measures_jitter_and_latency_and_fails_a_slow_controller(tmp_path):
    """One real-time run of two controllers: the PD controller's episode completes with its
    jitter and latency measured, and the one that takes 45 ms per 20 ms control period drops
    commands, which fails the run (more than --max-dropped)."""
    from quad_eval.bag import read_bag

    res = run_cli(
        "quad_eval.benchmark.cli",
        [
            "--controllers",
            "factory:pd_controller:make,factory:pd_controller:make_slow",
            "--episodes",
            "1",
            "--steps",
            "150",
            "--clock",
            "realtime",
            "--runs-dir",
            str(tmp_path),
            "--name",
            "rt",
            "--no-report",
            "--max-dropped",
            "0.2",
        ],
        new_domain(),
    )
    assert res.returncode == 1, res.stdout + res.stderr
    assert "commands dropped in real time" in res.stderr and "--max-dropped" in res.stderr
    assert "dropped commands" in res.stdout and "latency p99" in res.stdout
    rows = list(csv.DictReader(open(tmp_path / "rt" / "metrics.csv")))
    (slow,) = [r for r in rows if "slow" in r["label"]]
    assert int(slow["dropped_commands"]) > 30 and float(slow["latency_p99_ms"]) > 20
    contents = read_bag(tmp_path / "rt" / "bag", topics=[f"{NS}/episode", "/clock"])
    ends = [
        json.loads(m.data)
        for _, m in contents.get(f"{NS}/episode")
        if json.loads(m.data)["event"] == "end"
    ]
    # 3 s of wall time: once (1 in ~8 full-suite runs) no command reached the simulator during
    # a 1 s episode, so the episode is long enough that late discovery cannot hide the loop.
    pd = ends[0]
    assert pd["status"] == "completed" and pd["steps_done"] == 150
    timing = pd["timing"]
    assert timing["jitter_ms"]["count"] == 299 and timing["latency_ms"]["count"] >= 40
    assert timing["dropped_commands"] <= 30
    assert not contents.get("/clock")  # wall time: no /clock in real time


def test_nan_command_is_scored_as_offline(tmp_path):
    from pd_controller import make_nan

    from quad_eval.evaluation import Condition, evaluate
    from quad_sim.vehicles import QUADROTOR

    res = run_cli(
        "quad_eval.benchmark.cli",
        [
            "--controllers",
            "factory:pd_controller:make_nan",
            "--episodes",
            "1",
            "--steps",
            "30",
            "--runs-dir",
            str(tmp_path),
            "--name",
            "n",
            "--no-report",
            "--single-process",
        ],  # the scoring is checked, not the processes
        new_domain(),
    )
    assert "non-finite command" in res.stderr, res.stderr
    (row,) = list(csv.DictReader(open(tmp_path / "n" / "metrics.csv")))
    offline = evaluate(
        make_nan(QUADROTOR, torch.float64),
        Condition(QUADROTOR, episodes=1, steps=30, dtype="float64"),
    ).metrics
    assert row["status"] == "failed" and row["failed"] == "True"
    assert float(row["reward"]) == pytest.approx(float(offline.reward[0]), rel=1e-9)
    assert float(row["reward"]) < 0  # not scored like hovering


def test_single_process_controller_exception_is_one_line(tmp_path):
    res = run_cli(
        "quad_eval.benchmark.cli",
        [
            "--controllers",
            "factory:pd_controller:make_crash",
            "--episodes",
            "1",
            "--steps",
            "30",
            "--single-process",
            "--runs-dir",
            str(tmp_path),
            "--name",
            "c",
            "--no-report",
        ],
        new_domain(),
    )
    assert res.returncode == 1, res.stderr
    assert "Traceback" not in res.stderr
    assert "raised RuntimeError: controller crashed on purpose" in res.stderr
    assert (tmp_path / "c" / "metrics.csv").is_file()
