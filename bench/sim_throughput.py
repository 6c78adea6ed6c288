#!/usr/bin/env python3
"""Throughput of the batched physics step (quad_sim.dynamics.step), in env-steps/s.

Since issue 12 the step is a Warp kernel and 'compiled' is a no-op (both modes run the same
kernel); bench/kernels.py compares the kernel with the former eager-torch step.

For every device, execution mode (eager, compiled = DynamicsConfig(compiled=True), i.e.
torch.compile), model (Simple, Realistic) and batch size N it times consecutive calls of
`step(plant, state, command, config)` on N vehicles in float32 (by default) after a warm-up that
is excluded (for the compiled mode the first call, which compiles, is timed separately and
reported as "compile s"). env-steps/s = N x steps/s. The compiled result is checked against the
eager one (largest position difference after 20 steps).

    python bench/sim_throughput.py                 # CPU, the default table (< ~3 min)
    python bench/sim_throughput.py --compiled-sizes all   # compiled for every N too (~6 min)
    python bench/sim_throughput.py --device cuda   # or 'all' for CPU and CUDA
    python bench/sim_throughput.py --sizes 1,4096 --modes eager --seconds 1

Prints a table and writes JSON (figures + machine, torch version, date, commit) to
bench/results/sim_throughput.json. No assertions on time: this reports, it does not judge.
"""

import argparse
import datetime
import json
import os
import platform
import sys
import time
from pathlib import Path

import torch

from quad_eval.run_metadata import commit_label
from quad_sim.dynamics import DynamicsConfig, step
from quad_sim.rotation import yaw_to_quat
from quad_sim.state import make_plant, make_state
from quad_sim.vehicles import GRAVITY, QUADROTOR

ROOT = Path(__file__).resolve().parents[1]

SIZES = (1, 64, 1024, 4096, 16384)
TARGETS = ("issue 2 targets on 2 CPU cores: >= 5e6 env-steps/s at N = 4096 (Simple); "
           ">= 1e4 steps/s at N = 1")


def setup(n, device, dtype, seed=0):
    gen = torch.Generator().manual_seed(seed)
    kw = dict(device=device, dtype=dtype)
    plant = make_plant(QUADROTOR, n, device=device, dtype=dtype)
    position = (torch.rand(n, 3, generator=gen) * 4 - 2).to(**kw)
    velocity = (torch.rand(n, 3, generator=gen) - 0.5).to(**kw)
    omega = (torch.rand(n, 3, generator=gen) - 0.5).to(**kw)
    quat = yaw_to_quat((torch.rand(n, generator=gen) * 6.28 - 3.14).to(**kw))
    state = make_state(position, velocity, quat, omega, plant.hover_rotor_speed())
    command = torch.zeros(n, 4, **kw)
    command[:, 0] = plant.mass * GRAVITY * 1.05
    command[:, 1:] = ((torch.rand(n, 3, generator=gen) - 0.5) * 0.01).to(**kw)
    return plant, state, command


def sync(device):
    if torch.device(device).type == "cuda":
        torch.cuda.synchronize()


def measure(n, model, compiled, device, dtype, seconds):
    """steps/s of `step` for N vehicles; compile time (s) of the first call when compiled."""
    plant, state, command = setup(n, device, dtype)
    config = DynamicsConfig(model=model, compiled=compiled)
    compile_s = None
    if compiled:
        torch._dynamo.reset()  # fresh compile per case (and never hit the recompile limit)
        sync(device)
        t0 = time.perf_counter()
        state = step(plant, state, command, config)
        sync(device)
        compile_s = time.perf_counter() - t0
    for _ in range(5):  # warm-up (excluded)
        state = step(plant, state, command, config)
    sync(device)
    steps, elapsed, chunk = 0, 0.0, 10
    while elapsed < seconds:
        t0 = time.perf_counter()
        for _ in range(chunk):
            state = step(plant, state, command, config)
        sync(device)
        elapsed += time.perf_counter() - t0
        steps += chunk
        chunk = min(chunk * 2, 2000)
    deviation = None
    if compiled:  # same 20 steps eager and compiled, from the same state
        plant, s_c, command = setup(n, device, dtype, seed=1)
        s_e = s_c
        eager = DynamicsConfig(model=model)
        for _ in range(20):
            s_c, s_e = step(plant, s_c, command, config), step(plant, s_e, command, eager)
        deviation = float((s_c.position_w - s_e.position_w).abs().max())
    return steps / elapsed, compile_s, deviation, steps


