"""Re-measure a policy file's held-out metrics with the current code (its `metadata.eval`).

    python -m training.evaluate_policy \
        ros2_ws/src/quad_rl/config/policies/quadrotor/RL-Opt-Liss-FF.pt

1000 'eval' episodes (seed 0, δ_p = 0.1) of the policy's own task, vehicle, dynamics and DR
level, exactly as train_rl's export measures them; the previous summary is kept as
`metadata.eval_previous` and the measuring commit as `metadata.eval_commit`. Used when the
simulation code changed under a shipped policy (e.g. the Warp kernels replaced eager torch:
float32 rounding moves single chaotic episodes). With --dtype float64 the summary goes to
`metadata.eval_float64` instead (the precision in which a later re-evaluation reproduces it,
bench/shipped_models.py). The network is not touched.
"""

import argparse
import sys
from pathlib import Path

from quad_eval.evaluation import DTYPES
from quad_eval.run_metadata import commit_label
from quad_rl.policy import load_policy, save_policy
from training.scoring import policy_held_out


def evaluate_file(path: Path, episodes: int = 1000, dtype: str = "float32") -> dict:
    summary = policy_held_out(load_policy(path), episodes, dtype=dtype)
    policy = load_policy(path)  # a fresh copy: the evaluation cast the network to `dtype`
    meta = dict(policy.metadata)
    if dtype == "float32":
        if "eval" in meta:
            meta["eval_previous"] = meta["eval"]
        meta["eval"] = summary
    else:
        meta[f"eval_{dtype}"] = summary
    meta["eval_commit"] = commit_label()
    save_policy(path, policy.network, meta)
    return summary


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("file", type=Path, nargs="+", help="policy file(s)")
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--dtype", choices=DTYPES, default="float32")
    args = p.parse_args(argv)
    missing = [str(f) for f in args.file if not f.is_file()]
    if missing:
        p.error(f"policy file(s) not found: {', '.join(missing)}")
    if args.episodes < 1:
        p.error("--episodes must be >= 1")
    for path in args.file:
        s = evaluate_file(path, args.episodes, args.dtype)
        print(
            f"{path.name}: reward {s['reward_mean']:.3f} ± {s['reward_std']:.3f}, "
            f"{s['failures']} failures ({s['episodes']} eval episodes)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
