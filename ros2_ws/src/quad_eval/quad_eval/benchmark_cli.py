"""`ros2 run quad_eval benchmark`: run N episodes per controller through the ROS node stack and
compare them.

Starts the recorder, sim_node, trajectory_node and, one after the other, each controller node —
as separate processes (default) or all in this process on one executor (--single-process) —
runs the episodes (task, seed, indices) in lockstep (default) or real time, records everything
into one bag and writes runs/<name>/: bag/, metrics.csv, summary.md, figures/, logs/. The table
it prints is computed from the bag (quad_eval.bag_metrics), like `analyze` would.

    ros2 run quad_eval benchmark                       # GC-Opt-Liss-FF vs RL-Opt-Liss-FF, 20 eps
    ros2 run quad_eval benchmark --controllers gc:GC-Man-Liss-FF,gc,rl --episodes 5
    ros2 run quad_eval benchmark --controllers factory:my_module:make   # any Controller
"""

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from quad_eval.run_isolation import OWNER_ENV, DomainLease, child_preexec

DEFAULT_GAINS = "GC-Opt-Liss-FF"
DEFAULT_POLICY = "RL-Opt-Liss-FF"
NODE_MODULES = {
    "sim_node": "quad_sim.ros.sim_node",
    "trajectory_node": "quad_sim.ros.trajectory_node",
    "ball_node": "quad_sim.ros.ball_node",
    "recorder_node": "quad_eval.ros.recorder_node",
    "gc_node": "quad_gc.ros.gc_node",
    "policy_node": "quad_rl.ros.policy_node",
    "controller_node": "quad_sim.ros.controller_node",
}


class BenchmarkError(Exception):
    pass


@dataclass
class ControllerSpec:
    kind: str
    """'gc', 'rl' or 'factory'."""
    source: str
    label: str

    @property
    def node(self) -> str:
        return {"gc": "gc_node", "rl": "policy_node", "factory": "controller_node"}[self.kind]

    def params(self) -> dict:
        key = {"gc": "gains", "rl": "policy", "factory": "factory"}[self.kind]
        return {key: self.source}


def parse_controllers(text: str, gains: str, policy: str) -> list[ControllerSpec]:
    specs = []
    for item in [s.strip() for s in text.split(",") if s.strip()]:
        kind, _, source = item.partition(":")
        if kind not in ("gc", "rl", "factory"):
            raise BenchmarkError(f"unknown controller kind '{kind}' in --controllers "
                                 f"'{text}': use gc[:GAINS], rl[:POLICY] or factory:MODULE:FUNC")
        if kind == "factory" and ":" not in source:
            raise BenchmarkError(
                f"factory controller needs 'factory:MODULE:FUNCTION', got '{item}'")
        source = source or (gains if kind == "gc" else policy)
        label = source if kind != "factory" else source.split(":")[-1]
        base, n = label, 2
        while any(s.label == label for s in specs):
            label, n = f"{base}#{n}", n + 1
        specs.append(ControllerSpec(kind, source, label))
    if not specs:
        raise BenchmarkError("--controllers names no controller")
    return specs


MAX_EPISODES = 1_000_000
"""Episodes per controller a run may ask for (a million lockstep episodes take months)."""
MAX_INDEX = 2**63 - 1
"""Seeds and episode indices are ROS int64 parameters and uint64 hash inputs."""
MAX_STEPS = 1_000_000


