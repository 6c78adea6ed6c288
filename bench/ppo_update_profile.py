"""Where an iteration of the CPU recipe spends its time, and which levers move it.

    flock .git/heavy.lock python bench/ppo_update_profile.py [--config NAME] [--threads 2]
        [--iterations 4] [--rounds 4]

Measures on the real Trainer (cpu recipe, 1024 envs x 32 steps, 2x128 ELU, 4 epochs x 4
mini-batches), each printed and written to bench/results/ppo_update_profile.json:

  baseline   collection and PPO-update seconds per iteration, end-to-end env-steps/s (median
             over --rounds blocks of --iterations, alternating with every lever's blocks, so
             the host's drift during the run reaches baseline and levers alike)
  ops        the update's torch-profiler breakdown (self CPU time per aten op, top 12)
  matmul     the update's dense-matmul FLOPs, their achieved GFLOP/s, and the end-to-end
             env-steps/s bound if everything but collection and the matmuls took no time
  levers     the update time with torch.compile (ppo.torch_compile 'default', which the
             campaign uses), with a fused Adam and with 1 thread instead of 2, each on the same
             rollout sizes (the learning maths unchanged); and with 2 or 8 mini-batches instead
             of 4, which changes what is learnt per sample (timed only: adopting one needs a
             two-seed check at equal env-steps)

Never asserts on time; every figure records the load average. What the campaign's own logs
say (validation cost, learning-rate swings, env-steps/s per run): bench/campaign_logs.py.
"""

import argparse
import contextlib
import io
import os
import statistics
import tempfile
import time
from pathlib import Path

import torch

from quad_eval.run_metadata import write_bench_record
from training import train_rl
from training.rl_configs import get_config

REPO = Path(__file__).resolve().parents[1]


def make_trainer(config: str, run_dir: Path, **ppo_overrides) -> train_rl.Trainer:
    cfg = get_config(
        config, "cpu", val_every_s=1e9, save_every_s=1e9, time_budget_s=None, **ppo_overrides
    )
    return train_rl.Trainer(cfg, run_dir, tensorboard=False, quiet=True)


def collect(trainer: train_rl.Trainer, obs: torch.Tensor) -> tuple[torch.Tensor, float]:
    """One rollout of the recipe's length into the PPO storage; (last obs, seconds)."""
    alg, env = trainer.alg, trainer.env
    t0 = time.perf_counter()
    with torch.inference_mode():
        for _ in range(trainer.cfg.schedule.num_steps_per_env):
            obs, rewards, dones, extras = env.step(alg.act(obs))
            alg.process_env_step(obs, rewards, dones, extras)
        alg.compute_returns(obs)
    return obs, time.perf_counter() - t0


def time_block(trainer: train_rl.Trainer, iterations: int) -> tuple[list, list]:
    """Collection and update seconds of ITERATIONS iterations, from the env's current state."""
    obs = trainer.env.get_observations()
    trainer.alg.train_mode()
    collect_s, update_s = [], []
    for _ in range(iterations):
        obs, c = collect(trainer, obs)
        t0 = time.perf_counter()
        trainer.alg.update()
        update_s.append(time.perf_counter() - t0)
        collect_s.append(c)
    return collect_s, update_s


def summary(trainer: train_rl.Trainer, collect_s: list, update_s: list) -> dict:
    c, u = statistics.median(collect_s), statistics.median(update_s)
    return {
        "collect_s": round(c, 4),
        "update_s": round(u, 4),
        "env_steps_per_s": round(trainer.cfg.steps_per_iteration / (c + u)),
        "iterations": len(update_s),
        "loadavg_1min": os.getloadavg()[0],
    }


def interleaved(variants: dict, iterations: int, rounds: int) -> dict:
    """Time every variant {name: (trainer, threads)} in ROUNDS alternating blocks of ITERATIONS
    iterations each (after 3 warm-up iterations, which compile a compiled one), so that the
    host's drift during the run reaches all of them alike; per variant the median collection
    and update seconds over all its iterations."""
    samples = {name: ([], []) for name in variants}
    for trainer, threads in variants.values():
        torch.set_num_threads(threads)
        time_block(trainer, 3)
    for _ in range(rounds):
        for name, (trainer, threads) in variants.items():
            torch.set_num_threads(threads)
            c, u = time_block(trainer, iterations)
            samples[name][0].extend(c)
            samples[name][1].extend(u)
    return {name: summary(variants[name][0], *samples[name]) for name in variants}


