"""rosbag2 bags of runs (pure: no rclpy): writing with `rosbags` and reading back, with the
run metadata and the episode boundaries inside the bag.

Layout of a run bag (a rosbag2 directory, MCAP by default, SQLite 3 as an option):
* every interface topic, serialized CDR exactly as received (log time = receive wall time);
* `/quad/run_metadata` (std_msgs/String, JSON): the run's metadata, first message of the bag;
* `/quad/episode` (std_msgs/String, JSON): one 'start' and one 'end' event per episode;
* metadata.yaml custom_data: `quad_bench_state` ('recording' until a clean close, then
  'closed') and `quad_bench_run` (the run metadata JSON).

Hard kills: the recorder writes a provisional metadata.yaml at start and, at every episode end
and every flush period, closes the pending MCAP chunk (or commits the SQLite transaction) and
flushes the file. A bag whose recorder was killed therefore holds every message up to its last
flush; `read_bag` recovers them (with a warning): MCAP record by record up to the first
incomplete one, SQLite from the committed rows.

Integrity: rosbags writes every MCAP CRC as 0 ("not computed"); BagWriter fills them in (each
chunk's uncompressed CRC when the chunk is closed, the data-section and summary CRCs at close)
and `read_bag` checks them. A chunk whose CRC does not match is skipped (its episodes lack
odometry and are not scored) and reported as an error; so is a cleanly closed bag whose file is
truncated (the readable part is kept). Bytes that are not a bag at all: BagError naming it.
"""

import json
import os
import struct
import zlib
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
        self._install_chunk_crc()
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

    def _install_chunk_crc(self):
        """Fill in the uncompressed CRC of every MCAP chunk rosbags closes (it writes 0)."""
        storage = self.writer.storage
        if not hasattr(storage, "close_chunk"):
            return
        close_chunk = storage.close_chunk

        def close_chunk_with_crc():
            data = storage.chunk.bio.getvalue()
            start = storage.bio.tell()
            close_chunk()
            end = storage.bio.tell()
            # Chunk record: opcode (1) length (8) start (8) end (8) uncompressed size (8) crc (4)
            storage.bio.seek(start + 33)
            storage.bio.write(struct.pack("<I", zlib.crc32(data)))
            storage.bio.seek(end)
        storage.close_chunk = close_chunk_with_crc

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
        if self.storage == "mcap":
            write_mcap_section_crcs(self.path / f"{self.path.name}.mcap")


