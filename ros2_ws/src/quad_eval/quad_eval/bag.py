"""rosbag2 bags of runs (pure: no rclpy): writing with `rosbags` and reading back, with the
run metadata and the episode boundaries inside the bag.

Layout of a run bag (a rosbag2 directory, MCAP by default, SQLite 3 as an option):
* every interface topic, serialized CDR exactly as received (log time = receive wall time);
* `/quad/run_metadata` (std_msgs/String, JSON): the run's metadata, first message of the bag;
* `/quad/episode` (std_msgs/String, JSON): one 'start' and one 'end' event per episode;
* metadata.yaml custom_data: `quad_bench_state` ('recording' until a clean close, then
  'closed') and `quad_bench_run` (the run metadata JSON).

Hard kills: the recorder writes a provisional metadata.yaml at start and, at every episode end
and every flush period, closes the pending MCAP chunk and flushes the file. A bag whose
recorder was killed therefore holds every message up to its last flush; `read_bag` recovers
them (with a warning) from the chunks written so far. A bag that claims a clean close but whose
storage cannot be read, or whose bytes are not a bag, is truncated or corrupt: BagError,
naming it.
"""

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import yaml

STORAGES = ("mcap", "sqlite3")

TOPIC_TYPES = {
    "odom": "nav_msgs/msg/Odometry",
    "ee_odom": "nav_msgs/msg/Odometry",
    "reference": "trajectory_msgs/msg/MultiDOFJointTrajectory",
    "cmd_wrench": "geometry_msgs/msg/WrenchStamped",
    "/clock": "rosgraph_msgs/msg/Clock",
    "markers": "visualization_msgs/msg/MarkerArray",
    "reference_markers": "visualization_msgs/msg/MarkerArray",
    "goal_markers": "visualization_msgs/msg/MarkerArray",
    "ball/odom": "nav_msgs/msg/Odometry",
    "episode": "std_msgs/msg/String",
    "events": "std_msgs/msg/String",
}
"""Interface topics (relative names resolve under the namespace) and their types."""
RUN_METADATA_TOPIC = "run_metadata"


class BagError(Exception):
    """A bag that cannot be used; the message names the bag."""


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def resolve(namespace: str, name: str) -> str:
    return name if name.startswith("/") else f"{namespace.rstrip('/')}/{name}"


# ----------------------------------------------------------------------------- writing
class BagWriter:
    """A rosbag2 bag written incrementally with rosbags (see the module docstring)."""

    def __init__(self, path: str | Path, storage: str = "mcap", run_metadata: dict | None = None):
        from rosbags.rosbag2 import StoragePlugin, Writer

        if storage not in STORAGES:
            raise ValueError(f"bag storage must be one of {STORAGES}, got '{storage}'")
        self.path = Path(path)
        self.storage = storage
        self.typestore = _typestore()
        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        self.writer = Writer(self.path, version=9, storage_plugin=plugin)
        self.run_metadata = run_metadata or {}
        self.writer.set_custom_data("quad_bench_run", json.dumps(self.run_metadata, default=str))
        self.writer.open()
        self.connections = {}
        self.closed = False
        self._write_provisional_metadata()

    def _write_provisional_metadata(self):
        ext = ".mcap" if self.storage == "mcap" else ".db3"
        info = {"rosbag2_bagfile_information": {
            "version": 9, "storage_identifier": self.storage,
            "relative_file_paths": [self.path.name + ext], "duration": {"nanoseconds": 0},
            "starting_time": {"nanoseconds_since_epoch": 0}, "message_count": 0,
            "topics_with_message_count": [], "compression_format": "", "compression_mode": "",
            "files": [], "ros_distro": "rosbags",
            "custom_data": {"quad_bench_state": "recording",
                            "quad_bench_run": json.dumps(self.run_metadata, default=str)},
        }}
        (self.path / "metadata.yaml").write_text(yaml.safe_dump(info, sort_keys=False))

    def add_topic(self, topic: str, msgtype: str):
        if topic not in self.connections:
            self.connections[topic] = self.writer.add_connection(topic, msgtype,
                                                                 typestore=self.typestore)
        return self.connections[topic]

    def write_raw(self, topic: str, stamp_ns: int, data: bytes):
        self.writer.write(self.connections[topic], stamp_ns, data)

    def write_string(self, topic: str, stamp_ns: int, text: str):
        msgtype = "std_msgs/msg/String"
        self.add_topic(topic, msgtype)
        cls = self.typestore.types[msgtype]
        self.write_raw(topic, stamp_ns, self.typestore.serialize_cdr(cls(data=text), msgtype))

    def flush(self):
        """Make everything written so far durable (complete MCAP chunks / SQLite commit)."""
        storage = self.writer.storage
        if storage is None:
            return
        if hasattr(storage, "close_chunk") and storage.chunk.bio.tell():
            storage.close_chunk()
        if hasattr(storage, "bio"):
            storage.bio.flush()
            os.fsync(storage.bio.fileno())
        elif hasattr(storage, "conn"):
            storage.conn.commit()

    def close(self):
        if self.closed:
            return
        self.closed = True
        self.writer.set_custom_data("quad_bench_state", "closed")
        self.writer.close()


