"""Training throughput of the RL pipeline, and the reward-vs-wall-clock curve of the CPU recipe.

    python bench/train_throughput.py --run-dir runs/rl/<headline run> --out bench/results

Measures (each printed and written to <out>/train_throughput.json):
  env        VecEnv env-steps/s alone (hover actions, no policy), per config and size
  e2e        live iterations of the real Trainer (on --device, CUDA when present): PPO update
             time (update_s, collection excluded), collection time and end-to-end steps/s, for
             the CPU recipe and the paper configuration (4096 x 64, 3x256); the paper one runs
             only --paper-iterations iterations and its 750-iteration time is EXTRAPOLATED
             from them (labelled so)
  curve      validation reward (purpose='val', δ_p = 0.1: the stream that chooses checkpoints
             and recipes; 'eval' is only reported) of every checkpoint of --run-dir
             against its training wall-clock time, plus the training-episode reward from
             progress.jsonl -> <out>/reward_vs_wallclock.{json,png}
             (training/checkpoint_curve.py)
  latency    batch-1 inference latency of the exported policy: network only and the full
             PolicyController.act (observation + network + scaling), p50/p99 in µs
Never asserts on time; the machine is shared, so every figure records the load average.
"""

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import torch

from quad_rl.controller import PolicyController
from quad_rl.policy import load_policy
from quad_sim.control_interface import observe
from quad_sim.episodes import make_episodes
from quad_sim.stats import percentiles
from quad_sim.vehicles import load_vehicle
from training.checkpoint_curve import reward_curve
from training.rl_configs import get_config
from training.runs import read_jsonl
from training.trainer import Trainer
from training.vec_env import QuadTrackingEnv

REPO = Path(__file__).resolve().parents[1]

CONFIG = "RL-Opt-Liss-FF_quadrotor"
DEFAULT_CURVE_NAME = "reward_vs_wallclock"
"""The shipped policy's curve, the one train_throughput.json points to."""


def machine() -> dict:
    return {
        "cpu": platform.processor() or platform.machine(),
        "cores": os.cpu_count(),
        "torch_threads": torch.get_num_threads(),
        "torch": torch.__version__,
        "loadavg_1min": os.getloadavg()[0],
    }


def bench_env(num_envs: int, steps: int = 50, device: str = "cpu") -> dict:
    cfg = get_config(CONFIG, "cpu")

    env = QuadTrackingEnv(cfg.env, num_envs, device=device)
    a = torch.zeros(num_envs, 4, device=device)
    a[:, 0] = 2.0 / 3.0 - 1.0
    with torch.inference_mode():
        t0 = time.perf_counter()
        for _ in range(3):  # warm-up
            env.step(a)
        warm = time.perf_counter() - t0
        t0 = time.perf_counter()
        for _ in range(steps):
            env.step(a)
        dt = time.perf_counter() - t0
    return {
        "num_envs": num_envs,
        "env_steps_per_s": num_envs * steps / dt,
        "ms_per_step": 1e3 * dt / steps,
        "warmup_s": warm,
        "loadavg_1min": os.getloadavg()[0],
    }


def bench_training(schedule: str, iterations: int, tmp: Path, device: str = "cpu") -> dict:
    """Live iterations of the real Trainer: collection and update times per iteration."""
    cfg = get_config(CONFIG, schedule, time_budget_s=None)
    trainer = Trainer(cfg, tmp / f"bench-{schedule}", device=device, tensorboard=False, quiet=True)
    trainer.train(iterations)
    rows = read_jsonl(trainer.progress_path)
    collect = [r["collect_s"] for r in rows]
    learn = [r["learn_s"] for r in rows]
    per_it = [c + u for c, u in zip(collect, learn, strict=True)]
    out = {
        "schedule": schedule,
        "device": device,
        "num_envs": cfg.schedule.num_envs,
        "num_steps_per_env": cfg.schedule.num_steps_per_env,
        "hidden_dims": list(cfg.ppo.hidden_dims),
        "epochs": cfg.ppo.num_learning_epochs,
        "mini_batches": cfg.ppo.num_mini_batches,
        "iterations_measured": iterations,
        "collect_s": collect,
        "update_s": learn,
        "steps_per_s": cfg.steps_per_iteration * len(per_it) / sum(per_it),
        "loadavg_1min": os.getloadavg()[0],
    }
    if schedule == "paper":
        total = statistics.mean(per_it) * cfg.schedule.max_iterations
        out["extrapolated_750_iterations_h"] = total / 3600
        out["note"] = (
            f"EXTRAPOLATED from {iterations} measured iteration(s) to {cfg.schedule.max_iterations}"
        )
    return out


