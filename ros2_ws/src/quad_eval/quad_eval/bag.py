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
incomplete one, SQLite from the committed rows (when the kill left a hot journal, from a copy
of the database and journal in a temporary folder, opened read-write so that SQLite rolls the
uncommitted transaction back; the bag itself is not modified).

Integrity: rosbags writes every MCAP CRC as 0 ("not computed"); BagWriter fills them in (each
chunk's uncompressed CRC when the chunk is closed, the data-section and summary CRCs at close)
and `read_bag` checks them. A chunk whose CRC does not match is skipped (its episodes lack
odometry and are not scored) and reported as an error; so is a cleanly closed bag whose file is
truncated (the readable part is kept). SQLite storage has no checksum: BagWriter records one
CRC-32 per message (over topic, log time and data) beside it, in `<bag>.db3.crc`, and
`read_bag` checks every row against it; a row whose CRC does not match (or that has none) is
not used and reported as an error. Either way `BagMessages.damaged` holds the log-time ranges
of the damaged messages, so that the analysis names the episodes they belong to. Bytes that
are not a bag at all: BagError naming it.
"""

import json
import os
import shutil
import struct
import tempfile
import zlib
from contextlib import contextmanager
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
CRC_SUFFIX = ".crc"
"""The per-message CRC file of an SQLite bag: `<bag>.db3` + CRC_SUFFIX."""
CRC_MAGIC = b"QBCRC32\n"
CRC_RECORD = struct.Struct("<qI")
"""One record per message, in write order (= the row id order): log time (ns), CRC-32."""


def message_crc(topic: str, log_ns: int, data) -> int:
    """CRC-32 of one message as BagWriter records it for SQLite bags."""
    return zlib.crc32(data, zlib.crc32(struct.pack("<q", log_ns), zlib.crc32(topic.encode())))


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
        self._crc = None
        if storage == "sqlite3":
            self._crc = open(self.path / f"{self.path.name}.db3{CRC_SUFFIX}", "wb")
            self._crc.write(CRC_MAGIC)
        self._write_provisional_metadata()

    def _write_provisional_metadata(self):
        ext = ".mcap" if self.storage == "mcap" else ".db3"
        info = {
            "rosbag2_bagfile_information": {
                "version": 9,
                "storage_identifier": self.storage,
                "relative_file_paths": [self.path.name + ext],
                "duration": {"nanoseconds": 0},
                "starting_time": {"nanoseconds_since_epoch": 0},
                "message_count": 0,
                "topics_with_message_count": [],
                "compression_format": "",
                "compression_mode": "",
                "files": [],
                "ros_distro": "rosbags",
                "custom_data": {
                    "quad_bench_state": "recording",
                    "quad_bench_run": json.dumps(self.run_metadata, default=str),
                },
            }
        }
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
            self.connections[topic] = self.writer.add_connection(
                topic, msgtype, typestore=self.typestore
            )
        return self.connections[topic]

    def write_raw(self, topic: str, stamp_ns: int, data: bytes):
        self.writer.write(self.connections[topic], stamp_ns, data)
        if self._crc is not None:
            self._crc.write(CRC_RECORD.pack(stamp_ns, message_crc(topic, stamp_ns, data)))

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
            self._flush_crc()  # first: every committed row has its CRC on disk
            storage.conn.commit()

    def _flush_crc(self):
        if self._crc is not None:
            self._crc.flush()
            os.fsync(self._crc.fileno())

    def close(self):
        if self.closed:
            return
        self.closed = True
        self.writer.set_custom_data("quad_bench_state", "closed")
        if self._crc is not None:
            self._flush_crc()
            self._crc.close()
        self.writer.close()
        if self.storage == "mcap":
            write_mcap_section_crcs(self.path / f"{self.path.name}.mcap")


def write_mcap_section_crcs(file: Path):
    """Fill in the data-section CRC (DataEnd) and the summary CRC (Footer) of a closed MCAP
    file written by rosbags, which leaves both 0."""
    with open(file, "r+b") as f:
        data = f.read()
        footer = len(data) - 8 - 29  # Footer record (29 bytes) + closing magic (8)
        if footer < 0 or data[footer] != 0x02:
            return
        summary_start = struct.unpack_from("<Q", data, footer + 9)[0]
        data_end = summary_start - 13  # DataEnd record: opcode, length 4, crc (4)
        if summary_start == 0 or data_end < 8 or data[data_end] != 0x0F:
            return
        f.seek(data_end + 9)
        f.write(struct.pack("<I", zlib.crc32(data[:data_end])))
        f.seek(footer + 25)
        f.write(struct.pack("<I", zlib.crc32(data[summary_start : footer + 25])))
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
    damaged: list = field(default_factory=list)
    """(first, last) log times (ns) of messages found damaged and left out (CRC mismatch)."""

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
    if storage == "sqlite3":
        return _read_sqlite(path, info, out, store, wanted, recording)
    try:
        with Reader(path) as reader:
            conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
            for conn, log_ns, raw in reader.messages(connections=conns):
                msg = store.deserialize_cdr(raw, conn.msgtype)
                out.topics.setdefault(conn.topic, []).append((log_ns, msg))
    except Exception as exc:  # rosbags raises several types for damaged storage
        raise BagError(
            f"bag '{path}' is truncated or corrupt: {type(exc).__name__}: {exc}"
        ) from None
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


def _read_mcap(
    path: Path, info: dict, out: BagMessages, store, wanted, recording: bool
) -> BagMessages:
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
                            damaged.append(
                                f"chunk of messages logged {record.message_start_time}"
                                f"..{record.message_end_time} ns of {file.name} ({exc})"
                            )
                            out.damaged.append((record.message_start_time, record.message_end_time))
                            continue
                        for r in inner:
                            take(r)
                    else:
                        take(record)
                        footer = footer or isinstance(record, Footer)
            except CRCValidationError as exc:  # the data-section CRC: every record was read
                footer = True
                if not damaged:  # it repeats a chunk error already named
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
        raise BagError(
            f"bag '{path}' {state} no readable message" + (f" ({tail_error})" if tail_error else "")
        )
    for d in damaged:
        out.errors.append(
            f"bag '{path}' is corrupt: CRC mismatch in a {d}: its messages are "
            "not used (the episodes they belong to are not scored)"
        )
    if recording:
        out.warnings.append(
            f"bag '{path}' was not closed cleanly (recorder killed?): recovered "
            f"{count} messages written before it stopped"
            + (f"; incomplete tail ignored ({tail_error})" if tail_error else "")
        )
    elif not footer:
        out.errors.append(
            f"bag '{path}' is truncated or corrupt ({tail_error or 'no footer'}): "
            f"kept the {count} messages before the damage"
        )
    for topic in out.topics:
        out.topics[topic].sort(key=lambda x: x[0])
    return out


def _read_crcs(file: Path) -> list | None:
    """The (log_ns, crc) records of an SQLite bag's CRC file (None: it has none)."""
    crc_file = file.with_name(file.name + CRC_SUFFIX)
    if not crc_file.is_file():
        return None
    data = crc_file.read_bytes()
    if not data.startswith(CRC_MAGIC):
        raise BagError(f"bag '{file.parent}': '{crc_file.name}' is not a CRC file")
    n = (len(data) - len(CRC_MAGIC)) // CRC_RECORD.size  # a killed writer's partial record
    return list(CRC_RECORD.iter_unpack(data[len(CRC_MAGIC) : len(CRC_MAGIC) + n * CRC_RECORD.size]))


@contextmanager
def _sqlite_connection(file: Path, out: BagMessages):
    """A connection that reads FILE. A database with a hot journal (a writer killed inside a
    transaction) cannot be read read-only: the database and its journal are copied to a
    temporary folder and the copy is opened read-write, so SQLite rolls it back there."""
    import sqlite3

    journals = [file.with_name(file.name + s) for s in ("-journal", "-wal")]
    journals = [j for j in journals if j.is_file()]
    if not journals:
        con = sqlite3.connect(f"file:{file}?mode=ro", uri=True)
        try:
            yield con
        finally:
            con.close()
        return
    with tempfile.TemporaryDirectory(prefix="quad_bag_") as tmp:
        for f in (file, *journals):
            shutil.copy2(f, Path(tmp) / f.name)
        con = sqlite3.connect(str(Path(tmp) / file.name))
        try:
            yield con
        finally:
            con.close()
    out.warnings.append(
        f"bag '{out.path}': its SQLite storage has a journal "
        f"('{journals[0].name}': the recorder was killed inside a transaction): "
        "read from a copy rolled back to the last commit; the bag is unchanged"
    )


def _read_sqlite(
    path: Path, info: dict, out: BagMessages, store, wanted, recording: bool
) -> BagMessages:
    """The committed messages of an SQLite bag, each checked against its recorded CRC."""
    import sqlite3

    file = _storage_files(path, info)[0]
    crcs = _read_crcs(file)
    count, bad, seen = 0, [], set()
    try:
        with _sqlite_connection(file, out) as con:
            topics = {
                tid: (name, typ)
                for tid, name, typ in con.execute("SELECT id, name, type FROM topics")
            }
            for rid, tid, stamp, data in con.execute(
                "SELECT id, topic_id, timestamp, data FROM messages ORDER BY id"
            ):
                count += 1
                seen.add(rid)
                topic, msgtype = topics.get(tid, ("", None))
                if crcs is not None:
                    want = crcs[rid - 1] if 0 < rid <= len(crcs) else None
                    if (
                        want is None
                        or msgtype is None
                        or message_crc(topic, stamp, data) != want[1]
                    ):
                        bad.append(want[0] if want is not None else stamp)
                        continue
                if msgtype is None:
                    raise KeyError(f"topic id {tid}")
                if wanted is None or topic in wanted:
                    out.topics.setdefault(topic, []).append(
                        (stamp, store.deserialize_cdr(bytes(data), msgtype))
                    )
    except (sqlite3.Error, KeyError, ValueError, AssertionError, struct.error) as exc:
        state = (
            "was not closed and its SQLite storage"
            if recording
            else "is corrupt: its SQLite storage"
        )
        raise BagError(
            f"bag '{path}' {state} cannot be read: {type(exc).__name__}: {exc}"
        ) from None
    if crcs is not None:
        last = max(seen, default=0) if recording else len(crcs)  # uncommitted: not lost
        bad += [crcs[i - 1][0] for i in range(1, last + 1) if i not in seen]
    if count == 0:
        state = "was not closed and holds" if recording else "holds"
        raise BagError(f"bag '{path}' {state} no committed message")
    for topic in out.topics:
        out.topics[topic].sort(key=lambda x: x[0])
    if crcs is None:
        out.warnings.append(
            f"bag '{path}': its SQLite storage has no CRC file "
            f"('{file.name}{CRC_SUFFIX}'): values cannot be checked"
        )
    if bad:
        bad.sort()
        out.damaged += [(t, t) for t in bad]
        out.errors.append(
            f"bag '{path}' is corrupt: {len(bad)} of the messages of its SQLite "
            f"storage do not match their CRC (first logged at {bad[0]} ns): they "
            "are not used (the episodes they belong to are not scored)"
        )
    if recording:
        out.warnings.append(
            f"bag '{path}' was not closed cleanly (recorder killed?): recovered "
            f"{count} committed messages from its SQLite storage"
        )
    return out
