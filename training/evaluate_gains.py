"""Write held-out metrics into a gain file that was not made by tune_gc (the hand-tuned GC-Man).

    python -m training.evaluate_gains ros2_ws/src/quad_gc/config/gains/quadrotor/GC-Man.yaml \
        --task lissajous --task hover

For each --task: 1000 'eval' episodes (seed 0) under the file's dynamics and DR level
(quad_eval.evaluation), stored as `metadata.eval` (the first task) and `metadata.eval_<task>`
(every task), the same summary that tune_gc writes for the tuned sets, plus
`metadata.eval_commit`. With --dtype float64 the summaries go to `eval_float64_<task>` instead
(the precision in which a later re-evaluation reproduces them to ~1e-10, bench/shipped_models.py).
The comment header is kept.
"""

import argparse
import sys
from pathlib import Path

from quad_eval.evaluation import DTYPES, Condition
from quad_eval.run_metadata import commit_label
from quad_gc.gains import gains_from_dict, save_gains
from quad_sim.yaml_files import load_yaml_file
from training.scoring import score_gains

EVAL_EPISODES = 1000
"""Held-out 'eval' episodes (seed 0) whose metrics go into the gain file (reported only)."""


def _header(path: Path) -> str | None:
    lines = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        lines.append(line[1:].removeprefix(" "))
    return "\n".join(lines) or None


def evaluate_file(
    path: Path, tasks: list[str], episodes: int = EVAL_EPISODES, dtype: str = "float32"
) -> dict:
    """Add held-out metrics for `tasks` to the gain file at `path`; returns them by task."""
    data = load_yaml_file(path, "gains file")
    vehicle = data.get("vehicle") if isinstance(data, dict) else None
    gains = gains_from_dict(data, f"gains file '{path}'", vehicle)
    md = dict(gains.metadata)
    results = {}
    for task in tasks:
        cond = Condition(
            gains.vehicle,
            task,
            md.get("dynamics", "simple"),
            float(md.get("dr") or 0.0),
            "eval",
            0,
            episodes,
            dtype=dtype,
        )
        results[task] = score_gains(str(path), cond)
        md[f"eval_{task}" if dtype == "float32" else f"eval_{dtype}_{task}"] = results[task]
    if dtype == "float32":
        md["eval"] = results[tasks[0]]
    md["eval_commit"] = commit_label()  # the code that measured them (the file may be older)
    save_gains(gains.with_values(metadata=md), path, header=_header(path))
    return results


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("file", type=Path, help="gains YAML")
    p.add_argument("--task", action="append", choices=("lissajous", "hover"), required=True)
    p.add_argument("--episodes", type=int, default=EVAL_EPISODES)
    p.add_argument("--dtype", choices=DTYPES, default="float32")
    args = p.parse_args(argv)
    if not args.file.is_file():
        p.error(f"gains file '{args.file}' does not exist")
    if args.episodes < 1:
        p.error("--episodes must be >= 1")
    for task, ev in evaluate_file(args.file, args.task, args.episodes, args.dtype).items():
        print(
            f"{args.file.name} on {task}: reward {ev['reward_mean']:.3f} ± "
            f"{ev['reward_std']:.3f}, {ev['failures']} failures"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
