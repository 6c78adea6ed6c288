#!/usr/bin/env python3
"""How long does each controller's closed loop keep round-off from growing?

    python bench/roundoff_horizon.py [--controllers rl:RL-Opt-Liss-FF,gc:GC-Opt-Liss-FF]
                                     [--episodes 100] [--steps 200] [--jitter 1e-12]

For each controller (quadrotor, Lissajous, Simple dynamics, float64, 'val' episodes, seed 0) it
flies the episodes twice, the second time with every initial position shifted by --jitter (m),
and counts the control steps from the start over which the per-step position and yaw errors of
the two flights still agree to 1e-6 (relative, 1e-10 absolute floor): the *predictable
horizon*. A contracting closed loop (the GC) keeps it for the whole episode; one that amplifies
small differences (a policy's aggressive manoeuvres) loses it within a second or two. This is
why bag-vs-rollout parity (tests/ros/test_stack.py) checks a policy strictly only over that
horizon. Prints the median, minimum and the share of episodes predictable to the end, and
writes bench/results/roundoff_horizon.json (with the load). Light: two batched rollouts each.
"""

import argparse
import dataclasses
import sys
from pathlib import Path

import torch

from quad_eval.controllers import build_controller
from quad_eval.metrics import agreeing_prefix
from quad_eval.rollout import RolloutConfig, rollout
from quad_eval.run_metadata import write_bench_record
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import QUADROTOR

REPO = Path(__file__).resolve().parents[1]
RTOL, ATOL = 1e-6, 1e-10


def predictable_steps(kind: str, source: str, episodes: int, steps: int, jitter: float):
    """(N,) control steps from the start over which a `jitter` (m) shift of the start moves no
    per-step error by more than RTOL."""
    batch = make_episodes("lissajous", 0, range(episodes), dtype=torch.float64, purpose="val")
    shifted = dataclasses.replace(batch, position_offset=batch.position_offset + jitter)
    config = RolloutConfig(QUADROTOR, steps=steps, keep_history=True)
    a, b = (
        rollout(
            build_controller(kind, source, QUADROTOR, dtype=torch.float64), e, config
        ).metrics.error_history
        for e in (batch, shifted)
    )
    return agreeing_prefix(b, a, RTOL, ATOL)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--controllers", default="rl:RL-Opt-Liss-FF,gc:GC-Opt-Liss-FF")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--jitter", type=float, default=1e-12, help="start shift, m")
    args = ap.parse_args(argv)
    if args.episodes < 1 or args.steps < 1 or not args.jitter > 0:
        ap.error("--episodes and --steps must be >= 1 and --jitter > 0")
    rows = []
    for spec in args.controllers.split(","):
        kind, sep, source = spec.partition(":")
        if not sep or not source:
            ap.error(f"--controllers: '{spec}' is not KIND:NAME (e.g. rl:RL-Opt-Liss-FF)")
        n = predictable_steps(kind, source, args.episodes, args.steps, args.jitter).double()
        row = {
            "controller": spec,
            "median_steps": n.median().item(),
            "min_steps": n.min().item(),
            "share_to_the_end": (n == args.steps).double().mean().item(),
        }
        rows.append(row)
        print(
            f"{spec:28s} predictable for a median {row['median_steps']:.0f} of {args.steps} "
            f"steps (min {row['min_steps']:.0f}); {100 * row['share_to_the_end']:.0f} % of "
            f"{args.episodes} 'val' episodes to the end"
        )
    record = {"episodes": args.episodes, "steps": args.steps, "jitter_m": args.jitter}
    write_bench_record(REPO / "bench" / "results", "roundoff_horizon", {**record, "rows": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
