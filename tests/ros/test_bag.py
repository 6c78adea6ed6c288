"""Bag writing / reading (quad_eval.bag) without a ROS graph, plus the recorder's clean close
on SIGTERM."""

import json
import signal
import time

import pytest

from quad_eval.bag import BagError, BagWriter, read_bag


def _write(path, storage, close=True, n=50):
    w = BagWriter(path, storage, {"run": "test"})
    w.add_topic("/quad/episode", "std_msgs/msg/String")
    for i in range(n):
        w.write_string("/quad/episode", 1000 + i, json.dumps({"i": i}))
    w.flush()
    if close:
        w.close()
    return w


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_round_trip(tmp_path, storage):
    _write(tmp_path / "b", storage)
    contents = read_bag(tmp_path / "b")
    assert contents.clean and contents.custom_data["quad_bench_state"] == "closed"
    assert json.loads(contents.custom_data["quad_bench_run"]) == {"run": "test"}
    msgs = contents.get("/quad/episode")
    assert [json.loads(m.data)["i"] for _, m in msgs] == list(range(50))
    assert not contents.warnings and not contents.errors and not contents.damaged
    # SQLite has no checksum of its own: one CRC per message is recorded beside it
    assert (tmp_path / "b" / "b.db3.crc").is_file() == (storage == "sqlite3")


def test_unclosed_mcap_is_recovered_and_garbage_fails(tmp_path):
    w = _write(tmp_path / "b", "mcap", close=False)
    w.writer.storage.bio.flush()  # what a kill -9 after the last flush leaves on disk
    contents = read_bag(tmp_path / "b")
    assert not contents.clean and len(contents.get("/quad/episode")) == 50
    _write(tmp_path / "c", "mcap")
    mcap = next((tmp_path / "c").glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[:200])
    with pytest.raises(BagError, match="truncated or corrupt"):
        read_bag(tmp_path / "c")
    (tmp_path / "d").mkdir()
    with pytest.raises(BagError, match="no metadata.yaml"):
        read_bag(tmp_path / "d")


@pytest.mark.ros
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_recorder_closes_the_bag_on_sigterm(tmp_path, storage):
    from ros_helpers import new_domain, start_node, stop

    proc = start_node(
        "quad_eval.ros.recorder_node",
        {"bag": str(tmp_path / "bag"), "storage": storage},
        new_domain(),
        tmp_path / "logs",
        "recorder",
    )
    log = tmp_path / "logs" / "recorder.log"
    deadline = time.monotonic() + 60
    while "recording" not in log.read_text() and time.monotonic() < deadline:
        assert proc.poll() is None, log.read_text()
        time.sleep(0.2)
    assert stop(proc, signal.SIGTERM) == 0
    contents = read_bag(tmp_path / "bag")
    assert contents.clean and contents.get("/quad/run_metadata")
    assert not contents.errors and not contents.warnings  # SQLite: every CRC recorded, checked