def check_args(args):
    """Every option checked before anything starts (no node, no run directory): one line."""
    from quad_sim.ball import parse_task
    from quad_sim.tasks import TASKS

    def finite_positive(name, value):
        if not (math.isfinite(value) and value > 0):
            raise BenchmarkError(f"{name} must be a positive number of seconds, got {value:g}")

    try:
        ball = parse_task(args.task)
    except ValueError as exc:
        raise BenchmarkError(f"--task: {exc}") from None
    if ball is None and args.task not in TASKS:
        raise BenchmarkError(f"--task must be one of {sorted(TASKS)} or ball-<time-to-catch s> "
                             f"(e.g. ball-1.53), got '{args.task}'")
    if not 1 <= args.episodes <= MAX_EPISODES:
        raise BenchmarkError(f"--episodes must be in 1..{MAX_EPISODES:,}, got {args.episodes}")
    if not 0 <= args.seed <= MAX_INDEX:
        raise BenchmarkError(f"--seed must be in 0..2^63-1, got {args.seed}")
    if not 0 <= args.first_episode <= MAX_INDEX - args.episodes:
        raise BenchmarkError(f"--first-episode must be in 0..2^63-1-episodes, got "
                             f"{args.first_episode}")
    if not 1 <= args.steps <= MAX_STEPS:
        raise BenchmarkError(f"--steps must be in 1..{MAX_STEPS:,}, got {args.steps}")
    if not (math.isfinite(args.dr_level) and 0.0 <= args.dr_level < 1.0):
        raise BenchmarkError(f"--dr-level must be in [0, 1) (0.2 = 20 %), got {args.dr_level:g}")
    finite_positive("--timeout", args.timeout)
    finite_positive("--startup-timeout", args.startup_timeout)
    if args.episode_timeout is not None:
        finite_positive("--episode-timeout", args.episode_timeout)
    if not (math.isfinite(args.max_dropped) and 0.0 <= args.max_dropped <= 1.0):
        raise BenchmarkError(f"--max-dropped must be a fraction in [0, 1], got "
                             f"{args.max_dropped:g}")
    if args.domain_id is not None and not 0 <= args.domain_id <= 232:
        raise BenchmarkError(f"--domain-id must be in 0..232, got {args.domain_id}")
    if not args.namespace.startswith("/") or args.namespace.rstrip("/") == "":
        raise BenchmarkError(f"--namespace must be an absolute name like /quad, got "
                             f"'{args.namespace}'")


def episode_deadline(args) -> float:
    """Wall seconds after which the benchmark gives up on an episode that has not ended: a
    safety net behind the simulator's own per-step watchdog (--timeout), so it allows every
    step its full --timeout (lockstep) or the episode's wall duration (real time), plus 30 s.
    --episode-timeout overrides it."""
    if args.episode_timeout is not None:
        return args.episode_timeout
    if args.clock == "lockstep":
        return (args.steps + 1) * args.timeout + 30.0
    return 2 * args.steps * 0.02 + 4 * args.timeout + 30.0


def validate(args, specs: list[ControllerSpec]):
    """Fail before starting anything: unknown vehicle, missing gains / policy."""
    from quad_sim.vehicles import load_vehicle

    try:
        vehicle = load_vehicle(args.vehicle)
    except (ValueError, FileNotFoundError) as exc:
        raise BenchmarkError(str(exc)) from None
    import torch

    for spec in specs:
        if spec.kind == "factory":
            continue
        try:
            from quad_eval.controllers import build_controller

            build_controller(spec.kind, spec.source, vehicle, dtype=torch.float64)
        except (ValueError, FileNotFoundError, KeyError, NotImplementedError) as exc:
            raise BenchmarkError(f"controller {spec.kind}:{spec.source}: {exc}") from None
    return vehicle


def run_dir_for(args) -> Path:
    """runs/<name>/, refused before anything starts when its bag exists already."""
    name = args.name or time.strftime("bench-%Y%m%d-%H%M%S", time.gmtime())
    if not name or "/" in name or name in (".", ".."):
        raise BenchmarkError(f"--name must be a plain folder name, got '{name}'")
    run_dir = Path(args.runs_dir) / name
    if (run_dir / "bag").exists():
        raise BenchmarkError(f"{run_dir / 'bag'} exists already: choose another --name")
    if run_dir.exists() and not run_dir.is_dir():
        raise BenchmarkError(f"{run_dir} exists and is not a folder: choose another --name")
    return run_dir


# ----------------------------------------------------------------------------- node hosting
def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