def op_breakdown(trainer: train_rl.Trainer, top: int = 12) -> list[dict]:
    from torch.profiler import ProfilerActivity, profile

    obs, _ = collect(trainer, trainer.env.get_observations())
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        trainer.alg.update()
    rows = sorted(prof.key_averages(), key=lambda e: e.self_cpu_time_total, reverse=True)
    total = sum(e.self_cpu_time_total for e in rows)
    return [
        {
            "op": e.key,
            "self_ms": round(e.self_cpu_time_total / 1e3, 2),
            "share": round(e.self_cpu_time_total / total, 3),
            "calls": e.count,
        }
        for e in rows[:top]
    ]


def matmul_flops(trainer: train_rl.Trainer) -> float:
    """Dense-matmul FLOPs of one PPO update: per sample and pass, forward 2·in·out per layer of
    actor and critic, backward twice that except the first layer's input gradient."""
    cfg = trainer.cfg
    widths = [trainer.env.obs_size, *cfg.ppo.hidden_dims]
    actor = list(zip(widths, [*cfg.ppo.hidden_dims, trainer.env.num_actions], strict=True))
    critic = list(zip(widths, [*cfg.ppo.hidden_dims, 1], strict=True))
    per_sample = 0.0
    for layers in (actor, critic):
        for k, (n_in, n_out) in enumerate(layers):
            per_sample += 2 * n_in * n_out * (2 if k == 0 else 3)
    return per_sample * cfg.steps_per_iteration * cfg.ppo.num_learning_epochs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--config", default="RL-Opt-Liss-FF_quadrotor")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--iterations", type=int, default=4, help="iterations per timed block")
    ap.add_argument("--rounds", type=int, default=4, help="alternating blocks per variant")
    ap.add_argument("--out", type=Path, default=REPO / "bench" / "results")
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    out: dict = {
        "config": args.config,
        "torch_threads": args.threads,
        "loadavg_at_start": os.getloadavg(),
    }
    with tempfile.TemporaryDirectory() as tmp:
        trainer = make_trainer(args.config, Path(tmp) / "base")
        fused = make_trainer(args.config, Path(tmp) / "fused")
        adam = fused.alg.optimizer
        fused.alg.optimizer = torch.optim.Adam(
            adam.param_groups[0]["params"], lr=fused.alg.learning_rate, fused=True
        )
        variants = {"baseline": (trainer, args.threads), "fused_adam": (fused, args.threads)}
        variants["threads_1"] = (trainer, 1)
        for n in (2, 8):
            other = make_trainer(args.config, Path(tmp) / f"mb{n}", num_mini_batches=n)
            variants[f"mini_batches_{n}"] = (other, args.threads)
        with contextlib.redirect_stderr(io.StringIO()):
            compiled = make_trainer(args.config, Path(tmp) / "compiled", torch_compile="default")
            variants["torch_compile_default"] = (compiled, args.threads)
            timed = interleaved(variants, args.iterations, args.rounds)
        torch.set_num_threads(args.threads)
        out["baseline"] = base = timed.pop("baseline")
        print(
            f"baseline: collect {base['collect_s']:.3f} s, update {base['update_s']:.3f} s, "
            f"{base['env_steps_per_s']} env-steps/s",
            flush=True,
        )
        for name, row in timed.items():
            row["update_vs_baseline"] = round(row["update_s"] / base["update_s"] - 1, 3)
            row["env_steps_per_s_vs_baseline"] = round(
                row["env_steps_per_s"] / base["env_steps_per_s"] - 1, 3
            )
            print(
                f"{name}: update {row['update_s']:.3f} s ({row['update_vs_baseline']:+.0%}), "
                f"{row['env_steps_per_s']} env-steps/s ({row['env_steps_per_s_vs_baseline']:+.0%})",
                flush=True,
            )
        out["levers"] = timed
        out["ops"] = op_breakdown(trainer)
        for row in out["ops"]:
            print(f"  {row['op']:28s} {row['self_ms']:8.1f} ms  {row['share']:.1%}")
        mm_ms = sum(r["self_ms"] for r in out["ops"] if r["op"] in ("aten::mm", "aten::addmm"))
        flops = matmul_flops(trainer)
        bound = trainer.cfg.steps_per_iteration / (base["collect_s"] + mm_ms / 1e3)
        out["matmul"] = {
            "gflop_per_update": round(flops / 1e9, 2),
            "ms": round(mm_ms, 1),
            "gflop_per_s": round(flops / mm_ms / 1e6, 1),
            "env_steps_per_s_bound_collect_plus_matmul": round(bound),
        }
        print(
            f"matmuls: {flops / 1e9:.1f} GFLOP in {mm_ms:.0f} ms = "
            f"{flops / mm_ms / 1e6:.0f} GFLOP/s; collection + matmuls alone bound the "
            f"recipe at {bound:.0f} env-steps/s",
            flush=True,
        )
    write_bench_record(args.out, "ppo_update_profile", out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
