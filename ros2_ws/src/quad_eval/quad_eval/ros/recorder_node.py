"""recorder_node: records every interface topic of a run into a rosbag2 bag (quad_eval.bag).

Subscriptions are raw (the serialized CDR goes into the bag untouched: no deserialization cost,
bit-exact). The run metadata (parameter `metadata`, JSON) is the bag's first message on
`run_metadata` and its metadata.yaml custom_data. At every episode end and every
`flush_period` seconds the bag is flushed, so a hard kill keeps everything up to there.
SIGINT / SIGTERM close the bag cleanly (destroy_node).

Drain and close (std_srvs/Trigger, JSON answers): `~/status` says how far the bag is (the
highest episode id whose `end` event it holds, the newest `odom` stamp in ns, the message
count), so the benchmark can wait until a lagging recorder has written every episode's last
message; `~/close` closes the bag (what arrives afterwards is not recorded).
"""

import json
import struct
import time

from rclpy.node import Node
from std_srvs.srv import Trigger

from quad_eval.bag import RUN_METADATA_TOPIC, STORAGES, TOPIC_TYPES, BagWriter, resolve
from quad_sim.ros.params import Param, StartupError, declare_parameters, one_of, positive
from quad_sim.ros.qos import EVENT_QOS, LATCHED_MARKER_QOS, MARKER_QOS, STATE_QOS
from quad_sim.ros.spin import run_node


def _import_type(name: str):
    pkg, _, cls = name.split("/")
    module = __import__(f"{pkg}.msg", fromlist=[cls])
    return getattr(module, cls)


def _json_check(v):
    try:
        json.loads(v)
    except json.JSONDecodeError as exc:
        return f"must be JSON text ({exc})"
    return None


PARAMS = [
    Param(
        "bag",
        "",
        "output bag directory (must not exist)",
        lambda v: None if v else "is required (output bag directory)",
        read_only=True,
    ),
    Param("storage", "mcap", "bag storage: mcap | sqlite3", one_of(*STORAGES), read_only=True),
    Param(
        "topics",
        list(TOPIC_TYPES),
        "topics to record (relative names resolve in the "
        "namespace); each must be an interface topic",
        read_only=True,
    ),
    Param("metadata", "{}", "run metadata (JSON) stored in the bag", _json_check, read_only=True),
    Param("flush_period", 1.0, "seconds between flushes of the bag file", positive),
]


class RecorderNode(Node):
    def __init__(self, **kwargs):
        super().__init__("recorder_node", **kwargs)
        declare_parameters(self, PARAMS)
        get = lambda n: self.get_parameter(n).value  # noqa: E731
        unknown = [t for t in get("topics") if t not in TOPIC_TYPES]
        if unknown:
            raise StartupError(
                f"cannot record unknown topic(s) {unknown}; known: {sorted(TOPIC_TYPES)}"
            )
        ns = self.get_namespace()
        metadata = json.loads(get("metadata"))
        try:
            self.bag = BagWriter(get("bag"), get("storage"), metadata)
        except Exception as exc:
            raise StartupError(f"cannot create bag '{get('bag')}': {exc}") from None
        self.bag.write_string(
            resolve(ns, RUN_METADATA_TOPIC), time.time_ns(), json.dumps(metadata, default=str)
        )
        self.counts = {}
        self.episode_topic = resolve(ns, "episode")
        self.odom_topic = resolve(ns, "odom")
        self.last_end_id = -1
        """Highest episode id whose `end` event is in the bag."""
        self.odom_ns = -1
        """Newest header stamp (ns) of the `odom` messages in the bag."""
        self.subscribed = {}
        """topic -> its subscription (matched publishers are in the status answer)."""
        for name in get("topics"):
            topic = resolve(ns, name)
            msgtype = TOPIC_TYPES[name]
            self.bag.add_topic(topic, msgtype)
            self.counts[topic] = 0
            qos = (
                EVENT_QOS
                if name in ("episode", "events")
                else LATCHED_MARKER_QOS
                if name == "reference_markers"
                else MARKER_QOS
                if name.endswith("markers")
                else STATE_QOS
            )
            self.subscribed[topic] = self.create_subscription(
                _import_type(msgtype), topic, self._writer_for(topic), qos, raw=True
            )
        self.create_timer(get("flush_period"), self._flush)
        self.create_service(Trigger, "~/status", self._on_status)
        self.create_service(Trigger, "~/close", self._on_close)
        self.get_logger().info(
            f"recording {len(self.counts)} topics to {self.bag.path} ({self.bag.storage})"
        )

    def _writer_for(self, topic: str):
        write = self.bag.write_raw
        counts = self.counts
        is_episode, is_odom = topic == self.episode_topic, topic == self.odom_topic

        def callback(data: bytes):
            if self.bag.closed:
                return
            write(topic, time.time_ns(), data)
            counts[topic] += 1
            if is_odom:
                self.odom_ns = max(self.odom_ns, cdr_stamp_ns(data))
            elif is_episode and b'"event": "end"' in data:
                self.bag.flush()  # an episode is complete: make it durable
                event = json.loads(_cdr_string(data))
                self.last_end_id = max(self.last_end_id, int(event["episode_id"]))

        return callback

    def _flush(self):
        if not self.bag.closed:
            self.bag.flush()

    def progress(self) -> dict:
        return {
            "last_end_id": self.last_end_id,
            "odom_ns": self.odom_ns,
            "messages": sum(self.counts.values()),
            "closed": self.bag.closed,
            "matched_publishers": {t: s.get_publisher_count() for t, s in self.subscribed.items()},
        }

    def _on_status(self, request, response):
        response.success, response.message = True, json.dumps(self.progress())
        return response

    def _on_close(self, request, response):
        if not self.bag.closed:
            self.bag.close()
            self.get_logger().info(
                f"bag closed on request: {self.bag.path} ({sum(self.counts.values())} messages)"
            )
        response.success, response.message = True, json.dumps(self.progress())
        return response

    def destroy_node(self):
        bag = getattr(self, "bag", None)
        if bag is not None and not bag.closed:
            bag.close()
            self.get_logger().info(f"bag closed: {bag.path} ({sum(self.counts.values())} messages)")
        super().destroy_node()


def cdr_stamp_ns(data: bytes) -> int:
    """Header stamp (ns) of a serialized message that starts with std_msgs/Header (CDR: a
    4-byte encapsulation header, then int32 sec and uint32 nanosec)."""
    sec, nsec = struct.unpack_from("<iI" if data[1] & 1 else ">iI", data, 4)
    return sec * 1_000_000_000 + nsec


def _cdr_string(data: bytes) -> str:
    """The text of a serialized std_msgs/String (CDR: encapsulation, uint32 length incl. NUL)."""
    (n,) = struct.unpack_from("<I" if data[1] & 1 else ">I", data, 4)
    return data[8 : 8 + n - 1].decode()


def main(args=None):
    raise SystemExit(run_node(RecorderNode, "recorder_node", args))


if __name__ == "__main__":
    main()
