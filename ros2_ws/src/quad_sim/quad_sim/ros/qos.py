"""QoS profiles of the interface, chosen on purpose (documented in docs/ros_interface.md):

* STATE_QOS (odom, ee_odom, reference, /clock): reliable, keep last 1000, volatile. Reliable
  and a deep history so that lockstep never loses a step and a recorder that falls a few
  seconds behind (a loaded machine) still gets every message (with keep last 10 a lagging
  recorder lost odometry); a subscriber that wants sensor-data semantics (best effort, keep
  last 1) still matches a reliable publisher.
* LATEST_QOS: best effort, keep last 1: what a real-time controller subscribes with (it only
  ever wants the newest state; an old one is worthless).
* COMMAND_QOS (cmd_wrench): reliable, keep last 1000 (same reason).
* EVENT_QOS (episode, events, run_metadata): reliable, transient local, keep last 100, so a node
  that starts late still sees the current episode.
* MARKER_QOS: reliable, keep last 1; LATCHED_MARKER_QOS adds transient local (reference path).
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

STATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
LATEST_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE,
)
COMMAND_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
EVENT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
MARKER_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
LATCHED_MARKER_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