class ProcessHost:
    """Each node a child process (python -m MODULE --ros-args ...), logs in runs/<name>/logs."""

    def __init__(self, run_dir: Path, namespace: str, env: dict | None = None,
                 remaps: tuple = ()):
        self.run_dir, self.namespace = run_dir, namespace
        self.env = dict(os.environ if env is None else env, **{OWNER_ENV: str(os.getpid())})
        self.remaps = list(remaps)
        (run_dir / "logs").mkdir(parents=True, exist_ok=True)
        (run_dir / "params").mkdir(parents=True, exist_ok=True)
        self.procs: dict[str, subprocess.Popen] = {}

    def start(self, name: str, params: dict):
        import yaml

        pfile = self.run_dir / "params" / f"{name}.yaml"
        pfile.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
        log = open(self.run_dir / "logs" / f"{name}.log", "w")
        cmd = [sys.executable, "-m", NODE_MODULES[name], "--ros-args", "-r",
               f"__ns:={self.namespace}", *[a for r in self.remaps for a in ("-r", r)],
               "--params-file", str(pfile)]
        self.procs[name] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                            env=self.env, preexec_fn=child_preexec(os.getpid()))

    def check(self, during: str):
        for name, p in self.procs.items():
            code = p.poll()
            if code is not None:
                raise BenchmarkError(f"node '{name}' (pid {p.pid}) exited with code {code} "
                                     f"{during}; last log lines:\n{self.tail(name)}")

    def tail(self, name: str, n: int = 8) -> str:
        path = self.run_dir / "logs" / f"{name}.log"
        try:
            lines = path.read_text(errors="replace").strip().splitlines()
        except OSError:
            return "  (no log)"
        return "\n".join("  " + x for x in lines[-n:])

    def stop(self, name: str, timeout: float = 10.0):
        p = self.procs.pop(name, None)
        if p is None or p.poll() is not None:
            return
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout)
        except subprocess.TimeoutExpired:
            p.terminate()
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()

    def stop_all(self):
        for name in [n for n in self.procs if n != "recorder_node"] + ["recorder_node"]:
            self.stop(name)


class InProcessHost:
    """All nodes in this process, on the orchestrator's single executor."""

    def __init__(self, executor, namespace: str, context=None, remaps: tuple = ()):
        self.executor, self.namespace, self.context = executor, namespace, context
        self.remaps = list(remaps)
        self.nodes = {}

    def start(self, name: str, params: dict):
        import importlib

        from rclpy.parameter import Parameter

        module = importlib.import_module(NODE_MODULES[name])
        cls = {"sim_node": "SimNode", "trajectory_node": "TrajectoryNode", "ball_node": "BallNode",
               "recorder_node": "RecorderNode", "gc_node": "GcNode",
               "policy_node": "PolicyNode", "controller_node": "FactoryControllerNode"}[name]
        overrides = [Parameter(k, value=v) for k, v in params.items()]
        cli = ["--ros-args", *[a for r in self.remaps for a in ("-r", r)]] if self.remaps else None
        try:
            node = getattr(module, cls)(namespace=self.namespace, parameter_overrides=overrides,
                                        context=self.context, cli_args=cli)
        except Exception as exc:
            raise BenchmarkError(f"node '{name}' failed to start: {exc}") from None
        self.nodes[name] = node
        self.executor.add_node(node)

    def check(self, during: str):
        return None

    def stop(self, name: str, timeout: float = 10.0):
        node = self.nodes.pop(name, None)
        if node is not None:
            self.executor.remove_node(node)
            node.destroy_node()

    def stop_all(self):
        for name in [n for n in self.nodes if n != "recorder_node"] + ["recorder_node"]:
            self.stop(name)


# ----------------------------------------------------------------------------- orchestration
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

    def __post_init__(self):
        from rcl_interfaces.srv import SetParameters
        from std_msgs.msg import String
        from std_srvs.srv import Trigger

        from quad_sim.ros.qos import EVENT_QOS

        ns = self.namespace.rstrip("/")
        self.set_params = self.node.create_client(SetParameters, f"{ns}/sim_node/set_parameters")
        self.reset = self.node.create_client(Trigger, f"{ns}/reset")
        self.node.create_subscription(String, f"{ns}/episode", self._on_episode, EVENT_QOS)
        self.node.create_subscription(String, f"{ns}/events", self._on_event, EVENT_QOS)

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
                "the default isolated domain or another --domain-id / --namespace")

    def spin_once(self, timeout: float):
        """One executor turn; an exception raised by a node of this process (--single-process)
        becomes one line naming it instead of a traceback."""
        try:
            self.executor.spin_once(timeout_sec=timeout)
        except (KeyboardInterrupt, BenchmarkError):
            raise
        except Exception as exc:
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
                        "--domain-id / --namespace")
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
        while not any(e.get("kind") == "controller_ready" and e.get("node") == node
                      for e in self.events[seen:]):
            host.check(f"while waiting for {node} to be ready")
            if time.monotonic() > deadline:
                raise BenchmarkError(f"{node} not ready within {timeout} s")
            self.spin(0.05)

    def run_episode(self, host, params: dict, timeout: float) -> dict:
        from rcl_interfaces.msg import Parameter as ParameterMsg
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter
        from std_srvs.srv import Trigger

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
                if time.monotonic() > deadline:
                    raise BenchmarkError(
                        f"episode {params.get('episode_index')} ({params.get('label')}) did not "
                        f"end within {timeout:g} s (--episode-timeout; default (steps + 1) x "
                        "--timeout + 30 s in lockstep) although the simulator's per-step "
                        "watchdog did not fire")
        return self.ends[eid]


