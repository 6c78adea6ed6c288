"""sim_node: the 100 Hz simulator (batch 1 of quad_sim.dynamics.step).

Publishes `odom` (COM, child base_link) and `ee_odom` (end-effector, child ee_link) at every
physics step, `/clock` in lockstep, `markers`, episode boundaries on `episode` (JSON) and faults
on `events` (JSON); subscribes `cmd_wrench` and holds the last command (zero-order hold).
Services (std_srvs/Trigger): `reset` starts the episode named by the parameters task, seed,
episode_index (and vehicle, dynamics, dr_level, track, steps); `stop` aborts the current one.

Clock modes, one code path (`_physics_tick` steps, publishes and closes control steps):
* realtime: a wall timer calls `_physics_tick` every physics_dt with the latest command.
* lockstep: after publishing the state at control step k (stamp t_k) the simulator waits for
  the command stamped t_k; its arrival runs the control step's physics ticks at once. A
  watchdog aborts the episode, naming the topic, if it does not come within lockstep_timeout.
Stamps are sim time: episode start + k * physics_dt (monotonic across episodes).
"""

import math
import time

import torch
from geometry_msgs.msg import Point, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from quad_sim.ball import parse_task, task_episodes
from quad_sim.dynamics import DynamicsConfig, step
from quad_sim.episodes import PURPOSES
from quad_sim.lockstep import CLOCK_MODES, dt_ns, episode_event
from quad_sim.names import WORLD_FRAME
from quad_sim.ros.conversions import (
    ns_to_stamp,
    odometry_pair,
    stamp_to_ns,
    wrench_values,
)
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
from quad_sim.tasks import CONTROL_DT, EPISODE_STEPS, TASKS
from quad_sim.vehicles import load_vehicle, vehicle_to_dict
from quad_sim.warp_core import warm_up

FIRST_EPISODE_START_NS = 1_000_000_000
"""Sim time of the first episode (1 s: a zero /clock means 'time not set' in ROS)."""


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
    Param("vehicle", "quadrotor", "vehicle name (quadrotor, aerial_manipulator) or YAML file",
          vehicle_check),
    Param("dynamics", "simple", "dynamics model: simple | realistic",
          one_of("simple", "realistic")),
    Param("dr_level", 0.0, "domain randomisation level p in [0, 1)",
          lambda v: None if 0.0 <= v < 1.0 else f"must be in [0, 1), got {v}"),
    Param("task", "lissajous", "task of the episode: " + " | ".join(sorted(TASKS))
          + " | ball-<time-to-catch s> (ball catching, e.g. ball-1.53)", _task_check),
    Param("seed", 0, "episode seed (>= 0)", lambda v: None if v >= 0 else f"must be >= 0, got {v}"),
    Param("episode_index", 0, "episode index (>= 0)",
          lambda v: None if v >= 0 else f"must be >= 0, got {v}"),
    Param("purpose", "eval", "episode stream: eval | val | tune | train",
          one_of(*sorted(PURPOSES))),
    Param("track", "auto", "tracked point: auto (EE for a manipulator) | com | ee",
          one_of("auto", "com", "ee")),
    Param("steps", EPISODE_STEPS, "control steps per episode",
          lambda v: None if v >= 1 else f"must be >= 1, got {v}"),
    Param("physics_dt", 0.01, "physics step, s", positive, read_only=True),
    Param("control_dt", CONTROL_DT, "control period, s (a whole multiple of physics_dt)", positive,
          read_only=True),
    Param("clock_mode", "lockstep", "realtime | lockstep", one_of(*CLOCK_MODES), read_only=True),
    Param("lockstep_timeout", 5.0, "lockstep: seconds to wait for a command before aborting",
          positive),
    Param("dtype", "float64", "simulation dtype: float64 | float32", one_of(*DTYPES),
          read_only=True),
    Param("label", "", "free text copied into episode events (e.g. the controller label)"),
    Param("run_id", "", "id of the run, copied into every episode event (the benchmark refuses "
          "an event of another run: a second simulator in its graph)", read_only=True),
    Param("marker_period", 0.1, "sim seconds between vehicle markers (0: none)", non_negative),
    Param("autostart", False, "start an episode at start-up (demos in realtime)"),
    Param("min_subscribers", 0, "reset refuses to start an episode until `odom` has this many "
          "matched subscribers (discovery is asynchronous; the benchmark asks controller + "
          "recorder)", lambda v: None if v >= 0 else f"must be >= 0, got {v}"),
]


def _cross_check(v):
    n = v["control_dt"] / v["physics_dt"]
    if abs(n - round(n)) > 1e-9 or round(n) < 1:
        return (f"control_dt {v['control_dt']} must be a whole multiple of physics_dt "
                f"{v['physics_dt']}")
    return None


