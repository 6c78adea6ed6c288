"""One metrics.csv schema: the writer, and every command that writes a metrics.csv
(evaluate, analyze, benchmark with and without its report, experiments) writes exactly the
header quad_eval.metrics_csv.COLUMNS."""

import argparse
import csv

import pytest
import torch

from quad_eval.metrics import EpisodeMetrics
from quad_eval.metrics_csv import COLUMNS, offline_rows, write_metrics_csv
from tests.quad_eval.test_bag_integrity import write_run_bag  # a synthetic recorder-like bag


def header(path) -> list[str]:
    with open(path, newline="") as f:
        return next(csv.reader(f))


def rows(path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_the_writer_writes_the_columns_in_order_and_refuses_others(tmp_path):
    m = EpisodeMetrics(
        reward=torch.tensor([12.5, -100.0]),
        pos_rmse=torch.tensor([0.1, 2.0]),
        yaw_rmse=torch.tensor([0.01, 0.5]),
        failed=torch.tensor([False, True]),
    )
    path = write_metrics_csv(
        offline_rows(
            m,
            run="r",
            label="gc",
            vehicle="quadrotor",
            task="hover",
            seed=3,
            indices=[7, 8],
            purpose="eval",
            dynamics="simple",
            dr_level=0.2,
        ),
        tmp_path / "metrics.csv",
    )
    assert header(path) == list(COLUMNS)
    a, b = rows(path)
    assert (a["index"], a["status"], a["failed"], float(a["reward"])) == (
        "7",
        "completed",
        "False",
        12.5,
    )
    assert (b["status"], b["failed"], b["dr_level"]) == ("failed", "True", "0.2")
    assert a["episode_id"] == a["latency_p99_ms"] == a["throws"] == ""  # not applicable
    assert header(write_metrics_csv([], tmp_path / "empty.csv")) == list(COLUMNS)
    with pytest.raises(ValueError, match="no column"):
        write_metrics_csv([{"label": "x", "bag": "y"}], tmp_path / "bad.csv")


def test_every_command_writes_exactly_the_header(tmp_path, capsys):
    from quad_eval import evaluate_cli
    from quad_eval.analyze_cli import main as analyze_main
    from quad_eval.benchmark.report import report as benchmark_report
    from quad_eval.experiments_cli import main as experiments_main

    written = {}
    assert (
        evaluate_cli.main(
            [
                "--controller",
                "gc",
                "--gains",
                "GC-Man",
                "--task",
                "hover",
                "--episodes",
                "2",
                "--steps",
                "10",
                "--no-progress",
                "--out",
                str(tmp_path / "eval"),
            ]
        )
        == 0
    )
    written["evaluate"] = tmp_path / "eval" / "metrics.csv"

    bags = [tmp_path / "runs" / name / "bag" for name in ("A", "B")]
    for bag in bags:
        bag.parent.mkdir(parents=True)
        write_run_bag(bag)
    assert analyze_main([str(bags[0]), "--out", str(tmp_path / "one")]) == 0
    written["analyze"] = tmp_path / "one" / "metrics.csv"
    assert analyze_main([*map(str, bags), "--out", str(tmp_path / "two")]) == 0
    written["analyze, two bags"] = tmp_path / "two" / "metrics.csv"

    for no_report in (True, False):
        args = argparse.Namespace(namespace="/quad", no_report=no_report, max_dropped=0.01)
        assert benchmark_report(args, bags[0].parent, bags[0], 1.0, 20, None) == 0
        written[f"benchmark (no_report={no_report})"] = bags[0].parent / "metrics.csv"
        assert header(bags[0].parent / "metrics.csv") == list(COLUMNS)

    for exp in ("best", "ball"):
        assert (
            experiments_main(
                [
                    "--experiment",
                    exp,
                    "--out",
                    str(tmp_path / "exp"),
                    "--skip-missing",
                    "--episodes",
                    "2",
                    "--steps",
                    "10",
                    "--ball-evaluations",
                    "1",
                    "--no-progress",
                ]
            )
            == 0
        )
        written[f"experiments {exp}"] = tmp_path / "exp" / exp / "metrics.csv"
    capsys.readouterr()

    for who, path in written.items():
        assert header(path) == list(COLUMNS), who
        assert rows(path), who
    assert {r["run"] for r in rows(written["analyze, two bags"])} == {"A", "B"}
    assert rows(written["analyze"])[0]["run"] == "A"
    assert {r["task"] for r in rows(written["experiments ball"])} >= {"ball-1.53"}
    assert all(r["throws"] and r["catches"] for r in rows(written["experiments ball"]))


def test_a_full_disk_leaves_the_previous_file_whole(tmp_path, monkeypatch):
    import errno

    from tests.quad_eval.test_bag_integrity import _fail_writes_of

    m = EpisodeMetrics(
        reward=torch.tensor([12.5]),
        pos_rmse=torch.tensor([0.1]),
        yaw_rmse=torch.tensor([0.01]),
        failed=torch.tensor([False]),
    )
    kw = dict(
        run="r",
        label="gc",
        vehicle="quadrotor",
        task="hover",
        seed=3,
        purpose="eval",
        dynamics="simple",
        dr_level=0.0,
    )
    path = write_metrics_csv(offline_rows(m, indices=[7], **kw), tmp_path / "metrics.csv")
    before = path.read_bytes()
    _fail_writes_of(monkeypatch, "metrics.csv")
    with pytest.raises(OSError) as exc:
        write_metrics_csv(offline_rows(m, indices=[8], **kw) * 1000, path)
    assert exc.value.errno == errno.ENOSPC
    assert path.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["metrics.csv"]
