"""sim_node: the 100 Hz simulator (batch 1 of quad_sim.dynamics.step).

Publishes `odom` (COM, child base_link) and `ee_odom` (end-effector, child ee_link) at every
physics step, `/clock` in lockstep, `markers`, episode boundaries on `episode` (JSON) and faults
on `events` (JSON); subscribes `cmd_wrench` and holds the last command (zero-order hold).
Services (std_srvs/Trigger): `reset` starts the episode named by the parameters task, seed,
episode_index (and vehicle, dynamics, dr_level, track, steps); `stop` aborts the current one.

The episodes and both clock modes (realtime: a wall timer steps every physics_dt; lockstep: the
command stamped t_k runs control step k, a watchdog aborts when it does not come) are the pure
quad_sim.sim_session.SimSession; this node converts messages and publishes its outputs.
"""

import torch
from geometry_msgs.msg import Point, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from quad_sim.ball import parse_task
from quad_sim.episodes import PURPOSES
from quad_sim.lockstep import CLOCK_MODES, dt_ns, episode_event
from quad_sim.names import WORLD_FRAME
from quad_sim.ros.conversions import odometry_pair, set_stamp, stamp_to_ns, wrench_values
from quad_sim.ros.params import (
    DTYPES,
    Param,
    StartupError,
    declare_parameters,
    non_negative,
    one_of,
    positive,
    vehicle_check,
)
from quad_sim.ros.qos import COMMAND_QOS, EVENT_QOS, MARKER_QOS, STATE_QOS
from quad_sim.ros.spin import run_node
from quad_sim.sim_session import (
    EPISODE_FIELDS,
    EpisodeEnd,
    EpisodeStart,
    Event,
    PublishState,
    SimSession,
)
from quad_sim.tasks import CONTROL_DT, EPISODE_STEPS, TASKS
from quad_sim.warp_core import warm_up


def _task_check(v) -> str | None:
    if v in TASKS:
        return None
    try:
        if parse_task(v) is not None:
            return None
    except ValueError as exc:
        return str(exc)
    return f"must be one of {sorted(TASKS)} or ball-<time-to-catch s>, got '{v}'"


PARAMS = [
    Param(
        "vehicle",
        "quadrotor",
        "vehicle name (quadrotor, aerial_manipulator) or YAML file",
        vehicle_check,
    ),
    Param(
        "dynamics", "simple", "dynamics model: simple | realistic", one_of("simple", "realistic")
    ),
    Param(
        "dr_level",
        0.0,
        "domain randomisation level p in [0, 1)",
        lambda v: None if 0.0 <= v < 1.0 else f"must be in [0, 1), got {v}",
    ),
    Param(
        "task",
        "lissajous",
        "task of the episode: "
        + " | ".join(sorted(TASKS))
        + " | ball-<time-to-catch s> (ball catching, e.g. ball-1.53)",
        _task_check,
    ),
    Param("seed", 0, "episode seed (>= 0)", lambda v: None if v >= 0 else f"must be >= 0, got {v}"),
    Param(
        "episode_index",
        0,
        "episode index (>= 0)",
        lambda v: None if v >= 0 else f"must be >= 0, got {v}",
    ),
    Param(
        "purpose", "eval", "episode stream: eval | val | tune | train", one_of(*sorted(PURPOSES))
    ),
    Param(
        "track",
        "auto",
        "tracked point: auto (EE for a manipulator) | com | ee",
        one_of("auto", "com", "ee"),
    ),
    Param(
        "steps",
        EPISODE_STEPS,
        "control steps per episode",
        lambda v: None if v >= 1 else f"must be >= 1, got {v}",
    ),
    Param("physics_dt", 0.01, "physics step, s", positive, read_only=True),
    Param(
        "control_dt",
        CONTROL_DT,
        "control period, s (a whole multiple of physics_dt)",
        positive,
        read_only=True,
    ),
    Param("clock_mode", "lockstep", "realtime | lockstep", one_of(*CLOCK_MODES), read_only=True),
    Param(
        "lockstep_timeout", 5.0, "lockstep: seconds to wait for a command before aborting", positive
    ),
    Param(
        "dtype", "float64", "simulation dtype: float64 | float32", one_of(*DTYPES), read_only=True
    ),
    Param("label", "", "free text copied into episode events (e.g. the controller label)"),
    Param(
        "run_id",
        "",
        "id of the run, copied into every episode event (the benchmark refuses "
        "an event of another run: a second simulator in its graph)",
        read_only=True,
    ),
    Param("marker_period", 0.1, "sim seconds between vehicle markers (0: none)", non_negative),
    Param("autostart", False, "start an episode at start-up (demos in realtime)"),
    Param(
        "min_subscribers",
        0,
        "reset refuses to start an episode until `odom` has this many "
        "matched subscribers (discovery is asynchronous; the benchmark asks controller + "
        "recorder)",
        lambda v: None if v >= 0 else f"must be >= 0, got {v}",
    ),
]