def _in_process_failure(exc: Exception) -> str:
    """One line for an exception a node raised inside this process: where and what."""
    import traceback

    frames = traceback.extract_tb(exc.__traceback__)
    ours = [f for f in frames if "/rclpy/" not in f.filename] or frames
    where = f" at {Path(ours[-1].filename).name}:{ours[-1].lineno}" if ours else ""
    return (f"a node in this process (--single-process) raised {type(exc).__name__}: {exc}"
            f"{where}")


def reference_node(task: str) -> str:
    """The node that publishes `reference` for a task: trajectory_node, or ball_node for ball
    catching ('ball-<T>'; a malformed one is refused before anything starts)."""
    from quad_sim.ball import parse_task

    try:
        return "trajectory_node" if parse_task(task) is None else "ball_node"
    except ValueError as exc:
        raise BenchmarkError(str(exc)) from None


def build_parser():
    p = argparse.ArgumentParser(prog="ros2 run quad_eval benchmark", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--controllers", default="gc,rl",
                   help="comma list of gc[:GAINS], rl[:POLICY], factory:MODULE:FUNCTION "
                        "(default: gc,rl)")
    p.add_argument("--gains", default=DEFAULT_GAINS, help="gain set of a bare 'gc'")
    p.add_argument("--policy", default=DEFAULT_POLICY, help="policy of a bare 'rl'")
    p.add_argument("--episodes", type=int, default=20, help="episodes per controller")
    p.add_argument("--first-episode", type=int, default=0, help="first episode index")
    p.add_argument("--task", default="lissajous",
                   help="lissajous | hover | ball-<time-to-catch s> (ball catching, e.g. "
                        "ball-1.53: ball_node replaces trajectory_node)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--vehicle", default="quadrotor")
    p.add_argument("--dynamics", default="simple", choices=("simple", "realistic"))
    p.add_argument("--dr-level", type=float, default=0.0)
    p.add_argument("--steps", type=int, default=500, help="control steps per episode")
    p.add_argument("--clock", default="lockstep", choices=("lockstep", "realtime"))
    p.add_argument("--single-process", action="store_true",
                   help="all nodes in this process on one executor")
    p.add_argument("--storage", default="mcap", choices=("mcap", "sqlite3"))
    p.add_argument("--name", default=None, help="run name (default: bench-<UTC time>)")
    p.add_argument("--runs-dir", default="runs")
    p.add_argument("--namespace", default="/quad")
    p.add_argument("--timeout", type=float, default=5.0,
                   help="lockstep: seconds the simulator waits for a command")
    p.add_argument("--startup-timeout", type=float, default=60.0)
    p.add_argument("--episode-timeout", type=float, default=None,
                   help="wall seconds before an episode that has not ended is given up "
                        "(default: lockstep (steps + 1) x --timeout + 30, real time "
                        "2 x steps x 0.02 + 4 x --timeout + 30)")
    p.add_argument("--max-dropped", type=float, default=0.01,
                   help="real time: a controller whose dropped commands exceed this fraction "
                        "of its control steps fails the run (default 0.01 = 1 %%)")
    p.add_argument("--domain-id", type=int, default=None,
                   help="ROS_DOMAIN_ID of the run (default: a free one of its own, 210..232 or "
                        "101..109, with discovery on this machine only)")
    p.add_argument("--dtype", default="float64", choices=("float64", "float32"))
    p.add_argument("--no-report", action="store_true", help="skip figures and summary")
    p.add_argument("--quiet", action="store_true", help="no per-episode progress")
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    # SIGINT and SIGTERM end the run keeping what was recorded, even when this process was
    # started with SIGINT ignored (a background job of a non-interactive shell)
    previous = (signal.signal(signal.SIGINT, signal.default_int_handler),
                signal.signal(signal.SIGTERM, _raise_interrupt))
    try:
        return run(args)
    except BenchmarkError as exc:
        print(f"benchmark: ERROR: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("benchmark: interrupted", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGINT, previous[0])
        signal.signal(signal.SIGTERM, previous[1])


def run(args) -> int:
    from quad_eval.run_metadata import run_metadata

    check_args(args)
    specs = parse_controllers(args.controllers, args.gains, args.policy)
    validate(args, specs)
    reference_node(args.task)
    run_dir = run_dir_for(args)
    bag_dir = run_dir / "bag"
    try:
        lease = (DomainLease.acquire() if args.domain_id is None
                 else DomainLease.fixed(args.domain_id))
    except (RuntimeError, OSError) as exc:
        raise BenchmarkError(str(exc)) from None
    try:
        return _run(args, specs, run_dir, bag_dir, lease, run_metadata)
    finally:
        lease.release()


def _run(args, specs, run_dir: Path, bag_dir: Path, lease, run_metadata) -> int:
    import uuid

    # Isolation (docs/ros_interface.md): a ROS domain of this run's own, discovery on this
    # machine only, /clock inside the namespace, and a run id every episode event carries.
    if args.domain_id is None:
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ["ROS_DOMAIN_ID"] = str(lease.domain_id)
    run_id = f"{run_dir.name}-{uuid.uuid4().hex[:8]}"
    ns = args.namespace.rstrip("/")
    clock_topic = f"{ns}/clock"
    remaps = (f"/clock:={clock_topic}",)
    run_dir.mkdir(parents=True, exist_ok=True)
    meta = run_metadata(
        controllers=[vars(s) for s in specs], task=args.task, seed=args.seed,
        episodes={"first": args.first_episode, "count": args.episodes},
        vehicle=args.vehicle, dynamics=args.dynamics, dr_level=args.dr_level, steps=args.steps,
        clock_mode=args.clock, single_process=args.single_process, dtype=args.dtype,
        storage=args.storage, run_id=run_id, ros_domain_id=lease.domain_id,
        namespace=args.namespace, clock_topic=clock_topic)
    if not args.quiet:
        print(f"benchmark: run {run_id} on ROS_DOMAIN_ID={lease.domain_id}"
              + (" (isolated; --domain-id to choose)" if args.domain_id is None else "")
              + f", namespace {args.namespace}, clock {clock_topic}", file=sys.stderr, flush=True)

    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from quad_sim.ros.spin import make_executor

    # Ctrl-C and SIGTERM unwind through `finally` below, which stops every node (the recorder
    # closes the bag), and the report is still written: rclpy's own handlers would only shut
    # the context down.
    rclpy.init(domain_id=lease.domain_id, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGTERM, _raise_interrupt)
    executor = make_executor()
    orch_node = rclpy.create_node("benchmark", namespace=args.namespace,
                                  start_parameter_services=False)
    executor.add_node(orch_node)
    orch = Orchestrator(orch_node, executor, args.namespace, run_id)
    host = (InProcessHost(executor, args.namespace, remaps=remaps) if args.single_process
            else ProcessHost(run_dir, args.namespace, remaps=remaps))
    common = {"clock_mode": args.clock}
    t_start = time.monotonic()
    error = None
    interrupted = False
    steps_done = 0
    try:
        host.start("recorder_node", {"bag": str(bag_dir), "storage": args.storage,
                                     "metadata": json.dumps(meta, default=str)})
        host.start("sim_node", common | {"vehicle": args.vehicle, "dynamics": args.dynamics,
                                         "dr_level": args.dr_level, "steps": args.steps,
                                         "lockstep_timeout": args.timeout, "dtype": args.dtype,
                                         "min_subscribers": 2, "run_id": run_id})
        # ball catching ('ball-<T>'): the ball node serves the goals and publishes the ball
        host.start(reference_node(args.task), common)
        lockstep = args.clock == "lockstep"
        orch.wait_graph(host, {f"{ns}/odom": (1, 1), f"{ns}/episode": (1, 2),
                               f"{ns}/reference": (1, 1)}
                        | ({clock_topic: (1, 2)} if lockstep else {}),
                        args.startup_timeout, "simulator, trajectory and recorder")
        for client in (orch.set_params, orch.reset):
            if not client.wait_for_service(timeout_sec=args.startup_timeout):
                raise BenchmarkError(f"service {client.srv_name} not available")
        total = len(specs) * args.episodes
        done = 0
        for spec in specs:
            host.start(spec.node, common | spec.params() | {"vehicle": args.vehicle,
                                                           "dtype": args.dtype,
                                                           "min_command_subscribers": 2})
            orch.wait_ready(host, f"{ns}/{spec.node}", args.startup_timeout)
            orch.wait_graph(host, {f"{ns}/cmd_wrench": (1, 2), f"{ns}/odom": (1, 2),
                                   f"{ns}/reference": (1, 2)},
                            args.startup_timeout, f"controller {spec.label} ({spec.node})")
            for index in range(args.first_episode, args.first_episode + args.episodes):
                params = {"task": args.task, "seed": args.seed, "episode_index": index,
                          "label": spec.label}
                t0 = time.monotonic()
                end = orch.run_episode(host, params, timeout=episode_deadline(args))
                done += 1
                steps_done += end["steps_done"]
                if end["status"] == "aborted":
                    raise BenchmarkError(f"episode {index} of {spec.label} aborted: "
                                         f"{end['error']}")
                if not args.quiet:
                    wall = time.monotonic() - t0
                    eta = (time.monotonic() - t_start) / done * (total - done)
                    print(f"[{done}/{total}] {spec.label} episode {index}: {end['status']}, "
                          f"{end['steps_done'] / wall:.0f} control steps/s, ETA {eta:.0f} s",
                          file=sys.stderr, flush=True)
            host.stop(spec.node)
            orch.wait_node(host, spec.node, False, args.startup_timeout)
    except BenchmarkError as exc:
        error = exc
        print(f"benchmark: ERROR: {exc}", file=sys.stderr, flush=True)
    except KeyboardInterrupt:
        interrupted = True
        error = BenchmarkError("interrupted (SIGINT / SIGTERM) after "
                               f"{steps_done} control steps")
        print(f"benchmark: {error}: stopping the nodes, keeping what was recorded",
              file=sys.stderr, flush=True)
    finally:
        # a second Ctrl-C must not abandon the nodes half-stopped
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        try:
            host.stop_all()
            orch_node.destroy_node()
            rclpy.try_shutdown()
        finally:
            signal.signal(signal.SIGINT, previous)
            signal.signal(signal.SIGTERM, _raise_interrupt)
    wall = time.monotonic() - t_start
    faults = [e for e in orch.events
              if e.get("kind") not in ("controller_stats", "controller_ready")]
    for e in faults[:10]:
        print(f"benchmark: event from {e.get('node')}: {e.get('kind')}: {e.get('detail')}",
              file=sys.stderr)
    if error is not None:
        print(f"benchmark: ERROR: {error}\nbenchmark: the bag keeps everything recorded before: "
              f"{bag_dir}", file=sys.stderr)
    code = report(args, run_dir, bag_dir, wall, steps_done, error)
    return 130 if interrupted else code


def report(args, run_dir: Path, bag_dir: Path, wall: float, steps: int, error) -> int:
    from quad_eval.bag import BagError
    from quad_eval.bag_metrics import analyze_bag, timing_summary
    from quad_eval.bag_report import format_table, format_timing_table, summary_rows, write_report

    try:
        result = analyze_bag(bag_dir, args.namespace)
    except BagError as exc:
        print(f"benchmark: ERROR: {exc}", file=sys.stderr)
        return 1
    for w in result.warnings:
        print(f"benchmark: warning: {w}", file=sys.stderr)
    timing = timing_summary(result.rows)
    if args.no_report:
        from quad_eval.bag_report import metrics_rows
        from quad_eval.metrics_csv import write_metrics_csv

        write_metrics_csv(metrics_rows([result]), run_dir / "metrics.csv")
        table = format_table(summary_rows(result.metrics))
        if timing:
            table += "\n\n" + format_timing_table(timing)
    else:
        table = write_report([result], run_dir, title=f"Benchmark {run_dir.name}")
    print(table)
    print(f"\n{steps} control steps in {wall:.1f} s ({steps / max(wall, 1e-9):.0f} steps/s "
          f"including start-up); results in {run_dir}/ (bag: {bag_dir})")
    failures = list(result.errors)
    for s in timing:
        if s["dropped_fraction"] > args.max_dropped:
            failures.append(
                f"{s['label']}: {s['dropped_commands']} of {s['control_steps']} commands "
                f"dropped in real time ({100 * s['dropped_fraction']:.1f} % > --max-dropped "
                f"{100 * args.max_dropped:g} %; latency p99 {s['latency_p99_ms'] or 0:.1f} ms): "
                "the controller does not keep up, the results are not those of a 50 Hz loop")
    for f in failures:
        print(f"benchmark: ERROR: {f}", file=sys.stderr)
    return 1 if error is not None or failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
