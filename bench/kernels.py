#!/usr/bin/env python3
"""Issue 25's offline rows in one command: the closed loop at N = 1 and N = 4096, the
whole-process `evaluate` of 16384 Lissajous episodes against a bare fused dynamics kernel
doing the same physics steps, the RL environment step at N = 4096 and the cached start-up.

    flock /work/main/.git/heavy.lock python bench/kernels.py                       # this tree
    flock /work/main/.git/heavy.lock python bench/kernels.py --baseline /path/to/old/checkout

With --baseline every row is measured in fresh processes alternating between the baseline
checkout (QUAD_BENCH_ROOT=that path: its library, this script) and this one, --repeats times
each, best of each kept: before and after under the same load. "Closed loop" is one control
step of quad_eval.rollout (window, observe, GC act, two physics substeps, point kinematics,
errors, reward and the per-episode metrics), GC-Opt-Liss-FF, quadrotor, float32, CPU.
Writes bench/results/kernels.json (quad_eval.run_metadata.write_bench_record) with the load
average before and after; never asserts on time.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

ROWS = {
    "closed_loop_n1_us": ("closed loop, N = 1 (us per control step)", 50.0, "max"),
    "closed_loop_n4096_env_steps_per_s": ("closed loop, N = 4096 (env-steps/s)", 3e6, "min"),
    "evaluate_16384_s": ("whole-process evaluate, 16384 Lissajous episodes (s)", None, "max"),
    "bare_dynamics_16384_s": (
        "bare fused dynamics kernel, the same 16.4 M physics steps (s)",
        None,
        "max",
    ),
    "evaluate_over_bare_dynamics": ("evaluate / bare dynamics kernel (x)", 8.0, "max"),
    "rl_env_n4096_env_steps_per_s": ("RL environment step, N = 4096 (env-steps/s)", 2e6, "min"),
    "startup_cached_s": ("cached start-up: import + every kernel once (s)", None, "max"),
}
"""Row key -> (label, issue-25 target, whether the target is a maximum or a minimum)."""


def _timed(fn, repeat: int = 1) -> float:
    """Best wall time (s) of fn() over `repeat` calls after one warm-up call."""
    fn()
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def closed_loop(n: int, steps: int) -> float:
    """Wall time (s) of `steps` rollout control steps of n Lissajous episodes."""
    import torch

    from quad_eval.controllers import build_controller
    from quad_eval.rollout import RolloutConfig, rollout
    from quad_sim.episodes import make_episodes
    from quad_sim.vehicles import QUADROTOR

    torch.set_num_threads(int(os.environ.get("BENCH_THREADS", "2")))
    ctrl = build_controller("gc", "GC-Opt-Liss-FF", QUADROTOR)
    eps = make_episodes("lissajous", 0, range(n), purpose="val")
    config = RolloutConfig(QUADROTOR, steps=steps)
    return _timed(lambda: rollout(ctrl, eps, config), repeat=3)


def bare_dynamics(n: int, steps: int) -> float:
    """Wall time (s) of `steps` calls of the fused dynamics kernel (2 substeps) on n vehicles."""
    import torch

    from quad_sim.dynamics import DynamicsConfig, step
    from quad_sim.episodes import make_episodes
    from quad_sim.vehicles import QUADROTOR

    torch.set_num_threads(int(os.environ.get("BENCH_THREADS", "2")))
    eps = make_episodes("lissajous", 0, range(n), purpose="val")
    plant = eps.plant(QUADROTOR)
    start_state = eps.initial_state(plant)
    command = torch.zeros(n, 4)
    command[:, 0] = plant.mass * 9.81
    config = DynamicsConfig()

    def run():
        state = start_state
        for _ in range(steps):
            state = step(plant, state, command, config, 2)

    return _timed(run)


def rl_env(n: int, steps: int) -> float:
    """Env-steps/s of the RL environment (training.vec_env) with fixed random actions."""
    import torch

    from training.vec_env import QuadTrackingEnv

    try:
        from training.env_config import EnvConfig
    except ImportError:  # a baseline checkout from before the split (issue 23)
        from training.vec_env import EnvConfig

    torch.set_num_threads(int(os.environ.get("BENCH_THREADS", "2")))
    env = QuadTrackingEnv(EnvConfig(), n)
    actions = torch.rand(n, 4, generator=torch.Generator().manual_seed(0)) * 2 - 1

    def run():
        for _ in range(steps):
            env.step(actions)

    return n * steps / _timed(run)


START_SCRIPT = """
import time; t0 = time.perf_counter()
import torch
from quad_eval.controllers import build_controller
from quad_eval.rollout import RolloutConfig, rollout
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import QUADROTOR
rollout(build_controller("gc", "GC-Opt-Liss-FF", QUADROTOR),
        make_episodes("lissajous", 0, range(1), purpose="val"), RolloutConfig(QUADROTOR, steps=2))
