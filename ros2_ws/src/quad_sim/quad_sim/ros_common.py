"""What every node of the stack shares: QoS profiles, typed parameters validated on set, the
episode-event format, the control-time grid and the node entry point.

QoS (chosen on purpose, documented in docs/ros_interface.md):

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

import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from quad_sim.process_owner import owner_alive, owner_pid
from quad_sim.vehicles import load_vehicle

STATE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                       reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
LATEST_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                        reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=DurabilityPolicy.VOLATILE)
COMMAND_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
EVENT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
MARKER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
LATCHED_MARKER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                                reliability=ReliabilityPolicy.RELIABLE,
                                durability=DurabilityPolicy.TRANSIENT_LOCAL)

CLOCK_MODES = ("realtime", "lockstep")
DTYPES = ("float64", "float32")
DEFAULT_NAMESPACE = "/quad"

WORLD_FRAME = "world"
BASE_FRAME = "base_link"
EE_FRAME = "ee_link"


class StartupError(Exception):
    """A node cannot start (bad parameter, unknown vehicle, missing file): reported and exit 2."""


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class Param:
    """One declared, typed ROS parameter. `check(value)` returns an error text or None."""

    name: str
    default: Any
    description: str
    check: Callable[[Any], str | None] | None = None
    read_only: bool = False


def vehicle_check(value) -> str | None:
    """Parameter check: a built-in vehicle name or a loadable vehicle YAML file."""
    try:
        load_vehicle(value)
    except (ValueError, FileNotFoundError) as exc:
        return str(exc)
    return None


def one_of(*choices) -> Callable[[Any], str | None]:
    return lambda v: None if v in choices else f"must be one of {list(choices)}, got {v!r}"


def positive(v) -> str | None:
    return None if isinstance(v, (int, float)) and math.isfinite(v) and v > 0 else \
        f"must be a positive finite number, got {v!r}"


def non_negative(v) -> str | None:
    return None if isinstance(v, (int, float)) and math.isfinite(v) and v >= 0 else \
        f"must be a non-negative finite number, got {v!r}"


def in_range(lo, hi) -> Callable[[Any], str | None]:
    return lambda v: None if lo <= v < hi else f"must be in [{lo}, {hi}), got {v!r}"


def declare_parameters(node, params: Sequence[Param],
                       cross_check: Callable[[dict], str | None] | None = None) -> None:
    """Declare typed parameters (never auto-declared), validate their start-up values and every
    later set through a set-parameters callback. Raises StartupError on a bad start-up value or
    an override that names no declared parameter."""
    from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
    from rclpy.exceptions import InvalidParameterTypeException

    by_name = {p.name: p for p in params}
    for p in params:
        descriptor = ParameterDescriptor(description=p.description, read_only=p.read_only,
                                         type=Parameter.Type.from_parameter_value(p.default).value)
        try:
            node.declare_parameter(p.name, p.default, descriptor)
        except InvalidParameterTypeException as exc:
            raise StartupError(f"parameter '{p.name}': wrong type ({exc}); expected "
                               f"{type(p.default).__name__}, e.g. {p.default!r}") from None
    overrides = set(getattr(node, "_parameter_overrides", {}) or {})
    unknown = sorted(overrides - set(by_name) - {"use_sim_time", "start_type_description_service"})
    if unknown:
        raise StartupError(f"unknown parameter(s) {unknown}; declared: {sorted(by_name)}")
    values = {p.name: node.get_parameter(p.name).value for p in params}
    for p in params:
        if p.check is not None:
            why = p.check(values[p.name])
            if why:
                raise StartupError(f"invalid parameter '{p.name}': {why}")
    if cross_check is not None:
        why = cross_check(values)
        if why:
            raise StartupError(f"invalid parameters: {why}")

    def on_set(changes):
        new = {p.name: node.get_parameter(p.name).value for p in params}
        for change in changes:
            spec = by_name.get(change.name)
            if spec is None:
                continue
            if spec.check is not None:
                why = spec.check(change.value)
                if why:
                    return SetParametersResult(successful=False,
                                               reason=f"parameter '{change.name}': {why}")
            new[change.name] = change.value
        if cross_check is not None:
            why = cross_check(new)
            if why:
                return SetParametersResult(successful=False, reason=why)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)


def parameter_values(node, names: Sequence[str]) -> dict:
    return {n: node.get_parameter(n).value for n in names}


# ----------------------------------------------------------------------------- time grid
def dt_ns(seconds: float) -> int:
    return int(round(seconds * 1e9))


@dataclass(frozen=True)
class EpisodeInfo:
    """An episode as announced by the simulator on `episode` (see `episode_event`)."""

    data: dict

    @property
    def episode_id(self) -> int:
        return int(self.data["episode_id"])

    @property
    def start_ns(self) -> int:
        return int(self.data["start_ns"])

    @property
    def control_dt_ns(self) -> int:
        return dt_ns(self.data["control_dt"])

    @property
    def steps(self) -> int:
        return int(self.data["steps"])

    @property
    def end_ns(self) -> int:
        return self.start_ns + self.steps * self.control_dt_ns

    def control_step(self, stamp_ns: int) -> int | None:
        """Control step k of a stamp on this episode's grid (0..steps), else None."""
        offset = stamp_ns - self.start_ns
        if offset < 0 or offset > self.steps * self.control_dt_ns:
            return None
        k, rem = divmod(offset, self.control_dt_ns)
        return int(k) if rem == 0 else None

    def covers(self, stamp_ns: int) -> bool:
        return self.start_ns <= stamp_ns <= self.end_ns


def episode_event(**fields) -> str:
    """JSON text of an episode event (std_msgs/String on `episode`)."""
    return json.dumps(fields, sort_keys=True, allow_nan=False, default=str)


def parse_event(text: str) -> dict:
    return json.loads(text)


# ----------------------------------------------------------------------------- entry point
def run_node(make_node: Callable[[], Any], name: str, args=None) -> int:
    """Spin one node the way the ROS 2 demos do; a StartupError (or ValueError /
    FileNotFoundError from the pure packages) is reported in one clear line, exit code 2.
    SIGINT and SIGTERM shut the node down cleanly (its destroy_node runs)."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = make_node()
        executor = make_executor()
        executor.add_node(node)
        # spin_once in a loop, not spin(): the EventsExecutor's spin() does not return when
        # SIGINT / SIGTERM shut the context down; rclpy.ok() turns False then.
        owner, next_check = owner_pid(), 0.0
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
            if owner and time.monotonic() >= next_check:
                next_check = time.monotonic() + 0.5
                if not owner_alive(owner):
                    print(f"[{name}] the run that started this node (pid {owner}) is gone: "
                          "shutting down", file=sys.stderr, flush=True)
                    break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (StartupError, ValueError, FileNotFoundError, KeyError) as exc:
        print(f"[{name}] ERROR: {exc}", file=sys.stderr, flush=True)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def make_executor():
    """rclpy's EventsExecutor (C++; a fraction of the per-callback overhead of the default
    SingleThreadedExecutor, which dominated the lockstep loop); QUAD_EXECUTOR=single forces the
    classic one."""
    import os

    import rclpy.executors

    if os.environ.get("QUAD_EXECUTOR", "events") != "single":
        try:
            from rclpy.experimental import EventsExecutor

            return EventsExecutor()
        except ImportError:
            pass
    return rclpy.executors.SingleThreadedExecutor()