def machine_info(devices):
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    info = {
        "cpu": cpu,
        "cpu_count": os.cpu_count(),
        "cpu_affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "torch_threads": torch.get_num_threads(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "torch": torch.__version__,
    }
    if "cuda" in devices:
        info["cuda_device"] = torch.cuda.get_device_name(0)
        info["cuda"] = torch.version.cuda
    return info


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--device", default="cpu", choices=("cpu", "cuda", "all"))
    p.add_argument("--sizes", default=",".join(map(str, SIZES)), help="comma-separated N")
    p.add_argument("--models", default="simple,realistic")
    p.add_argument("--modes", default="eager,compiled")
    p.add_argument("--compiled-sizes", default="1,4096",
                   help="comma-separated N for the compiled mode (default 1,4096, the issue's "
                        "targets; 'all' = --sizes); every N is a separate compilation of ~10-30 s "
                        "on 2 CPU cores, which keeps the default run under ~3 minutes")
    p.add_argument("--dtype", default="float32", choices=("float32", "float64"))
    p.add_argument("--seconds", type=float, default=0.5, help="timed duration per case (s)")
    p.add_argument("--threads", type=int, default=None,
                   help="torch.set_num_threads (default: torch's own choice)")
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "sim_throughput.json"))
    args = p.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    devices = ["cpu", "cuda"] if args.device == "all" else [args.device]
    if "cuda" in devices and not torch.cuda.is_available():
        if args.device == "cuda":
            p.error("CUDA requested but torch.cuda.is_available() is False")
        devices = ["cpu"]
    dtype = getattr(torch, args.dtype)
    sizes = [int(s) for s in args.sizes.split(",")]
    compiled_sizes = sizes if args.compiled_sizes == "all" else [
        int(s) for s in args.compiled_sizes.split(",")]
    models = args.models.split(",")
    modes = args.modes.split(",")

    rows = []
    header = (f"{'device':6} {'model':9} {'mode':8} {'N':>6} {'steps/s':>10} {'env-steps/s':>12} "
              f"{'compile s':>9} {'|dp| vs eager':>13}")
    print(f"quad_sim.dynamics.step throughput, {args.dtype}, torch {torch.__version__}, "
          f"{torch.get_num_threads()} threads")
    print(header)
    print("-" * len(header))
    t_start = time.perf_counter()
    load_before = os.getloadavg()[0]
    for device in devices:
        for model in models:
            for mode in modes:
                for n in (compiled_sizes if mode == "compiled" else sizes):
                    rate, compile_s, deviation, steps = measure(
                        n, model, mode == "compiled", device, dtype, args.seconds)
                    row = {"device": device, "model": model, "mode": mode, "n": n,
                           "steps_per_s": rate, "env_steps_per_s": rate * n,
                           "compile_s": compile_s, "max_abs_position_diff_vs_eager": deviation,
                           "timed_steps": steps}
                    rows.append(row)
                    print(f"{device:6} {model:9} {mode:8} {n:>6} {rate:>10.0f} {rate * n:>12.3g} "
                          f"{'' if compile_s is None else f'{compile_s:.1f}':>9} "
                          f"{'' if deviation is None else f'{deviation:.1e}':>13}", flush=True)
    print(TARGETS)
    print(f"1-min load average before/after: {load_before:.2f} / {os.getloadavg()[0]:.2f} "
          f"on {os.cpu_count()} CPUs (other jobs running at the same time slow every figure)")
    result = {
        "benchmark": "sim_throughput",
        "date_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "commit": commit_label(),
        "command": " ".join(["bench/sim_throughput.py", *(sys.argv[1:] if argv is None else argv)]),
        "dtype": args.dtype,
        "seconds_per_case": args.seconds,
        "total_s": time.perf_counter() - t_start,
        "load_average_1min": {"before": load_before, "after": os.getloadavg()[0]},
        "machine": machine_info(devices),
        "targets": TARGETS,
        "results": rows,
    }
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {out} ({result['total_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