print(time.perf_counter() - t0)
"""


def _env(root: Path | None) -> dict:
    from quad_eval.checkout_env import checkout_environment

    return checkout_environment(root)


def _cwd(root: Path | None) -> str:
    """Where a child runs: `python -c` / `-m` put the working directory first on sys.path,
    so a baseline's children run in the baseline checkout."""
    return str(root if root is not None else ROOT)


def startup(root: Path | None) -> float:
    """Wall time (s) of a fresh process importing the packages and running a 2-step rollout
    (kernels loaded from the cache), best of 3."""
    times = []
    for _ in range(3):
        out = subprocess.run(
            [sys.executable, "-c", START_SCRIPT],
            env=_env(root),
            cwd=_cwd(root),
            capture_output=True,
            text=True,
            check=True,
        )
        times.append(float(out.stdout.strip().splitlines()[-1]))
    return min(times)


def evaluate_process(root: Path | None, episodes: int) -> float:
    """Wall time (s) of the whole `evaluate` process (start-up included) on `episodes`."""
    with tempfile.TemporaryDirectory(prefix="bench-evaluate-") as out:
        cmd = [
            sys.executable,
            "-m",
            "quad_eval.evaluate_cli",
            "--controller",
            "gc",
            "--gains",
            "GC-Opt-Liss-FF",
            "--episodes",
            str(episodes),
            "--out",
            out,
            "--no-progress",
        ]
        start = time.perf_counter()
        subprocess.run(
            cmd, env=_env(root), cwd=_cwd(root), capture_output=True, text=True, check=True
        )
        return time.perf_counter() - start


def measure_in_process(args) -> dict:
    """The in-process rows (run in a child process per tree)."""
    steps = args.steps
    rows = {
        "closed_loop_n1_us": closed_loop(1, steps) / steps * 1e6,
        "closed_loop_n4096_env_steps_per_s": 4096 * 50 / closed_loop(4096, 50),
        "rl_env_n4096_env_steps_per_s": rl_env(4096, 50),
    }
    if args.evaluate_episodes:
        rows["bare_dynamics_16384_s"] = bare_dynamics(args.evaluate_episodes, 500)
    return rows


def measure_tree(root: Path | None, args) -> dict:
    """Every row for one checkout (None: this one)."""
    cmd = [
        sys.executable,
        __file__,
        "--child",
        "--steps",
        str(args.steps),
        "--evaluate-episodes",
        str(args.evaluate_episodes),
    ]
    res = subprocess.run(cmd, env=_env(root), cwd=_cwd(root), capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"measurement failed in {root or ROOT}:\n{res.stderr[-3000:]}")
    rows = json.loads(res.stdout.strip().splitlines()[-1])
    if args.evaluate_episodes:
        rows["evaluate_16384_s"] = evaluate_process(root, args.evaluate_episodes)
        rows["evaluate_over_bare_dynamics"] = (
            rows["evaluate_16384_s"] / rows["bare_dynamics_16384_s"]
        )
    rows["startup_cached_s"] = startup(root)
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--baseline", type=Path, help="checkout to measure before this one")
    p.add_argument("--repeats", type=int, default=2, help="alternations per tree")
    p.add_argument("--steps", type=int, default=500, help="control steps of the N = 1 loop")
    p.add_argument("--evaluate-episodes", type=int, default=16384, help="0: skip that row")
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results")
    p.add_argument("--name", default="kernels")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        print(json.dumps(measure_in_process(args)))
        return
    from quad_eval.baseline_rows import best_of, rows_table  # this tree's, not the baseline's

    trees = {"after": None} if args.baseline is None else {"before": args.baseline, "after": None}
    load_before = os.getloadavg()
    best = {name: None for name in trees}
    for r in range(args.repeats):
        for name, root in trees.items():
            rows = measure_tree(root, args)
            print(f"[{r + 1}/{args.repeats}] {name}: " + json.dumps(rows), flush=True)
            best[name] = best_of(ROWS, best[name], rows)
    table = rows_table(ROWS, best)
    for row in table.values():
        print(
            f"{row['label']:62s} "
            + "  ".join(f"{n} {row[n]:.4g}" for n in trees if row[n] is not None)
            + (f"  target {row['target']:.3g}" if row["target"] else "")
        )
    from quad_eval.run_metadata import git_commit, write_bench_record

    record = {
        "rows": table,
        "repeats": args.repeats,
        "load_average_before": load_before,
        "load_average_after": os.getloadavg(),
        "cpus": os.cpu_count(),
        "baseline": (
            {"path": str(args.baseline), **git_commit(args.baseline)} if args.baseline else None
        ),
        "threads": int(os.environ.get("BENCH_THREADS", "2")),
    }
    write_bench_record(args.out, args.name, record)


if __name__ == "__main__":
    main()
