"""The ROS glue every controller node shares (gc_node, policy_node, or any Controller).

A ControllerNode declares the common parameters, subscribes `odom` (or `ee_odom`),
`reference` and `episode`, publishes `cmd_wrench`, and at each control step builds the same
Observation the batched rollout builds (quad_sim.control_interface.observe) and calls the Controller
(batch 1). The command is stamped with the odometry stamp it answers — the lockstep handshake:
the simulator steps when the command stamped t_k arrives.

Clock modes, one code path (`_try_act(stamp)`):
* lockstep: acts when the odometry and the reference stamped t_k (a control step of a known
  episode) have both arrived; anything newer than the known episode waits for its `episode`
  event, which also resets the controller's memory (Controller.reset).
* realtime, trigger 'odom' (default): acts on every odometry on the control grid, with the
  latest reference held (zero-order hold) — the lowest odom -> command latency;
  trigger 'timer': a wall timer at the control rate acts on the latest odometry.

Subclasses (or `python -m quad_sim.ros.controller_node -p factory:=module:function`) provide
`make_controller(values, vehicle, dtype) -> (Controller, info dict)`.
"""

import importlib
import time

import torch
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from std_msgs.msg import String
from trajectory_msgs.msg import MultiDOFJointTrajectory

from quad_sim.control_interface import observe
from quad_sim.lockstep import CLOCK_MODES, EpisodeInfo, episode_event, parse_event
from quad_sim.ros.conversions import (
    com_arrays_from_odometry,
    stamp_to_ns,
    state_from_arrays,
    window_from_reference,
    wrench_message,
)
from quad_sim.ros.params import (
    DTYPES,
    Param,
    StartupError,
    declare_parameters,
    one_of,
    vehicle_check,
)
from quad_sim.ros.qos import COMMAND_QOS, EVENT_QOS, LATEST_QOS, STATE_QOS
from quad_sim.ros.spin import run_node
from quad_sim.tasks import CONTROL_DT, HORIZON
from quad_sim.vehicles import load_vehicle
from quad_sim.warp_core import warm_up

COMMON_PARAMS = [
    Param("vehicle", "quadrotor", "vehicle the controller is built for (name or YAML)",
          vehicle_check, read_only=True),
    Param("clock_mode", "lockstep", "realtime | lockstep", one_of(*CLOCK_MODES), read_only=True),
    Param("trigger", "odom", "realtime: act on control-grid odometry ('odom') or a wall timer "
          "('timer')", one_of("odom", "timer"), read_only=True),
    Param("input", "com", "state input: 'com' (odom) or 'ee' (ee_odom; the COM state is "
          "reconstructed with the vehicle's EE offset)", one_of("com", "ee"), read_only=True),
    Param("dtype", "float64", "controller dtype: float64 | float32", one_of(*DTYPES),
          read_only=True),
    Param("min_command_subscribers", 1, "announce 'controller_ready' on `events` once cmd_wrench "
          "has this many matched subscribers (the benchmark asks 2: sim and recorder)",
          lambda v: None if v >= 0 else f"must be >= 0, got {v}", read_only=True),
    Param("horizon", HORIZON, "reference points used after point 0",
          lambda v: None if 0 <= v <= 100 else f"must be in [0, 100], got {v}", read_only=True),
]


