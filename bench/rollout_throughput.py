#!/usr/bin/env python3
"""Closed-loop throughput: dynamics + geometric controller + objective, in env-steps/s.

Since issue 12 the step and the law are Warp kernels and 'compiled' is a no-op (both modes run
the same kernels); bench/kernels.py compares the kernels with the former eager-torch code.

One closed-loop env-step is one 50 Hz control step of one vehicle: the GC law (horizon fit,
yaw-then-tilt R_d with its derivatives, moments), two 100 Hz RK4 physics steps and the reward
(quad_eval.rollout.rollout, the loop used by tuning and evaluation). For N = 256, 1024, 4096 it
times `--steps` control steps after a warm-up (excluded; for 'compiled' = torch.compile of the
physics step and of the control law, the warm-up includes compilation, reported separately).

Tuning: the wall time of one batch of the tuner (`--batch` trials x `--episodes` episodes, one
batched rollout of `--tuning-steps` control steps) is measured and extrapolated to 250 trials of
500-step episodes (stated as such); the wall time of the real 250-trial run recorded in the
shipped GC-Opt-Liss-FF gains (metadata.wall_time_s) is reported next to it.

    python bench/rollout_throughput.py                     # CPU, default table
    python bench/rollout_throughput.py --sizes 256 --modes eager --steps 20

Writes bench/results/rollout_throughput.json. Reports, never asserts on time.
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

from quad_eval.rollout import RolloutConfig, rollout
from quad_eval.run_metadata import commit_label
from quad_gc.controller import GeometricController
from quad_gc.gains import load_gains
from quad_sim.dynamics import DynamicsConfig
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import QUADROTOR

ROOT = Path(__file__).resolve().parents[1]

TARGETS = ("issue 3 targets on 2 CPU cores: >= 2e6 closed-loop env-steps/s at N = 4096; "
           "250 trials of 256 ten-second episodes in <= 600 s")


def time_rollout(n, compiled, steps, device, dtype, gains):
    eps = make_episodes("lissajous", 0, range(n), purpose="tune", device=device, dtype=dtype)
    ctrl = GeometricController(gains, QUADROTOR, device=device, dtype=dtype, compiled=compiled)
    dyn = DynamicsConfig(compiled=compiled)
    t0 = time.perf_counter()
    rollout(ctrl, eps, RolloutConfig(vehicle=QUADROTOR, dynamics=dyn, steps=3))
    warm = time.perf_counter() - t0
    t0 = time.perf_counter()
    rollout(ctrl, eps, RolloutConfig(vehicle=QUADROTOR, dynamics=dyn, steps=steps))
    dt = time.perf_counter() - t0
    return {"n": n, "mode": "compiled" if compiled else "eager", "steps": steps,
            "seconds": round(dt, 4), "warmup_s": round(warm, 2),
            "ms_per_control_step": round(1e3 * dt / steps, 3),
            "env_steps_per_s": round(n * steps / dt, 1)}


def time_tuning(batch, episodes, steps, device, dtype, compiled):
    from training.tune_gc import Evaluator, TuneConfig
    cfg = TuneConfig(episodes=episodes, batch=batch, steps=steps, device=device,
                     dtype=str(dtype).split(".")[-1], compiled=compiled)
    ev = Evaluator(cfg)
    base = load_gains("GC-Man", "quadrotor")
    sets = [base.with_values(kp_xy=10.0 + i) for i in range(batch)]
    warm_cfg = TuneConfig(**{**cfg.__dict__, "steps": 3})
    Evaluator(warm_cfg).score(sets)                      # warm-up / compile
    t0 = time.perf_counter()
    ev.score(sets)
    dt = time.perf_counter() - t0
    per_trial_500 = dt / batch * 500 / steps
    return {"batch_trials": batch, "episodes": episodes, "steps_measured": steps,
            "batch_seconds": round(dt, 3), "per_trial_s_500_steps": round(per_trial_500, 3),
            "estimated_250_trials_s": round(250 * per_trial_500, 1),
            "mode": "compiled" if compiled else "eager",
            "note": "measured batch time x (500 / steps) x 250 / batch: an extrapolation, the "
                    "TPE sampler's own time (~0.1 s/trial at 250 trials) not included"}


def recorded_tuning():
    path = ROOT / "ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Opt-Liss-FF.yaml"
    if not path.is_file():
        return None
    md = load_gains(path, "quadrotor").metadata
    return {k: md.get(k) for k in ("trials_completed", "episodes", "batch", "wall_time_s",
                                   "command", "date")}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", default="256,1024,4096")
    p.add_argument("--modes", default="eager,compiled")
    p.add_argument("--steps", type=int, default=50, help="timed control steps per size")
    p.add_argument("--device", default="cpu")
    p.add_argument("--dtype", choices=("float32", "float64"), default="float32")
    p.add_argument("--threads", type=int, default=2, help="torch threads (the target: 2 cores)")
    p.add_argument("--batch", type=int, default=10, help="tuner trials per batched rollout")
    p.add_argument("--episodes", type=int, default=256)
    p.add_argument("--tuning-steps", type=int, default=100)
    p.add_argument("--no-tuning", action="store_true")
    p.add_argument("--out", default=str(ROOT / "bench/results/rollout_throughput.json"))
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)
    dtype = getattr(torch, args.dtype)
    gains = load_gains("GC-Man", "quadrotor")
    rows = []
    print(f"{'mode':>9} {'N':>6} {'ms/step':>9} {'env-steps/s':>13} {'warm-up s':>10}")
    for mode in args.modes.split(","):
        for n in (int(x) for x in args.sizes.split(",")):
            r = time_rollout(n, mode == "compiled", args.steps, args.device, dtype, gains)
            rows.append(r)
            print(f"{r['mode']:>9} {n:>6} {r['ms_per_control_step']:>9.2f} "
                  f"{r['env_steps_per_s']:>13,.0f} {r['warmup_s']:>10.1f}", flush=True)
    tuning = []
    if not args.no_tuning:
        for mode in args.modes.split(","):
            t = time_tuning(args.batch, args.episodes, args.tuning_steps, args.device, dtype,
                            mode == "compiled")
            tuning.append(t)
            print(f"tuning ({mode}): batch of {t['batch_trials']} trials x {t['episodes']} eps "
                  f"x {t['steps_measured']} steps: {t['batch_seconds']:.1f} s -> 250 trials of "
                  f"500 steps ~ {t['estimated_250_trials_s']:.0f} s (extrapolated)", flush=True)
    rec = recorded_tuning()
    if rec:
        print(f"recorded real run (GC-Opt-Liss-FF quadrotor, niced, shared CPU): {rec}")
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    result = {
        "benchmark": "closed-loop rollout throughput (dynamics + GC + objective)",
        "targets": TARGETS, "closed_loop": rows, "tuning": tuning,
        "tuning_recorded_run": rec,
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count(),
                    "threads": args.threads, "device": args.device, "dtype": args.dtype,
                    "torch": torch.__version__, "load_average_at_end": load},
        "commit": commit_label(),
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "note": "the CPU was shared with other jobs while measuring (see load_average_at_end)",
    }
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
