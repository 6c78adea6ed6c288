"""Bags that cannot lie (issue 11): MCAP CRCs written and checked, physical-range checks that
name the episode, a killed recorder's SQLite bag and a truncated closed MCAP keep what was
recorded, unique labels for `analyze`, the real-time loop's dropped commands in the report.
No ROS graph: the bags are written with BagWriter from messages the nodes' own conversion code
builds, laid out exactly like a recorder's."""

import dataclasses
import json
import re
import shutil
import struct
import zlib
from pathlib import Path

import pytest
import torch
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from quad_eval.analyze_cli import main as analyze_main
from quad_eval.bag import BagError, BagWriter, read_bag
from quad_eval.bag_metrics import analyze_bag, bag_labels, timing_summary
from quad_eval.bag_report import write_report
from quad_sim.episodes import make_episodes
from quad_sim.lockstep import episode_event
from quad_sim.ros.conversions import odometry_pair
from quad_sim.vehicles import QUADROTOR, vehicle_to_dict
from tests.quad_eval.episode_events import DT_NS, completed_end

NS = "/quad"
STEPS = 10


def _start(eid, index, start_ns, label="pd", clock="lockstep"):
    return dict(
        event="start",
        episode_id=eid,
        task="lissajous",
        seed=0,
        index=index,
        purpose="eval",
        vehicle="quadrotor",
        vehicle_params=vehicle_to_dict(QUADROTOR),
        dynamics="simple",
        dr_level=0.0,
        track="com",
        steps=STEPS,
        start_ns=start_ns,
        control_dt=0.02,
        physics_dt=0.01,
        clock_mode=clock,
        dtype="float64",
        label=label,
        run_id="r",
    )


def write_run_bag(
    path,
    storage="mcap",
    episodes=2,
    close=True,
    label="pd",
    timing=None,
    velocity_at=None,
    flush_each=False,
    run=None,
    failed_at=None,
):
    """A recorder-like bag: run_metadata (`run`, default only the task), per episode a start
    event, the COM odometry of the episode's initial state held at every control step, an end
    event. `velocity_at` = (episode, step, value) writes an impossible velocity there;
    `failed_at` = (episode, step) ends that episode failed at that step."""
    w = BagWriter(path, storage, {"run": "synthetic"})
    w.write_string(f"{NS}/run_metadata", 1, json.dumps(run or {"task": "lissajous"}))
    w.add_topic(f"{NS}/episode", "std_msgs/msg/String")
    w.add_topic(f"{NS}/odom", "nav_msgs/msg/Odometry")
    t = 10
    for e in range(episodes):
        start_ns = 1_000_000_000 + e * (STEPS + 1) * DT_NS
        eps = make_episodes("lissajous", 0, [e], dtype=torch.float64)
        state = eps.initial_state(eps.plant(QUADROTOR))
        t += 1
        w.write_raw(
            f"{NS}/episode",
            t,
            serialize_message(String(data=episode_event(**_start(e, e, start_ns, label)))),
        )
        for k in range(STEPS + 1):
            s = state
            if velocity_at is not None and velocity_at[:2] == (e, k):
                s = dataclasses.replace(
                    state, velocity_w=torch.full_like(state.velocity_w, velocity_at[2])
                )
            com, _ = odometry_pair(s, (0.0, 0.0, 0.0), start_ns + k * DT_NS)
            t += 1
            w.write_raw(f"{NS}/odom", t, serialize_message(com))
        t += 1
        end = completed_end(e, e, start_ns, STEPS, label, timing)
        if failed_at is not None and failed_at[0] == e:
            end |= {"status": "failed", "failed_step": failed_at[1]}
        w.write_raw(f"{NS}/episode", t, serialize_message(String(data=episode_event(**end))))
        if flush_each:
            w.flush()
    w.flush()
    if close:
        w.close()
    return w


def _mcap(path):
    return next(path.glob("*.mcap"))


