#!/usr/bin/env python3
"""The Warp kernels against the eager-torch implementation they replaced (tests/oracle), in
one run on one machine: env-steps/s of the physics step, of the closed loop (reference window +
GC + dynamics + reward) and of the RL environment step, the batch-1 GC act() latency, and the
kernel compile time (cold cache) and cached start-up time.

    flock /work/main/.git/heavy.lock python bench/kernels.py            # CPU, ~1-2 min
    python bench/kernels.py --device cuda --sizes 4096,65536            # on a GPU machine

The torch oracle is the baseline (what main ran before the kernels). float32, one vehicle per
env. "Closed loop" = one control step: window, observe, GC act, two physics substeps, point
kinematics, tracking errors, reward. Prints a table and writes JSON (figures, load average,
machine, commit) to bench/results/kernels.json. No assertions on time: this reports.
"""

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import torch

from quad_eval import objective
from quad_eval.run_metadata import commit_label
from quad_gc.controller import GeometricController
from quad_gc.gains import load_gains
from quad_sim import dynamics
from quad_sim import state as state_mod
from quad_sim.control_interface import Observation, observe
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import QUADROTOR
from tests.oracle import (
    dynamics_torch,
    gc_controller_torch,
    objective_torch,
    state_torch,
    tasks_torch,
)

ROOT = Path(__file__).resolve().parents[1]

TARGETS = {
    "dynamics N=4096 env-steps/s": 10e6, "dynamics N=1 steps/s": 5e4,
    "closed loop N=4096 env-steps/s": 3e6, "GC act N=1 us": 50.0,
    "RL env step N=4096 env-steps/s": 2e6,
}


def sync(device):
    if torch.device(device).type == "cuda":
        torch.cuda.synchronize()


def rate(fn, n, device, seconds):
    """Calls per second of fn() (after 3 warm-up calls) and env-steps/s = n x that."""
    for _ in range(3):
        fn()
    sync(device)
    calls, start = 0, time.perf_counter()
    while True:
        fn()
        calls += 1
        if calls % 4 == 0 or n >= 4096:
            sync(device)
            wall = time.perf_counter() - start
            if wall >= seconds:
                return calls / wall, n * calls / wall


class Loop:
    """One closed-loop control step of N Lissajous episodes, kernels or torch oracle."""

    def __init__(self, n, device, impl):
        self.n, self.impl = n, impl
        self.eps = make_episodes("lissajous", 0, range(n), purpose="val", device=device)
        self.plant = self.eps.plant(QUADROTOR, 0.0)
        self.state = self.eps.initial_state(self.plant)
        gains = load_gains("GC-Opt-Liss-FF", "quadrotor")
        cls = GeometricController if impl == "kernels" else gc_controller_torch.GeometricController
        self.ctrl = cls(gains, QUADROTOR, device=device)
        self.ctrl.reset(torch.ones(n, dtype=torch.bool, device=device))
        self.cfg = objective.ObjectiveConfig()
        self.dyn = dynamics.DynamicsConfig()
        self.zero = torch.zeros(3, device=device)
        self.k = 0

    def observation(self, t):
        traj = self.eps.trajectory
        if self.impl == "kernels":
            return observe(self.state, self.plant.ee_offset_b, traj.window(t), t)
        com = state_torch.point_state(self.state, self.zero)
        return Observation(self.state, com, com, tasks_torch.window(traj, t), t)

    def __call__(self):
        t = torch.full((self.n,), (self.k % 500) * 0.02, device=self.zero.device)
        self.k += 1
        command = self.ctrl.act(self.observation(t))
        if self.impl == "kernels":
            self.state = dynamics.step(self.plant, self.state, command, self.dyn, 2)
            after = self.eps.trajectory.window(t + 0.02, 0)
            errors = objective.tracking_errors(state_mod.point_state(self.state, self.zero),
                                               after)
            return objective.reward_rate(errors, self.cfg)
        self.state = dynamics_torch.step(self.plant, self.state, command, self.dyn, 2)
        after = tasks_torch.window(self.eps.trajectory, t + 0.02, 0)
        errors = objective_torch.tracking_errors(state_torch.point_state(self.state, self.zero),
                                                 after)
        return objective_torch.reward_rate(errors, self.cfg)


def bench_dynamics(n, device, impl, seconds):
    loop = Loop(n, device, impl)
    cmd = torch.zeros(n, 4, device=device)
    cmd[:, 0] = loop.plant.mass * 9.81
    fn_step = dynamics.step if impl == "kernels" else dynamics_torch.step

    def fn():
        loop.state = fn_step(loop.plant, loop.state, cmd, loop.dyn)
    return rate(fn, n, device, seconds)


