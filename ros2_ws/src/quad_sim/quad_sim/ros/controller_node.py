"""The ROS glue every controller node shares (gc_node, policy_node, or any Controller).

A ControllerNode declares the common parameters, subscribes `odom` (or `ee_odom`),
`reference` and `episode`, publishes `cmd_wrench`, and at each control step builds the same
Observation the batched rollout builds (quad_sim.control_interface.observe) and calls the
Controller (batch 1). The command is stamped with the odometry stamp it answers (the lockstep
handshake). Which step is due, in each clock mode, is decided by the pure
quad_sim.control_session.ControlSession; this node only converts messages and publishes.

Subclasses (or `python -m quad_sim.ros.controller_node -p factory:=module:function
[-p params_file:=PARAMS.yaml]`) provide
`make_controller(values, vehicle, dtype) -> (Controller, info dict)`.
"""

import time

import torch
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from std_msgs.msg import String
from trajectory_msgs.msg import MultiDOFJointTrajectory

from quad_sim.control_interface import observe
from quad_sim.control_session import Act, ControlSession, Rejected, Resend, Reset
from quad_sim.lockstep import CLOCK_MODES, episode_event, parse_event
from quad_sim.ros.conversions import Batch1Inputs, stamp_to_ns, wrench_message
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
from quad_sim.stats import percentiles
from quad_sim.tasks import CONTROL_DT, HORIZON
from quad_sim.vehicles import load_vehicle
from quad_sim.warp_core import warm_up

