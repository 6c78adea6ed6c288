"""Helpers of the ROS integration tests: start nodes as real processes on a private ROS domain,
talk to them from an in-test rclpy context, stop them."""

import itertools
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
# Children import the project's packages as installed (.venv's path file, QUAD_BENCH_ROOT set by
# tests/conftest.py); only the test controllers of tests/ros (pd_controller, for `factory:`
# specs and controller_node) are put on their PYTHONPATH.
PYTHONPATH = os.pathsep.join(
    [str(ROOT / "tests" / "ros")]
    + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
)
_domains = itertools.count()


def new_domain() -> int:
    """A ROS domain of its own for one test (the session's id from tests/conftest.py + k)."""
    base = int(os.environ.get("ROS_DOMAIN_ID", "1"))
    return 110 + (base + 7 * next(_domains)) % 100


def child_env(domain: int) -> dict:
    # LD_LIBRARY_PATH and _ROS_WHEELS_BOOTSTRAP_COMPLETE are inherited together, unchanged.
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONPATH=PYTHONPATH, PYTHONUNBUFFERED="1")
    return env


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_node(
    module: str, params: dict, domain: int, log_dir: Path, name: str, namespace: str = "/quad"
) -> subprocess.Popen:
    log_dir.mkdir(parents=True, exist_ok=True)
    pfile = log_dir / f"{name}.params.yaml"
    pfile.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
    log = open(log_dir / f"{name}.log", "w")
    cmd = [
        sys.executable,
        "-m",
        module,
        "--ros-args",
        "-r",
        f"__ns:={namespace}",
        "--params-file",
        str(pfile),
    ]
    return subprocess.Popen(
        cmd,
        stdout=log,
        stderr=subprocess.STDOUT,
        env=child_env(domain),
        cwd=ROOT,
        preexec_fn=_default_sigint,
    )


def stop(proc: subprocess.Popen, sig=signal.SIGINT, timeout: float = 15.0) -> int:
    if proc.poll() is None:
        proc.send_signal(sig)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.returncode


def run_cli(module: str, args: list, domain: int, timeout: float = 240.0):
    return subprocess.run(
        [sys.executable, "-m", module, *args],
        env=child_env(domain),
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        preexec_fn=_default_sigint,
    )


def popen_benchmark(args: list, domain: int, **kw) -> subprocess.Popen:
    """The benchmark CLI with ARGS started on DOMAIN (stdout and stderr piped, as text), for
    tests that signal or watch it while it runs."""
    return subprocess.Popen(
        [sys.executable, "-m", "quad_eval.benchmark.cli", *args],
        env=child_env(domain),
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_default_sigint,
        **kw,
    )


class Client:
    """An rclpy context + node on the test's domain, to reset the simulator and watch events."""

    def __init__(self, domain: int, namespace: str = "/quad"):
        import json

        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from std_msgs.msg import String

        from quad_sim.ros.qos import EVENT_QOS

        self.json = json
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("test_client", namespace=namespace, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.episodes, self.events = [], []
        self.node.create_subscription(
            String, "episode", lambda m: self.episodes.append(json.loads(m.data)), EVENT_QOS
        )
        self.node.create_subscription(
            String, "events", lambda m: self.events.append(json.loads(m.data)), EVENT_QOS
        )

    def spin_until(self, predicate, timeout: float, procs=()):
        deadline = time.monotonic() + timeout
        while not predicate():
            self.executor.spin_once(timeout_sec=0.05)
            for p in procs:
                if p.poll() is not None:
                    raise AssertionError(f"process {p.args[2]} exited with {p.returncode}")
            if time.monotonic() > deadline:
                return False
        return True

    def call(self, srv_type, name: str, request, timeout: float = 30.0):
        client = self.node.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=timeout), f"service {name} not available"
        future = client.call_async(request)
        self.executor.spin_until_future_complete(future, timeout_sec=timeout)
        assert future.done(), f"no answer from {name}"
        return future.result()

    def set_params(self, node: str, **values):
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        req = SetParameters.Request()
        req.parameters = [Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]
        return self.call(SetParameters, f"{node}/set_parameters", req).results

    def reset(self):
        from std_srvs.srv import Trigger

        return self.call(Trigger, "reset", Trigger.Request())

    def wait_subscribers(self, topic: str, count: int, timeout: float = 60.0, procs=()):
        return self.spin_until(lambda: self.node.count_subscribers(topic) >= count, timeout, procs)

    def close(self):
        import rclpy

        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
