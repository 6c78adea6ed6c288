"""Node hosting for the benchmark: the nodes of a run as child processes (`python -m MODULE
--ros-args ...`, a parameter file and a log each, dying with their parent) or all in this
process on the benchmark's executor (--single-process). Both hosts start, check and stop nodes
by name the same way. Child processes get discovery on this machine only and the loopback
Fast DDS profile (quad_eval.run_isolation.node_environment) unless the environment sets them."""

import importlib
import os
import signal
import subprocess
import sys
from pathlib import Path

import yaml
from rclpy.parameter import Parameter

from quad_eval.benchmark import BenchmarkError
from quad_eval.run_isolation import OWNER_ENV, child_preexec, node_environment

NODE_MODULES = {
    "sim_node": "quad_sim.ros.sim_node",
    "trajectory_node": "quad_sim.ros.trajectory_node",
    "ball_node": "quad_sim.ros.ball_node",
    "recorder_node": "quad_eval.ros.recorder_node",
    "gc_node": "quad_gc.ros.gc_node",
    "policy_node": "quad_rl.ros.policy_node",
    "controller_node": "quad_sim.ros.controller_node",
}
"""Node name -> its module (runnable as `python -m MODULE`)."""
NODE_CLASSES = {
    "sim_node": "SimNode",
    "trajectory_node": "TrajectoryNode",
    "ball_node": "BallNode",
    "recorder_node": "RecorderNode",
    "gc_node": "GcNode",
    "policy_node": "PolicyNode",
    "controller_node": "FactoryControllerNode",
}
"""Node name -> its class in NODE_MODULES[name] (in-process hosting)."""


class ProcessHost:
    """Each node a child process (python -m MODULE --ros-args ...), logs in runs/<name>/logs."""

    def __init__(self, run_dir: Path, namespace: str, env: dict | None = None, remaps: tuple = ()):
        self.run_dir, self.namespace = run_dir, namespace
        (run_dir / "logs").mkdir(parents=True, exist_ok=True)
        (run_dir / "params").mkdir(parents=True, exist_ok=True)
        self.env = node_environment(
            dict(os.environ if env is None else env, **{OWNER_ENV: str(os.getpid())}),
            run_dir / "params",
        )
        self.remaps = list(remaps)
        self.procs: dict[str, subprocess.Popen] = {}

    def start(self, name: str, params: dict):
        pfile = self.run_dir / "params" / f"{name}.yaml"
        pfile.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
        log = open(self.run_dir / "logs" / f"{name}.log", "w")
        cmd = [
            sys.executable,
            "-m",
            NODE_MODULES[name],
            "--ros-args",
            "-r",
            f"__ns:={self.namespace}",
            *[a for r in self.remaps for a in ("-r", r)],
            "--params-file",
            str(pfile),
        ]
        self.procs[name] = subprocess.Popen(
            cmd,
            stdout=log,
            stderr=subprocess.STDOUT,
            env=self.env,
            preexec_fn=child_preexec(os.getpid()),
        )

    def check(self, during: str):
        for name, p in self.procs.items():
            code = p.poll()
            if code is not None:
                raise BenchmarkError(
                    f"node '{name}' (pid {p.pid}) exited with code {code} "
                    f"{during}; last log lines:\n{self.tail(name)}"
                )

    def alive(self, name: str) -> bool:
        p = self.procs.get(name)
        return p is not None and p.poll() is None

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

    def stop_all(self, recorder_timeout: float = 10.0):
        """Stop every node, the recorder last (given `recorder_timeout` s to exit on SIGINT)."""
        for name in [n for n in self.procs if n != "recorder_node"]:
            self.stop(name)
        self.stop("recorder_node", recorder_timeout)


class InProcessHost:
    """All nodes in this process, on the orchestrator's single executor."""

    def __init__(self, executor, namespace: str, context=None, remaps: tuple = ()):
        self.executor, self.namespace, self.context = executor, namespace, context
        self.remaps = list(remaps)
        self.nodes = {}

    def start(self, name: str, params: dict):
        module = importlib.import_module(NODE_MODULES[name])
        cls = NODE_CLASSES[name]
        overrides = [Parameter(k, value=v) for k, v in params.items()]
        cli = ["--ros-args", *[a for r in self.remaps for a in ("-r", r)]] if self.remaps else None
        try:
            node = getattr(module, cls)(
                namespace=self.namespace,
                parameter_overrides=overrides,
                context=self.context,
                cli_args=cli,
            )
        except Exception as exc:
            raise BenchmarkError(f"node '{name}' failed to start: {exc}") from None
        self.nodes[name] = node
        self.executor.add_node(node)

    def check(self, during: str):
        return None

    def alive(self, name: str) -> bool:
        return name in self.nodes

    def stop(self, name: str, timeout: float = 10.0):
        node = self.nodes.pop(name, None)
        if node is not None:
            self.executor.remove_node(node)
            node.destroy_node()

    def stop_all(self, recorder_timeout: float = 10.0):
        for name in [n for n in self.nodes if n != "recorder_node"] + ["recorder_node"]:
            self.stop(name)