def latency(policy_path: str, calls: int) -> dict:
    policy = load_policy(policy_path)
    vehicle = load_vehicle(policy.metadata["vehicle"]["name"])
    controller = PolicyController(policy, vehicle)
    eps = make_episodes(policy.metadata["task"], 0, [0], purpose="eval")
    plant = eps.plant(vehicle)
    state = eps.initial_state(plant)
    t = torch.zeros(1)
    ob = observe(state, plant.ee_offset_b, eps.trajectory.window(t, 10), t)
    x = controller.observe(ob)

    def timeit(fn):
        for _ in range(50):
            fn()
        samples = []
        for _ in range(calls):
            t0 = time.perf_counter_ns()
            fn()
            samples.append((time.perf_counter_ns() - t0) / 1e3)
        q = percentiles(samples)
        return {"p50_us": q["p50"], "p99_us": q["p99"], "mean_us": statistics.mean(samples)}

    xn = x.numpy()
    with torch.inference_mode():
        net = timeit(lambda: controller.network(x))
        net_np = timeit(lambda: controller._numpy(xn))
        full = timeit(lambda: controller.act(ob))
    return {
        "policy": str(policy_path),
        "hidden_dims": policy.network.hidden_dims,
        "calls": calls,
        "network_torch_eager": net,
        "network_numpy": net_np,
        "controller_act": full,
        "target_p99_us": 100,
        "loadavg_1min": os.getloadavg()[0],
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--out", type=Path, default=REPO / "bench" / "results")
    ap.add_argument("--run-dir", type=Path, help="training run of the CPU recipe (for the curve)")
    ap.add_argument("--policy", default=CONFIG, help="policy NAME or file for the latency test")
    ap.add_argument("--curve-episodes", type=int, default=200)
    ap.add_argument(
        "--curve-min-gap-min",
        type=float,
        default=2.0,
        help="evaluate checkpoints at least this many training minutes apart",
    )
    ap.add_argument("--recipe-iterations", type=int, default=3)
    ap.add_argument("--paper-iterations", type=int, default=1)
    ap.add_argument("--latency-calls", type=int, default=5000)
    ap.add_argument(
        "--gc-gains",
        default="GC-Opt-Liss-FF",
        help="GC set drawn next to the curve, scored on the same 'val' episodes",
    )
    ap.add_argument(
        "--curve-name",
        default=DEFAULT_CURVE_NAME,
        help="file stem of the curve's JSON and PNG under --out",
    )
    ap.add_argument("--skip", nargs="*", default=[], choices=["env", "e2e", "curve", "latency"])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument(
        "--device",
        default="cuda" if torch.cuda.is_available() else "cpu",
        help="env + training device for env/e2e (default: cuda when present)",
    )
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    args.out.mkdir(parents=True, exist_ok=True)
    result_path = args.out / "train_throughput.json"
    result = json.loads(result_path.read_text()) if result_path.is_file() else {}
    if any(s not in args.skip for s in ("latency", "env", "e2e")):
        result["machine"] = machine()  # only a run that re-measures them restamps the machine

    def save():
        result_path.write_text(json.dumps(result, indent=1))

    if "latency" not in args.skip:
        result["latency"] = latency(args.policy, args.latency_calls)
        print("latency", json.dumps(result["latency"]), flush=True)
        save()
    if "env" not in args.skip:
        result["env"] = [bench_env(n, device=args.device) for n in (1024, 4096)]
        for r in result["env"]:
            print("env", json.dumps(r), flush=True)
        save()
    if "e2e" not in args.skip:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            result["e2e_cpu_recipe"] = bench_training(
                "cpu", args.recipe_iterations, Path(tmp), args.device
            )
            print("e2e cpu", json.dumps(result["e2e_cpu_recipe"]), flush=True)
            save()
            result["e2e_paper"] = bench_training(
                "paper", args.paper_iterations, Path(tmp), args.device
            )
            print("e2e paper", json.dumps(result["e2e_paper"]), flush=True)
            save()
    if "curve" not in args.skip and args.run_dir:
        curve = reward_curve(
            args.run_dir,
            args.curve_episodes,
            args.out,
            args.curve_min_gap_min,
            args.gc_gains,
            args.curve_name,
        )
        if args.curve_name == DEFAULT_CURVE_NAME:  # another name is a side curve: its own JSON
            result["curve"] = {
                "json": f"{args.curve_name}.json",
                "png": f"{args.curve_name}.png",
                "points": len(curve["points"]),
            }
            save()
    return 0


if __name__ == "__main__":
    sys.exit(main())