class ControllerNode(Node):
    """Base node; `extra_params` and `make_controller` are what a subclass adds."""

    extra_params: list[Param] = []

    def __init__(self, name: str, **kwargs):
        super().__init__(name, **kwargs)
        declare_parameters(self, COMMON_PARAMS + self.extra_params)
        get = self.param
        torch.set_num_threads(1)
        self.vehicle = load_vehicle(get("vehicle"))
        self.dtype = torch.float64 if get("dtype") == "float64" else torch.float32
        self.clock_mode = get("clock_mode")
        self.horizon = get("horizon")
        self.ee_offset = torch.tensor(self.vehicle.ee_offset, dtype=self.dtype)
        self.input_offset = self.vehicle.ee_offset if get("input") == "ee" else None
        try:
            self.controller, self.info = self.make_controller(
                {p.name: get(p.name) for p in self.extra_params}, self.vehicle, self.dtype)
        except (ValueError, FileNotFoundError, KeyError, ImportError) as exc:
            raise StartupError(str(exc)) from None
        warm_up()  # Warp kernels loaded now, not in the first control step
        self.pub_cmd = self.create_publisher(WrenchStamped, "cmd_wrench", COMMAND_QOS)
        self.pub_events = self.create_publisher(String, "events", EVENT_QOS)
        lockstep = self.clock_mode == "lockstep"
        state_topic = "ee_odom" if get("input") == "ee" else "odom"
        self.create_subscription(Odometry, state_topic, self._on_odom,
                                 STATE_QOS if lockstep else LATEST_QOS)
        self.create_subscription(MultiDOFJointTrajectory, "reference", self._on_reference,
                                 STATE_QOS if lockstep else LATEST_QOS)
        self.create_subscription(String, "episode", self._on_episode, EVENT_QOS)
        self.episode: EpisodeInfo | None = None
        self.odom: dict[int, Odometry] = {}
        self.refs: dict[int, MultiDOFJointTrajectory] = {}
        self.latest_ref = None
        self.latest_odom = None
        self.answered = None
        self.last_command = None
        self.act_times: list[float] = []
        self.timer_mode = not lockstep and get("trigger") == "timer"
        if self.timer_mode:
            self.create_timer(CONTROL_DT, self._on_timer)
        self.stopped = False
        self.ready_timer = self.create_timer(0.05, self._check_ready)
        self.get_logger().info(f"controller built: {self.info}")

    def _check_ready(self):
        """Announce readiness once cmd_wrench reaches its subscribers (discovery is async)."""
        if self.stopped:
            return
        if self.pub_cmd.get_subscription_count() >= self.param("min_command_subscribers"):
            self.ready_timer.cancel()
            self.pub_events.publish(String(data=episode_event(
                kind="controller_ready", node=self.get_fully_qualified_name(),
                controller=self.info)))

    def destroy_node(self):
        # an executor may still deliver queued callbacks of a node removed from it
        self.stopped = True
        super().destroy_node()

    def param(self, name):
        return self.get_parameter(name).value

    def make_controller(self, values: dict, vehicle, dtype):
        raise NotImplementedError

    # ------------------------------------------------------------------ inputs
    def _on_episode(self, msg: String):
        if self.stopped:
            return
        data = parse_event(msg.data)
        info = EpisodeInfo(data) if data.get("event") == "start" else None
        if data.get("event") == "end":
            self._report_stats(data)
            return
        if info is None or (self.episode is not None
                            and info.episode_id <= self.episode.episode_id):
            return
        if data.get("vehicle") != self.vehicle.name:
            self._event("vehicle_mismatch", f"episode {info.episode_id} simulates vehicle "
                        f"'{data.get('vehicle')}' but this controller is for "
                        f"'{self.vehicle.name}': not acting")
            self.episode = None
            return
        self.episode = info
        self.controller.reset(torch.ones(1, dtype=torch.bool))
        self.answered = None
        self.latest_ref = None
        self.odom = {s: m for s, m in self.odom.items() if s >= info.start_ns}
        self.refs = {s: m for s, m in self.refs.items() if s >= info.start_ns}
        for stamp in sorted(self.odom):
            self._try_act(stamp)

    def _on_odom(self, msg: Odometry):
        if self.stopped:
            return
        stamp = stamp_to_ns(msg.header.stamp)
        ep = self.episode
        if ep is not None and ep.covers(stamp) and ep.control_step(stamp) is None:
            return  # an intermediate physics step
        if self.timer_mode:
            self.latest_odom = (stamp, msg)
            return
        self.odom[stamp] = msg
        if len(self.odom) > 16:
            self.odom.pop(min(self.odom))
        self._try_act(stamp)

    def _on_reference(self, msg: MultiDOFJointTrajectory):
        if self.stopped:
            return
        stamp = stamp_to_ns(msg.header.stamp)
        if self.clock_mode == "realtime":
            if self.episode is not None and self.episode.covers(stamp):
                self.latest_ref = msg
            else:
                self.refs[stamp] = msg
                if len(self.refs) > 16:
                    self.refs.pop(min(self.refs))
            return
        self.refs[stamp] = msg
        if len(self.refs) > 16:
            self.refs.pop(min(self.refs))
        self._try_act(stamp)

    def _on_timer(self):
        if self.stopped:
            return
        if self.latest_odom is not None:
            stamp, msg = self.latest_odom
            self.odom = {stamp: msg}
            self._try_act(stamp)

    # ------------------------------------------------------------------ acting
    def _try_act(self, stamp: int):
        ep = self.episode
        if ep is None or not ep.covers(stamp):
            return
        if stamp == self.answered:
            if self.last_command is not None and stamp in self.odom:
                # the simulator re-offered a state we answered: our command may not have reached
                # it (late discovery); sending it again is harmless (stale stamps are ignored)
                self.odom.pop(stamp, None)
                self.pub_cmd.publish(self.last_command)
            return
        k = ep.control_step(stamp)
        if k is None and not self.timer_mode:
            return
        if k is not None and k >= ep.steps:
            self.odom.pop(stamp, None)
            return  # the final state of the episode: nothing to command
        odom = self.odom.get(stamp)
        if odom is None:
            return
        if self.clock_mode == "lockstep":
            ref = self.refs.get(stamp)
        else:
            ref = self.latest_ref
            if ref is None:
                # a reference of this episode may have arrived before its episode event
                ref = next((m for s, m in sorted(self.refs.items(), reverse=True)
                            if ep.covers(s)), None)
        if ref is None:
            return
        if k is None:  # timer trigger: the time of the odometry
            k = (stamp - ep.start_ns) / ep.control_dt_ns
        self._act(stamp, k * float(ep.data["control_dt"]), odom, ref)
        self.answered = stamp
        for d in (self.odom, self.refs):
            for s in [s for s in d if s <= stamp]:
                del d[s]

    def _act(self, stamp: int, t: float, odom: Odometry, ref: MultiDOFJointTrajectory):
        t0 = time.perf_counter()
        state = state_from_arrays([com_arrays_from_odometry(odom, self.input_offset)], self.dtype)
        window = window_from_reference(ref, self.horizon, self.dtype)
        obs = observe(state, self.ee_offset, window, torch.full((1,), t, dtype=self.dtype))
        wrench = self.controller.act(obs)[0].tolist()
        self.last_command = wrench_message(stamp, wrench)
        self.pub_cmd.publish(self.last_command)
        self.act_times.append(time.perf_counter() - t0)

    # ------------------------------------------------------------------ reporting
    def _event(self, kind: str, detail: str):
        self.get_logger().error(f"{kind}: {detail}")
        self.pub_events.publish(String(data=episode_event(
            kind=kind, node=self.get_fully_qualified_name(), detail=detail)))

    def _report_stats(self, end: dict):
        x = sorted(self.act_times)
        self.act_times = []
        if not x:
            return
        pick = lambda q: x[min(len(x) - 1, int(q * len(x)))] * 1e3  # noqa: E731
        self.pub_events.publish(String(data=episode_event(
            kind="controller_stats", node=self.get_fully_qualified_name(),
            episode_id=end.get("episode_id"), controller=self.info, steps=len(x),
            act_ms_p50=pick(0.5), act_ms_p99=pick(0.99), act_ms_max=x[-1] * 1e3)))


class FactoryControllerNode(ControllerNode):
    """Any Controller given as `factory:=module:function`: function(vehicle, dtype)."""

    extra_params = [Param("factory", "", "module:function returning a Controller for "
                          "(vehicle, dtype)", lambda v: None if ":" in v else
                          f"must be 'module:function', got {v!r}", read_only=True)]

    def __init__(self, **kwargs):
        super().__init__("controller_node", **kwargs)

    def make_controller(self, values, vehicle, dtype):
        module, func = values["factory"].split(":", 1)
        controller = getattr(importlib.import_module(module), func)(vehicle, dtype)
        return controller, {"kind": "factory", "source": values["factory"]}


def main(args=None):
    raise SystemExit(run_node(FactoryControllerNode, "controller_node", args))


if __name__ == "__main__":
    main()