def _cross_check(v):
    n = v["control_dt"] / v["physics_dt"]
    if abs(n - round(n)) > 1e-9 or round(n) < 1:
        return (
            f"control_dt {v['control_dt']} must be a whole multiple of physics_dt {v['physics_dt']}"
        )
    return None


class SimNode(Node):
    def __init__(self, **kwargs):
        super().__init__("sim_node", **kwargs)
        declare_parameters(self, PARAMS, _cross_check)
        get = self._param
        torch.set_num_threads(1)
        dtype = torch.float64 if get("dtype") == "float64" else torch.float32
        warm_up(dtypes=(dtype,))  # this node's kernels loaded now, not in the first step
        self.cmd_topic = resolve(self.get_namespace(), "cmd_wrench")
        self.session = SimSession(
            get("clock_mode"),
            get("physics_dt"),
            get("control_dt"),
            dtype,
            command_topic=self.cmd_topic,
            run_id=get("run_id"),
        )
        lockstep = get("clock_mode") == "lockstep"
        self.pub_odom = self.create_publisher(Odometry, "odom", STATE_QOS)
        self.pub_ee = self.create_publisher(Odometry, "ee_odom", STATE_QOS)
        self.pub_clock = self.create_publisher(Clock, "/clock", STATE_QOS) if lockstep else None
        self.pub_markers = self.create_publisher(MarkerArray, "markers", MARKER_QOS)
        self.pub_episode = self.create_publisher(String, "episode", EVENT_QOS)
        self.pub_events = self.create_publisher(String, "events", EVENT_QOS)
        self.create_subscription(WrenchStamped, "cmd_wrench", self._on_command, COMMAND_QOS)
        self.create_service(Trigger, "reset", self._on_reset)
        self.create_service(Trigger, "stop", self._on_stop)
        self.last_marker_ns = None
        self.odometry_msgs = (Odometry(), Odometry())  # reused every step: publish serializes
        self.clock_msg = Clock()
        self.timer = None
        if lockstep:
            self.create_timer(
                min(0.25, get("lockstep_timeout") / 4),
                lambda: self._publish(self.session.watchdog(self._param("lockstep_timeout"))),
            )
        else:
            self.timer = self.create_timer(
                get("physics_dt"),
                lambda: self._publish(self.session.realtime_tick()),
                autostart=False,
            )
        if get("autostart"):
            ok, text = self.start_episode()
            if not ok:
                raise StartupError(text)

    def _param(self, name):
        return self.get_parameter(name).value

    def start_episode(self) -> tuple[bool, str]:
        """Start the episode the parameters name; returns (ok, JSON of the start event)."""
        ok, text, outputs = self.session.start(
            {n: self._param(n) for n in EPISODE_FIELDS}, lambda: self.get_clock().now().nanoseconds
        )
        self.last_marker_ns = None
        self._publish(outputs)
        if ok and self.timer is not None:
            self.session.timer_started()
            self.timer.reset()
        return ok, text

    def _on_reset(self, request, response):
        need, have = self._param("min_subscribers"), self.pub_odom.get_subscription_count()
        if have < need:
            response.success = False
            response.message = (
                f"not ready: {have} of {need} subscribers matched on "
                f"{resolve(self.get_namespace(), 'odom')}; retry"
            )
            return response
        response.success, response.message = self.start_episode()
        return response

    def _on_stop(self, request, response):
        if self.session.episode is None:
            response.success, response.message = False, "no episode running"
        else:
            self._publish(self.session.end("aborted", "stopped by the stop service"))
            response.success, response.message = True, "stopped"
        return response

    def _on_command(self, msg):
        wrench, _ = wrench_values(msg)
        self._publish(self.session.on_command(stamp_to_ns(msg.header.stamp), wrench))

    # ------------------------------------------------------------------ output
    def _publish(self, outputs: list):
        for out in outputs:
            if isinstance(out, PublishState):
                self._publish_state(out)
            elif isinstance(out, EpisodeStart):
                self.pub_episode.publish(String(data=out.text))
            elif isinstance(out, EpisodeEnd):
                if self.timer is not None:
                    self.timer.cancel()
                self.pub_episode.publish(String(data=episode_event(**out.event)))
                if out.event["status"] != "completed":
                    self.get_logger().error(
                        f"episode {out.event['episode_id']} "
                        f"{out.event['status']}: {out.event['error']}"
                    )
            elif isinstance(out, Event):
                self.get_logger().warning(f"{out.kind}: {out.detail}")
                self.pub_events.publish(
                    String(
                        data=episode_event(
                            kind=out.kind,
                            node=self.get_fully_qualified_name(),
                            detail=out.detail,
                            episode_id=self.session.episode_id,
                            stamp_ns=out.stamp_ns,
                        )
                    )
                )

    def _publish_state(self, out: PublishState):
        com, ee = odometry_pair(
            out.state, self.session.plant.ee_offset_b.tolist(), out.stamp_ns, self.odometry_msgs
        )
        if self.pub_clock is not None:
            set_stamp(self.clock_msg.clock, out.stamp_ns)
            self.pub_clock.publish(self.clock_msg)
        self.session.publishing(out)
        self.pub_odom.publish(com)
        self.pub_ee.publish(ee)
        period = self._param("marker_period")
        if period > 0 and (
            self.last_marker_ns is None or out.stamp_ns - self.last_marker_ns >= dt_ns(period)
        ):
            self.last_marker_ns = out.stamp_ns
            self.pub_markers.publish(vehicle_markers(com, ee))  # shares com/ee: published now