def _percentiles(values, qs=(50, 99)):
    if not values:
        return {f"p{q}": None for q in qs} | {"max": None, "count": 0}
    x = sorted(values)
    out = {f"p{q}": x[min(len(x) - 1, int(math.ceil(q / 100 * len(x))) - 1)] for q in qs}
    return out | {"max": x[-1], "count": len(x)}


class SimNode(Node):
    def __init__(self, **kwargs):
        super().__init__("sim_node", **kwargs)
        declare_parameters(self, PARAMS, _cross_check)
        get = self._param
        self.clock_mode = get("clock_mode")
        self.dtype = torch.float64 if get("dtype") == "float64" else torch.float32
        self.physics_dt = get("physics_dt")
        self.physics_dt_ns = dt_ns(self.physics_dt)
        self.control_dt = get("control_dt")
        self.substeps = int(round(self.control_dt / self.physics_dt))
        torch.set_num_threads(1)
        warm_up()  # Warp kernels loaded now, not in the first physics step

        self.pub_odom = self.create_publisher(Odometry, "odom", STATE_QOS)
        self.pub_ee = self.create_publisher(Odometry, "ee_odom", STATE_QOS)
        self.pub_clock = (self.create_publisher(Clock, "/clock", STATE_QOS)
                          if self.clock_mode == "lockstep" else None)
        self.pub_markers = self.create_publisher(MarkerArray, "markers", MARKER_QOS)
        self.pub_episode = self.create_publisher(String, "episode", EVENT_QOS)
        self.pub_events = self.create_publisher(String, "events", EVENT_QOS)
        self.create_subscription(WrenchStamped, "cmd_wrench", self._on_command, COMMAND_QOS)
        self.cmd_topic = self.resolve(self.get_namespace(), "cmd_wrench")
        self.create_service(Trigger, "reset", self._on_reset)
        self.create_service(Trigger, "stop", self._on_stop)

        self.episode = None          # dict of the running episode (its start event)
        self.episode_id = -1
        self.next_start_ns = FIRST_EPISODE_START_NS
        self.awaiting_ns = None      # lockstep: stamp of the command we wait for
        self.wait_since = 0.0
        self.timer = None
        if self.clock_mode == "realtime":
            self.timer = self.create_timer(self.physics_dt, self._realtime_tick, autostart=False)
        else:
            self.create_timer(min(0.25, get("lockstep_timeout") / 4), self._watchdog)
        if get("autostart"):
            ok, text = self.start_episode()
            if not ok:
                raise StartupError(text)

    @staticmethod
    def resolve(namespace: str, name: str) -> str:
        return name if name.startswith("/") else f"{namespace.rstrip('/')}/{name}"

    def _param(self, name):
        return self.get_parameter(name).value

    # ------------------------------------------------------------------ episodes
    def start_episode(self) -> tuple[bool, str]:
        """Start the episode the parameters name; returns (ok, JSON of the start event)."""
        if self.episode is not None:
            self._end_episode("aborted", "reset during the episode")
        p = {n: self._param(n) for n in ("vehicle", "dynamics", "dr_level", "task", "seed",
                                         "episode_index", "purpose", "track", "steps", "label")}
        try:
            vehicle = load_vehicle(p["vehicle"])
            episodes = task_episodes(p["task"], p["seed"], [p["episode_index"]], p["purpose"],
                                     dtype=self.dtype)
            plant = episodes.plant(vehicle, p["dr_level"])
            track = p["track"] if p["track"] != "auto" else (
                "ee" if vehicle.is_manipulator else "com")
            state = episodes.initial_state(plant, track_ee=track == "ee")
        except (ValueError, FileNotFoundError) as exc:
            return False, f"cannot start episode: {exc}"
        self.vehicle, self.plant, self.state = vehicle, plant, state
        self.dynamics = DynamicsConfig(model=p["dynamics"], dt=self.physics_dt)
        self.ee_offset = plant.ee_offset_b.tolist()
        hover = float(plant.mass[0]) * 9.81
        self.command = torch.tensor([[hover, 0.0, 0.0, 0.0]], dtype=self.dtype)
        self.k_phys = 0
        self.episode_id += 1
        start_ns = self.next_start_ns
        if self.clock_mode == "realtime":
            start_ns = max(start_ns, self.get_clock().now().nanoseconds)
        self.start_ns = start_ns
        self.faults = {"non_finite": 0, "out_of_range": 0, "stale": 0}
        self.stats = {"periods_ns": [], "latencies_ns": [], "dropped": 0, "answered": set(),
                      "publish_wall": {}, "last_tick": None}
        self.wall_start = time.perf_counter()
        self.last_marker_ns = None
        self.episode = dict(
            event="start", episode_id=self.episode_id, task=p["task"], seed=p["seed"],
            index=p["episode_index"], purpose=p["purpose"], vehicle=vehicle.name,
            vehicle_params=vehicle_to_dict(vehicle), dynamics=p["dynamics"],
            dr_level=p["dr_level"], track=track, steps=p["steps"], start_ns=start_ns,
            control_dt=self.control_dt, physics_dt=self.physics_dt, clock_mode=self.clock_mode,
            dtype=str(self.dtype).replace("torch.", ""), label=p["label"],
            run_id=self._param("run_id"))
        text = episode_event(**self.episode)
        self.pub_episode.publish(String(data=text))
        self._publish_state()
        self._close_control_step()
        if self.timer is not None:
            self.stats["last_tick"] = time.perf_counter_ns()
            self.timer.reset()
        return True, text

    def _end_episode(self, status: str, error: str | None = None, failed_step: int = -1):
        if self.episode is None:
            return
        if self.timer is not None:
            self.timer.cancel()
        wall = time.perf_counter() - self.wall_start
        k_ctrl = self.k_phys // self.substeps
        st = self.stats
        timing = {"wall_s": wall, "control_steps_per_s": k_ctrl / wall if wall > 0 else None}
        if self.clock_mode == "realtime":
            jitter = [abs(p - self.physics_dt_ns) * 1e-6 for p in st["periods_ns"]]
            timing |= {
                "period_ms": _percentiles([p * 1e-6 for p in st["periods_ns"]]),
                "jitter_ms": _percentiles(jitter),
                "latency_ms": _percentiles([x * 1e-6 for x in st["latencies_ns"]]),
                "dropped_commands": st["dropped"],
            }
        event = dict(event="end", episode_id=self.episode_id, status=status, error=error,
                     steps_done=k_ctrl, failed_step=failed_step,
                     end_ns=self.start_ns + self.k_phys * self.physics_dt_ns,
                     faults=dict(self.faults), timing=timing, label=self.episode["label"],
                     index=self.episode["index"], run_id=self.episode["run_id"])
        self.episode = None
        self.awaiting_ns = None
        # The next episode starts one control period after the last stamp (monotonic clock).
        self.next_start_ns = event["end_ns"] + dt_ns(self.control_dt)
        self.pub_episode.publish(String(data=episode_event(**event)))
        if status != "completed":
            self.get_logger().error(f"episode {self.episode_id} {status}: {error}")

    def _on_reset(self, request, response):
        need, have = self._param("min_subscribers"), self.pub_odom.get_subscription_count()
        if have < need:
            response.success = False
            response.message = (f"not ready: {have} of {need} subscribers matched on "
                                f"{self.resolve(self.get_namespace(), 'odom')}; retry")
            return response
        response.success, response.message = self.start_episode()
        return response

    def _on_stop(self, request, response):
        if self.episode is None:
            response.success, response.message = False, "no episode running"
        else:
            self._end_episode("aborted", "stopped by the stop service")
            response.success, response.message = True, "stopped"
        return response

    # ------------------------------------------------------------------ stepping
    def _physics_tick(self):
        """One physics step with the held command, publish, close the control step if due."""
        self.state = step(self.plant, self.state, self.command, self.dynamics)
        self.k_phys += 1
        if bool(self.state.failed[0]):
            self._publish_state()
            k = (self.k_phys - 1) // self.substeps
            why = ("non-finite state after a non-finite command" if self.faults["non_finite"]
                   else "non-finite state")
            self._end_episode("failed", why, failed_step=k)
            return
        self._publish_state()
        if self.k_phys % self.substeps == 0:
            self._close_control_step()

    def _close_control_step(self):
        k = self.k_phys // self.substeps
        if k >= self.episode["steps"]:
            self._end_episode("completed")
            return
        stamp = self.start_ns + self.k_phys * self.physics_dt_ns
        if self.clock_mode == "lockstep":
            self.awaiting_ns = stamp
            self.wait_since = time.monotonic()
            self.resent = False
        elif k > 0:
            previous = stamp - dt_ns(self.control_dt)
            if previous not in self.stats["answered"]:
                self.stats["dropped"] += 1
            self.stats["answered"].discard(previous)

    def _realtime_tick(self):
        if self.episode is None:
            return
        now = time.perf_counter_ns()
        st = self.stats
        if st["last_tick"] is not None and self.k_phys > 0:
            st["periods_ns"].append(now - st["last_tick"])
        st["last_tick"] = now
        self._physics_tick()

    def _watchdog(self):
        if self.awaiting_ns is None or self.episode is None:
            return
        timeout = self._param("lockstep_timeout")
        waited = time.monotonic() - self.wait_since
        if waited > timeout / 2 and not self.resent:
            # A controller that matched our publishers late missed the state: offer it once more
            # (duplicates are harmless: every node keys on the stamp).
            self.resent = True
            self._publish_state()
        if waited > timeout:
            k = (self.awaiting_ns - self.start_ns) // dt_ns(self.control_dt)
            self._event("timeout", f"no command on {self.cmd_topic} for control step {k} "
                        f"(stamp {self.awaiting_ns} ns) within {timeout} s")
            self._end_episode("aborted", f"no command on {self.cmd_topic} for control step {k} "
                              f"within {timeout} s (controller silent or dead?)")

    def _on_command(self, msg):
        if self.episode is None:
            return
        stamp = stamp_to_ns(msg.header.stamp)
        wrench, _ = wrench_values(msg)
        if self.clock_mode == "lockstep" and stamp != self.awaiting_ns:
            self.faults["stale"] += 1
            return
        if not all(math.isfinite(x) for x in wrench):
            # Reported, not replaced: the command acts as it does in the batched rollouts (the
            # state turns non-finite, the episode fails and is scored as a crash), so a NaN
            # controller scores the same through the nodes and offline.
            self.faults["non_finite"] += 1
            if self.faults["non_finite"] <= 5:  # the end event carries the full count
                self._event("non_finite_command", f"non-finite command {list(wrench)} on "
                            f"{self.cmd_topic} at stamp {stamp}: applied as in the batched "
                            "rollouts (the episode fails)", stamp)
            self._apply(stamp, wrench)
            return
        limits = self.plant.moment_limits.tolist()
        thrust_max = float(self.plant.max_thrust[0])
        if not (0.0 <= wrench[0] <= thrust_max and all(
                abs(m) <= lim for m, lim in zip(wrench[1:], limits, strict=True))):
            self.faults["out_of_range"] += 1
            if self.faults["out_of_range"] == 1:
                self._event("out_of_range_command",
                            f"command {list(wrench)} outside the platform limits (thrust "
                            f"[0, {thrust_max:.3f}] N, moments ±{limits} N m): saturated by the "
                            f"dynamics; counted per episode", stamp)
        self._apply(stamp, wrench)

    def _apply(self, stamp: int, wrench):
        """Hold `wrench` (None: keep the previous command); in lockstep run the control step."""
        if self.clock_mode == "lockstep":
            self.awaiting_ns = None
            if wrench is not None:
                self.command = torch.tensor([wrench], dtype=self.dtype)
            for _ in range(self.substeps):
                self._physics_tick()
                if self.episode is None:
                    break
        else:
            if stamp < self.start_ns:
                self.faults["stale"] += 1
                return
            if wrench is not None:
                self.command = torch.tensor([wrench], dtype=self.dtype)
            sent = self.stats["publish_wall"].pop(stamp, None)
            if sent is not None:
                self.stats["latencies_ns"].append(time.perf_counter_ns() - sent)
                self.stats["answered"].add(stamp)

    # ------------------------------------------------------------------ output
    def _event(self, kind: str, detail: str, stamp_ns: int | None = None):
        self.get_logger().warning(f"{kind}: {detail}")
        self.pub_events.publish(String(data=episode_event(
            kind=kind, node=self.get_fully_qualified_name(), detail=detail,
            episode_id=self.episode_id, stamp_ns=stamp_ns)))

    def _publish_state(self):
        stamp = self.start_ns + self.k_phys * self.physics_dt_ns
        com, ee = odometry_pair(self.state, self.ee_offset, stamp)
        if self.pub_clock is not None:
            self.pub_clock.publish(Clock(clock=ns_to_stamp(stamp)))
        if self.clock_mode == "realtime" and self.k_phys % self.substeps == 0:
            pw = self.stats["publish_wall"]
            pw[stamp] = time.perf_counter_ns()
            if len(pw) > 8:
                pw.pop(next(iter(pw)))
        self.pub_odom.publish(com)
        self.pub_ee.publish(ee)
        period = self._param("marker_period")
        if period > 0 and (self.last_marker_ns is None
                           or stamp - self.last_marker_ns >= dt_ns(period)):
            self.last_marker_ns = stamp
            self.pub_markers.publish(self._markers(com, ee))

    def _markers(self, com: Odometry, ee: Odometry) -> MarkerArray:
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
        tip.pose.position = Point(x=ee.pose.pose.position.x, y=ee.pose.pose.position.y,
                                  z=ee.pose.pose.position.z)
        tip.pose.orientation.w = 1.0
        tip.scale.x = tip.scale.y = tip.scale.z = 0.05
        tip.color.g, tip.color.a = 1.0, 1.0
        return MarkerArray(markers=[body, heading, tip])


def main(args=None):
    raise SystemExit(run_node(SimNode, "sim_node", args))


if __name__ == "__main__":
    main()