COMMON_PARAMS = [
    Param(
        "vehicle",
        "quadrotor",
        "vehicle the controller is built for (name or YAML)",
        vehicle_check,
        read_only=True,
    ),
    Param("clock_mode", "lockstep", "realtime | lockstep", one_of(*CLOCK_MODES), read_only=True),
    Param(
        "trigger",
        "odom",
        "realtime: act on control-grid odometry ('odom') or a wall timer ('timer')",
        one_of("odom", "timer"),
        read_only=True,
    ),
    Param(
        "input",
        "com",
        "state input: 'com' (odom) or 'ee' (ee_odom; the COM state is "
        "reconstructed with the vehicle's EE offset)",
        one_of("com", "ee"),
        read_only=True,
    ),
    Param(
        "dtype", "float64", "controller dtype: float64 | float32", one_of(*DTYPES), read_only=True
    ),
    Param(
        "min_command_subscribers",
        1,
        "announce 'controller_ready' on `events` once cmd_wrench "
        "has this many matched subscribers (the benchmark asks 2: sim and recorder) and each "
        "input topic a matched publisher (0: at once)",
        lambda v: None if v >= 0 else f"must be >= 0, got {v}",
        read_only=True,
    ),
    Param(
        "horizon",
        HORIZON,
        "reference points used after point 0",
        lambda v: None if 0 <= v <= 100 else f"must be in [0, 100], got {v}",
        read_only=True,
    ),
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
        self.horizon = get("horizon")
        self.ee_offset = torch.tensor(self.vehicle.ee_offset, dtype=self.dtype)
        self.input_offset = self.vehicle.ee_offset if get("input") == "ee" else None
        self.inputs = Batch1Inputs(self.horizon, self.dtype)  # staging, refilled per step
        self.command_msg = WrenchStamped()  # reused: publish serializes
        try:
            self.controller, self.info = self.make_controller(
                {p.name: get(p.name) for p in self.extra_params}, self.vehicle, self.dtype
            )
        except (ValueError, FileNotFoundError, KeyError, ImportError) as exc:
            raise StartupError(str(exc)) from None
        warm_up(dtypes=(self.dtype,))  # this node's kernels loaded now, not in the first step
        lockstep = get("clock_mode") == "lockstep"
        timer_mode = not lockstep and get("trigger") == "timer"
        self.session = ControlSession(get("clock_mode"), timer_mode, self.vehicle.name)
        self.pub_cmd = self.create_publisher(WrenchStamped, "cmd_wrench", COMMAND_QOS)
        self.pub_events = self.create_publisher(String, "events", EVENT_QOS)
        qos = STATE_QOS if lockstep else LATEST_QOS
        state_topic = "ee_odom" if get("input") == "ee" else "odom"
        self.inputs_subscribed = (
            self.create_subscription(Odometry, state_topic, self._on_odom, qos),
            self.create_subscription(MultiDOFJointTrajectory, "reference", self._on_reference, qos),
            self.create_subscription(String, "episode", self._on_episode, EVENT_QOS),
        )
        self.act_times: list[float] = []
        if timer_mode:
            self.create_timer(CONTROL_DT, lambda: self._run(self.session.on_timer()))
        self.stopped = False
        self.ready_timer = self.create_timer(0.05, self._check_ready)
        self.get_logger().info(f"controller built: {self.info}")

    def param(self, name):
        return self.get_parameter(name).value

    def make_controller(self, values: dict, vehicle, dtype):
        raise NotImplementedError

    def destroy_node(self):
        # an executor may still deliver queued callbacks of a node removed from it
        self.stopped = True
        super().destroy_node()

    def _check_ready(self):
        """Announce readiness once cmd_wrench reaches its subscribers and each input
        (state, reference, episode) has matched a publisher on this node's side too (discovery
        is async and completes on each side separately)."""
        wanted = self.param("min_command_subscribers")
        if (
            not self.stopped
            and self.pub_cmd.get_subscription_count() >= wanted
            and (wanted == 0 or all(s.get_publisher_count() for s in self.inputs_subscribed))
        ):
            self.ready_timer.cancel()
            self._publish_event(kind="controller_ready", controller=self.info)

    # ------------------------------------------------------------------ inputs
    def _on_episode(self, msg: String):
        data = parse_event(msg.data)
        if data.get("event") == "end" and not self.stopped:
            self._report_stats(data)
        self._run(self.session.on_episode(data))

    def _on_odom(self, msg: Odometry):
        self._run(self.session.on_state(stamp_to_ns(msg.header.stamp), msg))

    def _on_reference(self, msg: MultiDOFJointTrajectory):
        self._run(self.session.on_reference(stamp_to_ns(msg.header.stamp), msg))

    # ------------------------------------------------------------------ outputs
    def _run(self, actions: list):
        if self.stopped:
            return
        for action in actions:
            if isinstance(action, Act):
                self._act(action)
            elif isinstance(action, Resend):
                self.pub_cmd.publish(action.command)
            elif isinstance(action, Reset):
                self.controller.reset(torch.ones(1, dtype=torch.bool))
            elif isinstance(action, Rejected):
                self.get_logger().error(f"vehicle_mismatch: {action.reason}")
                self._publish_event(kind="vehicle_mismatch", detail=action.reason)

    def _act(self, act: Act):
        t0 = time.perf_counter()
        inputs = self.inputs
        obs = observe(
            inputs.state(act.state, self.input_offset),
            self.ee_offset,
            inputs.window(act.reference),
            inputs.time(act.time_s),
        )
        command = wrench_message(
            act.stamp_ns, self.controller.act(obs)[0].tolist(), self.command_msg
        )
        self.pub_cmd.publish(command)
        self.session.sent(command)
        self.act_times.append(time.perf_counter() - t0)

    def _publish_event(self, **fields):
        self.pub_events.publish(
            String(data=episode_event(node=self.get_fully_qualified_name(), **fields))
        )

    def _report_stats(self, end: dict):
        times, self.act_times = self.act_times, []
        if times:
            ms = percentiles([t * 1e3 for t in times])
            self._publish_event(
                kind="controller_stats",
                episode_id=end.get("episode_id"),
                controller=self.info,
                steps=len(times),
                act_ms_p50=ms["p50"],
                act_ms_p99=ms["p99"],
                act_ms_max=ms["max"],
            )


class FactoryControllerNode(ControllerNode):
    """Any Controller given as `factory:=module:function` (quad_sim.controller_factory), with
    the params of `params_file:=PARAMS.yaml` when given (the file may name the factory alone)."""

    extra_params = [
        Param(
            "factory",
            "",
            "module:function returning a Controller for (vehicle, dtype, "
            "device, **params); empty: the one params_file names",
            lambda v: None if v == "" or ":" in v else f"must be 'module:function', got {v!r}",
            read_only=True,
        ),
        Param(
            "params_file",
            "",
            "controller parameter file (YAML: factory, params, metadata) "
            "whose params are passed to the factory",
            read_only=True,
        ),
    ]

    def __init__(self, **kwargs):
        super().__init__("controller_node", **kwargs)

    def make_controller(self, values, vehicle, dtype):
        from quad_sim.controller_factory import build_factory_controller, resolve

        if not values["factory"] and not values["params_file"]:
            raise ValueError("give factory:=module:function or params_file:=PARAMS.yaml")
        spec, params, file = resolve(values["factory"], values["params_file"])
        controller = build_factory_controller(spec, vehicle, dtype, params=params)
        info = {"kind": "factory", "source": spec}
        if file:
            info["params_file"] = file
        return controller, info


def main(args=None):
    raise SystemExit(run_node(FactoryControllerNode, "controller_node", args))


if __name__ == "__main__":
    main()
