"""The benchmark's client of the ROS graph: the 'benchmark' node on the run's domain, which sets
sim_node's episode parameters, calls reset, follows the episode and event topics, waits for
the graph (publishers, subscribers, nodes, a controller's readiness), refuses a foreign
run sharing its domain and namespace and any publisher of `cmd_wrench` but the controller's,
keeps the newest `reference` stamp (to name the node that fell silent) and asks the recorder
how far its bag is and to close it."""

import json
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import rclpy
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

from quad_eval.benchmark import INTERRUPTED, BenchmarkError
from quad_eval.ros.recorder_node import cdr_stamp_ns
from quad_sim.ros.qos import EVENT_QOS
from quad_sim.ros.spin import make_executor

NEWEST_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
"""The benchmark's own `reference` subscription: only the newest stamp matters."""
ABORT_GRACE_S = 5.0
"""Seconds an aborted episode waits for a node process to show that it died."""


@dataclass
class Orchestrator:
    """Talks to the graph: sets the sim's parameters, calls reset, waits for episode ends."""

    node: object
    executor: object
    namespace: str
    run_id: str = ""
    ends: dict = field(default_factory=dict)
    events: list = field(default_factory=list)
    foreign: list = field(default_factory=list)
    """Episode events of another run seen on our topics (another simulator in our graph)."""
    reference_ns: int = -1
    """Newest stamp (ns) seen on `reference`."""

    @classmethod
    def start(cls, domain_id: int, namespace: str, run_id: str) -> "Orchestrator":
        """rclpy initialised on the run's domain without its signal handlers (Ctrl-C and
        SIGTERM are the benchmark's to handle), one executor, and the 'benchmark' node on it."""
        rclpy.init(domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
        executor = make_executor()
        node = rclpy.create_node("benchmark", namespace=namespace, start_parameter_services=False)
        executor.add_node(node)
        return cls(node, executor, namespace, run_id)

    def close(self):
        """Destroy the node and shut rclpy down (the nodes are stopped by their host first)."""
        self.node.destroy_node()
        rclpy.try_shutdown()

    def __post_init__(self):
        ns = self.namespace.rstrip("/")
        self.set_params = self.node.create_client(SetParameters, f"{ns}/sim_node/set_parameters")
        self.reset = self.node.create_client(Trigger, f"{ns}/reset")
        self.node.create_subscription(String, f"{ns}/episode", self._on_episode, EVENT_QOS)
        self.node.create_subscription(String, f"{ns}/events", self._on_event, EVENT_QOS)
        self.node.create_subscription(
            MultiDOFJointTrajectory, f"{ns}/reference", self._on_reference, NEWEST_QOS, raw=True
        )
        self.cmd_topic = f"{ns}/cmd_wrench"
        self.recorder = {
            w: self.node.create_client(Trigger, f"{ns}/recorder_node/{w}")
            for w in ("status", "close")
        }

    def _on_reference(self, data: bytes):
        self.reference_ns = max(self.reference_ns, cdr_stamp_ns(data))

    def _on_episode(self, msg):
        data = json.loads(msg.data)
        if data.get("run_id", "") != self.run_id:
            self.foreign.append(data)
            return
        if data.get("event") == "end":
            self.ends[data["episode_id"]] = data

    def _on_event(self, msg):
        self.events.append(json.loads(msg.data))

    def check_foreign(self):
        if self.foreign:
            other = self.foreign[0]
            raise BenchmarkError(
                f"foreign episode event on {self.namespace.rstrip('/')}/episode from run "
                f"'{other.get('run_id', '')}' (this run is '{self.run_id}'): another simulator "
                "shares this ROS domain and namespace, so commands and episodes would mix; use "
                "the default isolated domain or another --domain-id / --namespace"
            )

    def command_publishers(self) -> list[str]:
        """Fully qualified names of the nodes publishing `cmd_wrench` (as discovered so far)."""
        return sorted(
            f"{i.node_namespace.rstrip('/')}/{i.node_name}"
            for i in self.node.get_publishers_info_by_topic(self.cmd_topic)
        )

    def check_commanders(self, controller: str):
        """Refuse any publisher of `cmd_wrench` but the controller node `controller` (once)."""
        names = self.command_publishers()
        own = f"{self.namespace.rstrip('/')}/{controller}"
        if own in names:
            names.remove(own)
        if names:
            raise BenchmarkError(
                f"foreign publisher on {self.cmd_topic}: {', '.join(names)} (the controller is "
                f"{own}): another process could fly the vehicle; stop it, or use the default "
                "isolated domain or another --domain-id / --namespace"
            )

    def wait_sole_commander(self, host, controller: str, timeout: float):
        """Wait until the controller node is the only publisher of `cmd_wrench` (a controller
        of this run that left may linger in the graph a moment), else refuse the others."""
        own = f"{self.namespace.rstrip('/')}/{controller}"
        deadline = time.monotonic() + timeout
        while self.command_publishers() != [own]:
            host.check(f"while waiting for {controller} to be the only command publisher")
            if time.monotonic() > deadline:
                self.check_commanders(controller)
                return
            self.spin(0.05)

    def recorder_request(self, which: str, timeout: float) -> dict | None:
        """The recorder's JSON answer to ~/status or ~/close, None when none came in time (a
        frozen or dead recorder, or its service not discovered yet)."""
        client = self.recorder[which]
        future = client.call_async(Trigger.Request())
        deadline = time.monotonic() + timeout
        while not future.done() and time.monotonic() < deadline:
            self.spin_once(min(0.05, max(0.0, deadline - time.monotonic())))
        if not future.done():
            client.remove_pending_request(future)
            return None
        return json.loads(future.result().message)

    def spin_once(self, timeout: float):
        """One executor turn; an exception raised by a node of this process (--single-process)
        becomes one line naming it instead of a traceback."""
        try:
            self.executor.spin_once(timeout_sec=timeout)
        except (KeyboardInterrupt, BenchmarkError):
            raise
        except Exception as exc:
            if INTERRUPTED.is_set():  # Ctrl-C inside a native call: surfaced as another error
                raise KeyboardInterrupt from None
            raise BenchmarkError(_in_process_failure(exc)) from None
        self.check_foreign()

    def spin(self, seconds: float):
        """Run the executor (this thread) for about `seconds`."""
        deadline = time.monotonic() + seconds
        while True:
            self.spin_once(max(0.0, min(0.05, deadline - time.monotonic())))
            if time.monotonic() >= deadline:
                return

    def call(self, client, request, timeout: float, what: str):
        future = client.call_async(request)
        deadline = time.monotonic() + timeout
        while not future.done() and time.monotonic() < deadline:
            self.spin_once(min(0.05, max(0.0, deadline - time.monotonic())))
        if not future.done():
            raise BenchmarkError(f"{what}: no answer from {client.srv_name} within {timeout} s")
        return future.result()

    def wait_graph(self, host, expect: dict, timeout: float, what: str):
        """Wait until each topic has at least the given (publishers, subscribers)."""
        deadline = time.monotonic() + timeout
        while True:
            host.check(f"while waiting for {what}")
            missing = []
            for topic, (pubs, subs) in expect.items():
                p, s = self.node.count_publishers(topic), self.node.count_subscribers(topic)
                if topic.endswith("/odom") and p > 1:
                    raise BenchmarkError(
                        f"{p} simulators publish {topic}: another run shares this ROS domain "
                        "and namespace; use the default isolated domain or another "
                        "--domain-id / --namespace"
                    )
                if p < pubs or s < subs:
                    missing.append(f"{topic} ({p}/{pubs} publishers, {s}/{subs} subscribers)")
            if not missing:
                return
            if time.monotonic() > deadline:
                raise BenchmarkError(f"{what}: not ready within {timeout} s: {', '.join(missing)}")
            self.spin(0.05)

    def wait_node(self, host, name: str, present: bool, timeout: float):
        """Wait until node `name` is (or is no longer) in the graph."""
        ns = "/" + self.namespace.strip("/")
        deadline = time.monotonic() + timeout
        while ((name, ns) in self.node.get_node_names_and_namespaces()) != present:
            host.check(f"while waiting for node {name}")
            if time.monotonic() > deadline:
                what = "did not appear" if present else "did not leave"
                raise BenchmarkError(f"node {name} {what} within {timeout} s")
            self.spin(0.05)

    def wait_ready(self, host, node: str, timeout: float):
        """Wait for the controller's 'controller_ready' event (its command reaches sim and
        recorder), so that no command of the first episode is lost to discovery."""
        deadline = time.monotonic() + timeout
        seen = len(self.events)
        while not any(
            e.get("kind") == "controller_ready" and e.get("node") == node
            for e in self.events[seen:]
        ):
            host.check(f"while waiting for {node} to be ready")
            if time.monotonic() > deadline:
                raise BenchmarkError(f"{node} not ready within {timeout} s")
            self.spin(0.05)

    def wait_recorded(self, host, topic: str, timeout: float, what: str):
        """Wait until the recorder's subscription to `topic` has matched every publisher the
        graph shows (a publisher matched only on its own side can still lose its first
        messages to the recorder: discovery completes on each side separately)."""
        deadline = time.monotonic() + timeout
        while True:
            host.check(f"while waiting for the recorder to match {what}")
            wanted = self.node.count_publishers(topic)
            status = self.recorder_request("status", min(2.0, max(0.1, timeout)))
            got = ((status or {}).get("matched_publishers") or {}).get(topic)
            if status is not None and (got is None or wanted >= 1 and got >= wanted):
                return  # got None: a recorder that does not report matches (or the topic)
            if time.monotonic() > deadline:
                raise BenchmarkError(
                    f"recorder_node has matched {got} of the {wanted} publisher(s) of {topic} "
                    f"({what}) within {timeout} s"
                )
            self.spin(0.05)

    def run_episode(self, host, params: dict, timeout: float, controller: str) -> dict:
        """Set the episode's parameters on sim_node, reset it (retried while discovery still
        matches subscribers) and wait for the episode's end event, refusing a publisher of
        `cmd_wrench` but the node `controller`; returns the end event."""
        req = SetParameters.Request()
        req.parameters = [Parameter(k, value=v).to_parameter_msg() for k, v in params.items()]
        assert all(isinstance(p, ParameterMsg) for p in req.parameters)
        res = self.call(self.set_params, req, 10.0, "setting the episode parameters")
        bad = [r.reason for r in res.results if not r.successful]
        if bad:
            raise BenchmarkError(f"sim_node refused the episode parameters: {'; '.join(bad)}")
        deadline = time.monotonic() + 30.0
        while True:
            res = self.call(self.reset, Trigger.Request(), 10.0, "resetting the simulator")
            if res.success or not res.message.startswith("not ready"):
                break
            if time.monotonic() > deadline:
                break
            self.spin(0.1)  # discovery still matching subscribers: retry
        if not res.success:
            raise BenchmarkError(f"sim_node could not start the episode: {res.message}")
        eid = json.loads(res.message)["episode_id"]
        deadline = time.monotonic() + timeout
        last_check = time.monotonic()
        while eid not in self.ends:
            self.spin_once(0.05)
            if time.monotonic() - last_check > 0.2:
                last_check = time.monotonic()
                host.check(f"during episode {params.get('episode_index')} ({params.get('label')})")
                self.check_commanders(controller)
                if time.monotonic() > deadline:
                    raise BenchmarkError(
                        f"episode {params.get('episode_index')} ({params.get('label')}) did not "
                        f"end within {timeout:g} s (--episode-timeout; default (steps + 1) x "
                        "--timeout + 30 s in lockstep) although the simulator's per-step "
                        "watchdog did not fire"
                    )
        self.check_commanders(controller)
        end = self.ends[eid]
        if end.get("status") == "aborted":
            self._name_a_dead_node(host, params)
        return end

    def _name_a_dead_node(self, host, params: dict):
        """An aborted episode is most often a node that died: a crashing Python node can take
        seconds to unwind on a loaded machine, longer than the simulator's per-step watchdog,
        so give its process ABORT_GRACE_S to exit and, if one does, fail naming it (rather than
        the simulator's guess 'controller silent or dead?')."""
        deadline = time.monotonic() + ABORT_GRACE_S
        while time.monotonic() < deadline:
            host.check(f"during episode {params.get('episode_index')} ({params.get('label')})")
            self.spin_once(0.1)


def _in_process_failure(exc: Exception) -> str:
    """One line for an exception a node raised inside this process: where and what."""
    frames = traceback.extract_tb(exc.__traceback__)
    ours = [f for f in frames if "/rclpy/" not in f.filename] or frames
    where = f" at {Path(ours[-1].filename).name}:{ours[-1].lineno}" if ours else ""
    return f"a node in this process (--single-process) raised {type(exc).__name__}: {exc}{where}"