# ----------------------------------------------------------------------------- reading
@dataclass
class BagMessages:
    """Deserialized messages of one bag, by topic (in log-time order)."""

    path: Path
    topics: dict = field(default_factory=dict)
    """topic -> list of (log_ns, message)."""
    custom_data: dict = field(default_factory=dict)
    clean: bool = True
    """False for a bag whose recorder never closed it (recovered messages)."""
    warnings: list = field(default_factory=list)

    def get(self, topic: str) -> list:
        return self.topics.get(topic, [])


def _read_metadata(path: Path) -> dict:
    meta = path / "metadata.yaml"
    if not meta.is_file():
        raise BagError(f"bag '{path}': no metadata.yaml (not a rosbag2 bag directory)")
    try:
        data = yaml.safe_load(meta.read_text())
        info = data["rosbag2_bagfile_information"]
    except (yaml.YAMLError, KeyError, TypeError) as exc:
        raise BagError(f"bag '{path}': metadata.yaml is corrupt ({exc})") from None
    return info


def read_bag(path: str | Path, topics=None) -> BagMessages:
    """All messages of `topics` (None: all) of a run bag. Raises BagError naming the bag if it
    is missing, truncated or corrupt; recovers (with a warning) an unclosed MCAP bag."""
    from rosbags.rosbag2 import Reader

    path = Path(path)
    if not path.exists():
        raise BagError(f"bag '{path}' does not exist")
    if path.is_file():
        path = path.parent
    info = _read_metadata(path)
    custom = dict(info.get("custom_data") or {})
    out = BagMessages(path=path, custom_data=custom)
    store = _typestore()
    wanted = None if topics is None else set(topics)
    if custom.get("quad_bench_state") == "recording":
        return _recover(path, info, out, store, wanted)
    try:
        with Reader(path) as reader:
            conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
            for conn, log_ns, raw in reader.messages(connections=conns):
                msg = store.deserialize_cdr(raw, conn.msgtype)
                out.topics.setdefault(conn.topic, []).append((log_ns, msg))
    except Exception as exc:  # rosbags raises several types for damaged storage
        raise BagError(f"bag '{path}' is truncated or corrupt: {type(exc).__name__}: {exc}") \
            from None
    return out


def _recover(path: Path, info: dict, out: BagMessages, store, wanted) -> BagMessages:
    """Messages of an unclosed MCAP bag, read record by record up to the first incomplete one."""
    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    out.clean = False
    files = info.get("relative_file_paths") or []
    if info.get("storage_identifier") != "mcap" or not files:
        raise BagError(f"bag '{path}' was not closed and its storage "
                       f"'{info.get('storage_identifier')}' cannot be recovered")
    file = path / files[0]
    if not file.is_file():
        raise BagError(f"bag '{path}': storage file '{file.name}' is missing")
    channels, schemas = {}, {}
    count, tail_error = 0, None
    with open(file, "rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    channels[record.id] = (record.topic, schemas.get(record.schema_id))
                elif isinstance(record, Message):
                    topic, msgtype = channels[record.channel_id]
                    if wanted is None or topic in wanted:
                        msg = store.deserialize_cdr(record.data, msgtype)
                        out.topics.setdefault(topic, []).append((record.log_time, msg))
                    count += 1
        except (McapError, EOFError, ValueError, KeyError, struct_error()) as exc:
            tail_error = f"{type(exc).__name__}: {exc}"
    if count == 0:
        raise BagError(f"bag '{path}' was not closed and holds no readable message"
                       + (f" ({tail_error})" if tail_error else ""))
    out.warnings.append(f"bag '{path}' was not closed cleanly (recorder killed?): recovered "
                        f"{count} messages written before it stopped"
                        + (f"; incomplete tail ignored ({tail_error})" if tail_error else ""))
    for topic in out.topics:
        out.topics[topic].sort(key=lambda x: x[0])
    return out


def struct_error():
    import struct

    return struct.error