def resolve(namespace: str, name: str) -> str:
    return name if name.startswith("/") else f"{namespace.rstrip('/')}/{name}"


def vehicle_markers(com: Odometry, ee: Odometry) -> MarkerArray:
    """Body box, heading arrow and end-effector sphere of the vehicle."""
    body = Marker()
    body.header = com.header
    body.ns, body.id, body.type, body.action = "vehicle", 0, Marker.CUBE, Marker.ADD
    body.pose = com.pose.pose
    body.scale.x, body.scale.y, body.scale.z = 0.25, 0.25, 0.05
    body.color.r, body.color.g, body.color.b, body.color.a = 0.2, 0.4, 0.9, 1.0
    heading = Marker()
    heading.header = com.header
    heading.ns, heading.id, heading.type = "vehicle", 1, Marker.ARROW
    heading.pose = com.pose.pose
    heading.scale.x, heading.scale.y, heading.scale.z = 0.3, 0.03, 0.03
    heading.color.r, heading.color.a = 1.0, 1.0
    tip = Marker()
    tip.header.stamp, tip.header.frame_id = com.header.stamp, WORLD_FRAME
    tip.ns, tip.id, tip.type = "vehicle", 2, Marker.SPHERE
    tip.pose.position = Point(
        x=ee.pose.pose.position.x, y=ee.pose.pose.position.y, z=ee.pose.pose.position.z
    )
    tip.pose.orientation.w = 1.0
    tip.scale.x = tip.scale.y = tip.scale.z = 0.05
    tip.color.g, tip.color.a = 1.0, 1.0
    return MarkerArray(markers=[body, heading, tip])


def main(args=None):
    raise SystemExit(run_node(SimNode, "sim_node", args))


if __name__ == "__main__":
    main()