def bench_act(device, impl, seconds):
    loop = Loop(1, device, impl)
    obs = loop.observation(torch.zeros(1, device=device))
    calls, _ = rate(lambda: loop.ctrl.act(obs), 1, device, seconds)
    return 1e6 / calls


def bench_env(n, device, seconds):
    from training.vec_env import EnvConfig, QuadTrackingEnv

    env = QuadTrackingEnv(EnvConfig(), n, device=device)
    gen = torch.Generator().manual_seed(0)
    actions = (torch.rand(n, 4, generator=gen) * 2 - 1).to(device)
    return rate(lambda: env.step(actions), n, device, seconds)[1]


START_SCRIPT = """
import time; t0 = time.perf_counter()
import torch
from quad_gc.controller import GeometricController
from quad_gc.gains import load_gains
from quad_sim.control_interface import observe
from quad_sim.dynamics import DynamicsConfig, step
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import QUADROTOR
from quad_eval.objective import ObjectiveConfig, reward_rate, tracking_errors
from quad_rl.observation import ObservationLayout, build_observation
eps = make_episodes("lissajous", 0, range(1), purpose="val")
plant = eps.plant(QUADROTOR); s = eps.initial_state(plant); t = torch.zeros(1)
o = observe(s, plant.ee_offset_b, eps.trajectory.window(t), t)
GeometricController(load_gains("GC-Opt-Liss-FF", "quadrotor"), QUADROTOR).act(o)
build_observation(o, ObservationLayout("ff", "com"), plant.ee_offset_b)
s = step(plant, s, torch.zeros(1, 4), DynamicsConfig(model="realistic"), 2)
reward_rate(tracking_errors(o.com, eps.trajectory.window(t)), ObjectiveConfig())
print(time.perf_counter() - t0)
"""


def start_time(cache_dir: str | None) -> float:
    """Wall time (s) of a fresh process that imports the packages and runs every kernel once;
    cache_dir: a kernel cache to use (an empty one measures the cold compile)."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["WARP_CACHE_PATH"] = cache_dir
    out = subprocess.run([sys.executable, "-c", START_SCRIPT], env=env,
                         capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--device", default="cpu")
    p.add_argument("--sizes", default="1,4096", help="batch sizes for dynamics / closed loop")
    p.add_argument("--seconds", type=float, default=2.0, help="time per measurement")
    p.add_argument("--no-torch", action="store_true", help="skip the torch oracle baseline")
    p.add_argument("--no-startup", action="store_true", help="skip the compile/start-up runs")
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "kernels.json"))
    args = p.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    impls = ["kernels"] + ([] if args.no_torch else ["torch"])
    load_before = os.getloadavg()
    rows = []
    for n in sizes:
        for impl in impls:
            if impl == "torch" and n > 4096:
                continue
            sec = args.seconds if impl == "kernels" else max(args.seconds, 3.0)
            _, dyn = bench_dynamics(n, args.device, impl, sec)
            loop_calls, loop_env = rate(Loop(n, args.device, impl), n, args.device, sec)
            rows.append({"n": n, "impl": impl, "dynamics_env_steps_per_s": dyn,
                         "closed_loop_env_steps_per_s": loop_env,
                         "closed_loop_us_per_control_step": 1e6 / loop_calls})
            print(f"N={n:>6} {impl:>7}: dynamics {dyn:10.3g} env-steps/s | closed loop "
                  f"{loop_env:10.3g} env-steps/s ({1e6 / loop_calls:8.1f} us/step)", flush=True)
    act = {impl: bench_act(args.device, impl, args.seconds) for impl in impls}
    print("GC act() batch 1: " + ", ".join(f"{k} {v:.1f} us" for k, v in act.items()))
    env_rate = bench_env(4096, args.device, args.seconds)
    print(f"RL env step N=4096 (kernels): {env_rate:.3g} env-steps/s")
    startup = {}
    if not args.no_startup:
        with tempfile.TemporaryDirectory(prefix="warp-cold-") as cold:
            startup["cold_s"] = start_time(cold)
        startup["warm_s"] = start_time(None)
        print(f"first run on a fresh kernel cache (compiles): {startup['cold_s']:.1f} s; "
              f"cached start-up: {startup['warm_s']:.2f} s")
    result = {
        "rows": rows, "gc_act_batch1_us": act, "rl_env_step_4096_env_steps_per_s": env_rate,
        "startup": startup, "targets": TARGETS, "device": args.device,
        "load_average_before": load_before, "load_average_after": os.getloadavg(),
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count(),
                    "torch": torch.__version__, "torch_threads": torch.get_num_threads()},
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "commit": commit_label(),
    }
    print(f"load average before / after: {load_before} / {os.getloadavg()}")
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