def test_mcap_crcs_are_written_and_valid(tmp_path):
    from mcap.records import Chunk, DataEnd, Footer
    from mcap.stream_reader import StreamReader

    write_run_bag(tmp_path / "b")
    with open(_mcap(tmp_path / "b"), "rb") as f:
        records = list(StreamReader(f, emit_chunks=True, validate_crcs=True).records)
    chunks = [r for r in records if isinstance(r, Chunk)]
    assert chunks and all(c.uncompressed_crc != 0 for c in chunks)
    assert next(r for r in records if isinstance(r, DataEnd)).data_section_crc != 0
    footer = next(r for r in records if isinstance(r, Footer))
    data = _mcap(tmp_path / "b").read_bytes()
    end = len(data) - 8 - 29
    assert footer.summary_crc == zlib.crc32(data[footer.summary_start : end + 25])
    # rosbags' own reader checks the chunk CRCs too, and reads every message
    from rosbags.rosbag2 import Reader

    with Reader(tmp_path / "b") as reader:
        assert sum(1 for _ in reader.messages()) == reader.message_count == 1 + 2 * (STEPS + 3)
    assert read_bag(tmp_path / "b").clean and not read_bag(tmp_path / "b").errors


def test_bit_flip_inside_a_closed_bag_is_an_error_and_other_episodes_are_kept(tmp_path):
    bag = tmp_path / "b"
    write_run_bag(bag, flush_each=True)  # one chunk per episode
    clean = analyze_bag(bag)
    data = bytearray(_mcap(bag).read_bytes())
    # flip one bit in the middle of the second chunk's odometry (the second episode's)
    marker = data.find(b"base_link", len(data) // 2 - 200)
    data[marker - 40] ^= 0x40
    _mcap(bag).write_bytes(bytes(data))
    res = analyze_bag(bag)
    assert res.errors and "CRC mismatch" in res.errors[0] and str(bag) in res.errors[0]
    scored = [r for r in res.rows if r["reward"] != ""]
    assert [r["index"] for r in scored] == [0]
    assert scored[0]["reward"] == pytest.approx(
        next(r for r in clean.rows if r["index"] == 0)["reward"], rel=0, abs=0
    )
    assert analyze_main([str(bag), "--out", str(tmp_path / "out")]) == 1
    assert (tmp_path / "out" / "metrics.csv").is_file()


def test_physically_impossible_value_names_the_episode(tmp_path):
    # SQLite bags carry no CRC: the range check is what catches a flipped exponent there
    bag = tmp_path / "b"
    write_run_bag(bag, "sqlite3", velocity_at=(1, 4, 1.7e81))
    res = analyze_bag(bag)
    assert len(res.errors) == 1
    assert "episode 1 (pd, index 1)" in res.errors[0] and "velocity" in res.errors[0]
    assert {r["index"]: r["status"] for r in res.rows} == {0: "completed", 1: "corrupt"}
    assert all(-100 <= float(r) <= 15 for r in res.metrics["pd"].reward)


def test_killed_recorders_sqlite_bag_is_recovered(tmp_path):
    bag = tmp_path / "b"
    write_run_bag(bag, "sqlite3", close=False, flush_each=True)
    contents = read_bag(bag)
    assert not contents.clean and "recovered" in contents.warnings[0]
    assert len(contents.get(f"{NS}/odom")) == 2 * (STEPS + 1)
    res = analyze_bag(bag)
    assert [r["status"] for r in res.rows] == ["completed", "completed"] and not res.errors


def test_truncated_closed_mcap_keeps_the_readable_part(tmp_path):
    bag = tmp_path / "b"
    write_run_bag(bag, episodes=4, flush_each=True)
    data = _mcap(bag).read_bytes()
    _mcap(bag).write_bytes(data[: int(len(data) * 0.6)])
    contents = read_bag(bag)
    assert contents.errors and "truncated or corrupt" in contents.errors[0]
    res = analyze_bag(bag)
    assert [r["index"] for r in res.rows if r["status"] == "completed"] == [0, 1]
    assert analyze_main([str(bag), "--out", str(tmp_path / "out")]) == 1
    assert "| pd |" in (tmp_path / "out" / "summary.md").read_text()
    with pytest.raises(BagError, match="truncated or corrupt"):
        _mcap(bag).write_bytes(data[:200])
        read_bag(bag)


def test_analyze_labels_bags_of_the_same_folder_name_uniquely(tmp_path, capsys):
    a, b = tmp_path / "runs" / "A" / "bag", tmp_path / "runs" / "B" / "bag"
    a.parent.mkdir(parents=True)
    b.parent.mkdir(parents=True)
    write_run_bag(a, label="gc")
    write_run_bag(b, label="gc", episodes=1)
    assert bag_labels([a, b]) == ["A", "B"]
    assert bag_labels([a, a]) == ["A", "A#2"]
    assert bag_labels([tmp_path / "x" / "A" / "bag", a]) == ["x/A", "runs/A"]
    assert analyze_main([str(a), str(b), "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "| A: gc | 2 |" in out and "| B: gc | 1 |" in out
    rows = (tmp_path / "out" / "metrics.csv").read_text().splitlines()
    assert sum(r.startswith("A,") for r in rows) == 2 and sum(r.startswith("B,") for r in rows) == 1
    assert (
        analyze_main(
            [str(a), str(b), "--label", "x", "--label", "y", "--out", str(tmp_path / "o2")]
        )
        == 0
    )
    assert "| x: gc |" in capsys.readouterr().out
    assert analyze_main([str(a), str(b), "--label", "x"]) == 2


def test_realtime_dropped_commands_latency_and_jitter_are_reported(tmp_path):
    timing = {
        "wall_s": 0.2,
        "dropped_commands": 9,
        "latency_ms": {"p50": 3.0, "p99": 41.5},
        "jitter_ms": {"p50": 0.1, "p99": 7.25},
        "period_ms": {},
    }
    bag = tmp_path / "b"
    write_run_bag(bag, timing=timing)
    res = analyze_bag(bag)
    assert all(r["dropped_commands"] == 9 and r["latency_p99_ms"] == 41.5 for r in res.rows)
    (s,) = timing_summary(res.rows)
    assert s["dropped_commands"] == 18 and s["control_steps"] == 2 * STEPS
    assert s["dropped_fraction"] == pytest.approx(0.9)
    table = write_report([res], tmp_path / "out")
    assert "| pd | 2 | 20 | 18 | 90.0 | 41.50 | 7.25 |" in table
    assert "dropped_commands" in (tmp_path / "out" / "metrics.csv").read_text().splitlines()[0]
    assert "| pd | 2 | 20 | 18 | 90.0 |" in (tmp_path / "out" / "summary.md").read_text()


# ----------------------------------------------------------------------------- issue 26
def _odom_bytes(episode, step):
    """The serialized COM odometry write_run_bag records at `step` of `episode`."""
    eps = make_episodes("lissajous", 0, [episode], dtype=torch.float64)
    state = eps.initial_state(eps.plant(QUADROTOR))
    start_ns = 1_000_000_000 + episode * (STEPS + 1) * DT_NS
    return serialize_message(odometry_pair(state, (0.0, 0.0, 0.0), start_ns + step * DT_NS)[0])


def _flip_in_odom(file, episode, step, bit=0x10):
    """Flip one mantissa bit of the position x of one recorded odometry message: a value
    slightly off, which no physical-range check can tell from a real one. In an MCAP file the
    bytes are flipped in place; in a SQLite bag the row is rewritten through SQLite (there the
    message's bytes may straddle an overflow page, depending on the lengths of what precedes
    them, e.g. the run's temporary path)."""
    import sqlite3

    # The message's head: encapsulation, stamp, frame_id "world", child_frame_id "base_link".
    # The two CDR alignment paddings (bytes 22-23 and 38-39) are whatever the serializer's
    # buffer held, so they may differ between this serialization and the recorded one: skipped.
    head = _odom_bytes(episode, step)[:40]
    head_re = re.compile(re.escape(head[:22]) + b".." + re.escape(head[24:38]), re.DOTALL)
    eps = make_episodes("lissajous", 0, [episode], dtype=torch.float64)
    x = struct.pack("<d", float(eps.initial_state(eps.plant(QUADROTOR)).position_w[0, 0]))

    def flipped(data: bytes) -> bytes:
        found = [m.start() for m in head_re.finditer(data)]
        assert len(found) == 1, f"{len(found)} messages with the head {head.hex()}"
        at = found[0]
        x_at = data.find(x, at)
        assert 0 < x_at - at < 64
        out = bytearray(data)
        out[x_at + 5] ^= bit
        return bytes(out)

    if Path(file).suffix != ".db3":  # MCAP: the bytes in the file
        Path(file).write_bytes(flipped(Path(file).read_bytes()))
        return
    con = sqlite3.connect(file)
    try:
        # The row is found by the message's header stamp (CDR bytes 4..12: sec, nanosec), and
        # its head is then compared, so that a mismatch says what the bag holds instead.
        stamp = head[4:12]
        all_rows = [
            (rid, bytes(data)) for rid, data in con.execute("SELECT id, data FROM messages")
        ]
        rows = [(rid, data) for rid, data in all_rows if data[4:12] == stamp]
        assert len(rows) >= 1, f"no message stamped {stamp.hex()} among {len(all_rows)} rows"
        rows = [(rid, data) for rid, data in rows if head_re.match(data)]
        assert len(rows) == 1, (
            f"expected head {head.hex()}; rows with that stamp start "
            + ", ".join(d[:40].hex() for _, d in all_rows if d[4:12] == stamp)
        )
        rid, data = rows[0]
        con.execute("UPDATE messages SET data = ? WHERE id = ?", (flipped(data), rid))
        con.commit()
    finally:
        con.close()


def test_sqlite_bit_flip_is_caught_by_the_recorded_crcs_and_names_the_episode(tmp_path):
    bag = tmp_path / "b"
    write_run_bag(bag, "sqlite3")
    assert (bag / "b.db3.crc").is_file()
    clean = analyze_bag(bag)
    assert not clean.errors and not clean.warnings
    _flip_in_odom(bag / "b.db3", 1, 5)
    res = analyze_bag(bag)
    assert any("do not match their CRC" in e and str(bag) in e for e in res.errors)
    assert any("episode 1 (pd, index 1)" in e and "not scored" in e for e in res.errors)
    assert {r["index"]: r["status"] for r in res.rows} == {0: "completed", 1: "corrupt"}
    assert res.rows[1]["reward"] == "" and len(res.metrics["pd"].reward) == 1
    assert res.rows[0]["reward"] == clean.rows[0]["reward"]
    assert analyze_main([str(bag), "--out", str(tmp_path / "out")]) == 1
    assert "pd episode 1 (id 1): 1 damaged message" in (tmp_path / "out" / "summary.md").read_text()
    # without its CRC file the flip goes through: a wrong number, only a warning
    (bag / "b.db3.crc").unlink()
    blind = analyze_bag(bag)
    assert not blind.errors and "no CRC file" in blind.warnings[0]
    assert blind.rows[1]["reward"] != clean.rows[1]["reward"]


def test_killed_recorders_sqlite_bag_with_a_hot_journal_is_read_from_a_copy(tmp_path):
    live = tmp_path / "live"
    w = write_run_bag(live, "sqlite3", close=False, flush_each=True)
    # the next episode's messages, not yet committed, spill into the database file: a kill
    # now leaves a hot journal that a read-only connection cannot roll back
    w.writer.storage.conn.execute("PRAGMA cache_size=2")
    for i in range(200):
        w.write_string(f"{NS}/events", 10_000 + i, "x" * 500)
    bag = tmp_path / "killed"
    shutil.copytree(live, bag)  # what the kill leaves on disk
    w.writer.storage.conn.close()
    assert (bag / "live.db3-journal").stat().st_size > 0
    before = {f.name: f.read_bytes() for f in bag.iterdir()}
    contents = read_bag(bag)
    assert not contents.clean and not contents.errors
    assert "journal" in contents.warnings[0] and "copy" in contents.warnings[0]
    assert len(contents.get(f"{NS}/odom")) == 2 * (STEPS + 1)
    assert {f.name: f.read_bytes() for f in bag.iterdir()} == before  # the bag is untouched
    res = analyze_bag(bag)
    assert [r["status"] for r in res.rows] == ["completed", "completed"] and not res.errors


def test_every_expected_episode_gets_a_row_or_a_not_scored_line(tmp_path):
    run = {
        "task": "lissajous",
        "vehicle": "quadrotor",
        "seed": 0,
        "controllers": [{"kind": "factory", "source": "x:pd", "label": "pd"}],
        "episodes": {"first": 0, "count": 4},
    }
    bag = tmp_path / "b"
    write_run_bag(bag, episodes=3, flush_each=True, run=run)  # one chunk per episode
    _flip_in_odom(_mcap(bag), 1, 5)  # episode 1's chunk: its start event is lost with it
    res = analyze_bag(bag)
    assert {r["index"]: r["status"] for r in res.rows} == {
        0: "completed",
        1: "missing",
        2: "completed",
        3: "missing",
    }
    assert any("episode 1 of pd: missing from the bag" in e and "damaged" in e for e in res.errors)
    assert any("episode 3 of pd: missing from the bag" in e for e in res.errors)
    assert not any("truncated" in e for e in res.errors)  # every chunk after it was read
    table = write_report([res], tmp_path / "out")
    assert "- not scored: pd episode 1: missing from the bag" in table
    assert "- not scored: pd episode 3: missing from the bag" in table
    assert "- not scored: pd episode 1" in (tmp_path / "out" / "summary.md").read_text()
    assert analyze_main([str(bag), "--out", str(tmp_path / "o2")]) == 1


def _fail_writes_of(monkeypatch, name):
    """Make every atomic write of a file called NAME fail like a full disk, half-way."""
    import errno
    import os

    import quad_sim.atomic_file as atomic_file

    real = os.fdopen

    class Full:
        def __init__(self, f):
            self.f = f

        def write(self, data):
            self.f.write(data[: len(data) // 2])
            self.f.flush()
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        def __getattr__(self, attr):
            return getattr(self.f, attr)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.f.close()

    def fdopen(fd, *args, **kwargs):
        f = real(fd, *args, **kwargs)
        target = os.path.basename(os.readlink(f"/proc/self/fd/{fd}"))
        return Full(f) if target.startswith(f".{name}.") else f

    monkeypatch.setattr(atomic_file.os, "fdopen", fdopen)


def test_full_disk_is_one_line_and_keeps_what_was_written(tmp_path, monkeypatch, capsys):
    bag = tmp_path / "b"
    write_run_bag(bag)
    out = tmp_path / "out"
    assert analyze_main([str(bag), "--out", str(out)]) == 0
    old_summary = (out / "summary.md").read_text()
    write_run_bag(tmp_path / "c", episodes=1)
    capsys.readouterr()
    _fail_writes_of(monkeypatch, "summary.md")
    assert analyze_main([str(tmp_path / "c"), "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "| pd | 1 |" in captured.out  # the table is printed
    errors = [line for line in captured.err.splitlines() if "ERROR" in line]
    assert len(errors) == 1 and "No space left on device" in errors[0]
    assert "kept metrics.csv" in errors[0] and "Traceback" not in captured.err
    assert len((out / "metrics.csv").read_text().splitlines()) == 2  # the new one, whole
    assert (out / "summary.md").read_text() == old_summary  # the old one, whole
    assert not [f for f in out.iterdir() if f.name.startswith(".")]


def test_benchmark_no_report_on_a_full_disk_is_one_line(tmp_path, monkeypatch, capsys):
    """benchmark --no-report writes metrics.csv alone: a full disk there is an error line (the
    table still printed, exit 1), not a traceback."""
    from types import SimpleNamespace

    from quad_eval.benchmark.report import report

    bag = tmp_path / "b"
    write_run_bag(bag)
    _fail_writes_of(monkeypatch, "metrics.csv")
    args = SimpleNamespace(namespace="/quad", no_report=True, max_dropped=0.01)
    assert report(args, tmp_path, bag, 1.0, 10, None) == 1
    captured = capsys.readouterr()
    errors = [line for line in captured.err.splitlines() if "ERROR" in line]
    assert "| pd | 2 |" in captured.out and len(errors) == 1 and "disk full" in errors[0]
    assert not (tmp_path / "metrics.csv").exists()
