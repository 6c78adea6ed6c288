#!/usr/bin/env python3
"""The held-out episodes whose float32 reward moves most between the kernels and the eager-torch
oracle (bench/shipped_rewards.py lists them), rerun in float32 and float64 with both.

Float32 rounding decides these chaotic episodes (saturated, bang-bang flights): kernels and
oracle differ by whole reward points in float32, while in float64 they agree to ~1e-7. Light
(a few episodes):

    python bench/chaotic_episodes.py
"""

from pathlib import Path

import torch

from bench.shipped_rewards import oracle_rewards
from quad_eval.rollout import RolloutConfig, rollout
from quad_gc.controller import GeometricController
from quad_gc.gains import load_gains
from quad_sim.dynamics import DynamicsConfig
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import QUADROTOR
from tests.oracle import gc_controller_torch

ROOT = Path(__file__).resolve().parents[1]

CASES = [("GC-Opt-Liss-FF", [546, 59, 644, 661, 78], 0.0),
         ("GC-Opt-Liss-FF-DR40", [547, 30, 521], 0.4)]
"""(quadrotor set, 'eval' episode indices (seed 0), DR level) from bench/shipped_rewards.py."""


def main():
    for name, indices, dr in CASES:
        gains = load_gains(name, "quadrotor")
        print(f"{name}, eval episodes {indices}:")
        for dtype in (torch.float32, torch.float64):
            eps = make_episodes("lissajous", 0, indices, purpose="eval", dtype=dtype)
            cfg = RolloutConfig(vehicle=QUADROTOR, dynamics=DynamicsConfig(), dr_level=dr)
            kernels = rollout(GeometricController(gains, QUADROTOR, dtype=dtype), eps,
                              cfg).metrics.reward
            oracle_ctrl = gc_controller_torch.GeometricController(gains, QUADROTOR, dtype=dtype)
            oracle_ctrl.reset(torch.ones(len(indices), dtype=torch.bool))
            with torch.inference_mode():
                oracle = oracle_rewards(oracle_ctrl.act, eps, QUADROTOR, "simple", dr, 10, False)
            diff = (kernels - oracle).abs().max().item()
            print(f"  {str(dtype):14} kernels {[round(v, 4) for v in kernels.tolist()]}\n"
                  f"  {'':14} oracle  {[round(v, 4) for v in oracle.tolist()]}   "
                  f"max |diff| {diff:.1e}")


if __name__ == "__main__":
    main()