def write_mcap_section_crcs(file: Path):
    """Fill in the data-section CRC (DataEnd) and the summary CRC (Footer) of a closed MCAP
    file written by rosbags, which leaves both 0."""
    with open(file, "r+b") as f:
        data = f.read()
        footer = len(data) - 8 - 29          # Footer record (29 bytes) + closing magic (8)
        if footer < 0 or data[footer] != 0x02:
            return
        summary_start = struct.unpack_from("<Q", data, footer + 9)[0]
        data_end = summary_start - 13        # DataEnd record: opcode, length 4, crc (4)
        if summary_start == 0 or data_end < 8 or data[data_end] != 0x0F:
            return
        f.seek(data_end + 9)
        f.write(struct.pack("<I", zlib.crc32(data[:data_end])))
        f.seek(footer + 25)
        f.write(struct.pack("<I", zlib.crc32(data[summary_start:footer + 25])))
        f.flush()
        os.fsync(f.fileno())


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
    errors: list = field(default_factory=list)
    """Damage found while reading (CRC mismatch, truncated file): what was readable is kept."""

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
    is missing or holds no readable message; recovers (with a warning) an unclosed bag, and
    keeps the readable part of a damaged one (with an error, see the module docstring)."""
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
    recording = custom.get("quad_bench_state") == "recording"
    out.clean = not recording
    storage = info.get("storage_identifier")
    if storage == "mcap":
        return _read_mcap(path, info, out, store, wanted, recording)
    if recording:
        return _recover_sqlite(path, info, out, store, wanted)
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


def _storage_files(path: Path, info: dict) -> list[Path]:
    files = info.get("relative_file_paths") or []
    if not files:
        raise BagError(f"bag '{path}': metadata.yaml names no storage file")
    out = [path / f for f in files]
    for file in out:
        if not file.is_file():
            raise BagError(f"bag '{path}': storage file '{file.name}' is missing")
    return out


def _read_mcap(path: Path, info: dict, out: BagMessages, store, wanted,
               recording: bool) -> BagMessages:
    """Every message of an MCAP bag, record by record, checking the CRCs: a chunk whose CRC
    does not match is skipped; the file's end is either its footer, or (unclosed or truncated)
    the first incomplete record."""
    from mcap.exceptions import McapError
    from mcap.records import Channel, Chunk, Footer, Message, Schema
    from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk

    channels, schemas = {}, {}
    count, tail_error, footer = 0, None, False
    damaged: list[str] = []

    def take(record):
        nonlocal count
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

    def read_file(file: Path):
        nonlocal footer, tail_error
        footer = False
        channels.clear()
        schemas.clear()
        with open(file, "rb") as f:
            reader = StreamReader(f, skip_magic=False, emit_chunks=True, validate_crcs=True)
            try:
                for record in reader.records:
                    if isinstance(record, Chunk):
                        try:
                            inner = breakup_chunk(record, validate_crc=True)
                        except CRCValidationError as exc:
                            damaged.append(f"chunk of messages logged {record.message_start_time}"
                                           f"..{record.message_end_time} ns of {file.name} ({exc})")
                            continue
                        for r in inner:
                            take(r)
                    else:
                        take(record)
                        footer = footer or isinstance(record, Footer)
            except CRCValidationError as exc:
                if not damaged:  # the data-section CRC repeats a chunk error already named
                    damaged.append(f"{file.name}: {exc}")
            except (McapError, EOFError, ValueError, KeyError, struct.error) as exc:
                tail_error = f"{file.name}: {type(exc).__name__}: {exc}"

    complete = True
    for file in _storage_files(path, info):
        read_file(file)
        complete = complete and footer
    footer = complete
    if count == 0:
        state = "was not closed and holds" if recording else "is truncated or corrupt:"
        raise BagError(f"bag '{path}' {state} no readable message"
                       + (f" ({tail_error})" if tail_error else ""))
    for d in damaged:
        out.errors.append(f"bag '{path}' is corrupt: CRC mismatch in a {d}: its messages are "
                          "not used (the episodes they belong to are not scored)")
    if recording:
        out.warnings.append(f"bag '{path}' was not closed cleanly (recorder killed?): recovered "
                            f"{count} messages written before it stopped"
                            + (f"; incomplete tail ignored ({tail_error})" if tail_error else ""))
    elif not footer:
        out.errors.append(f"bag '{path}' is truncated or corrupt ({tail_error or 'no footer'}): "
                          f"kept the {count} messages before the damage")
    for topic in out.topics:
        out.topics[topic].sort(key=lambda x: x[0])
    return out


def _recover_sqlite(path: Path, info: dict, out: BagMessages, store, wanted) -> BagMessages:
    """The committed messages of an SQLite bag whose recorder never closed it."""
    import sqlite3

    file = _storage_files(path, info)[0]
    try:
        con = sqlite3.connect(f"file:{file}?mode=ro", uri=True)
        try:
            topics = {tid: (name, typ) for tid, name, typ in
                      con.execute("SELECT id, name, type FROM topics")}
            count = 0
            for tid, stamp, data in con.execute(
                    "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id"):
                topic, msgtype = topics[tid]
                count += 1
                if wanted is None or topic in wanted:
                    out.topics.setdefault(topic, []).append(
                        (stamp, store.deserialize_cdr(bytes(data), msgtype)))
        finally:
            con.close()
    except (sqlite3.Error, KeyError) as exc:
        raise BagError(f"bag '{path}' was not closed and its SQLite storage cannot be read: "
                       f"{type(exc).__name__}: {exc}") from None
    if count == 0:
        raise BagError(f"bag '{path}' was not closed and holds no committed message")
    out.warnings.append(f"bag '{path}' was not closed cleanly (recorder killed?): recovered "
                        f"{count} committed messages from its SQLite storage")
    return out
