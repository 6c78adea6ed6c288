"""`ros2 run quad_eval experiments`: the experiments of SPEC.md, one command each.

    ros2 run quad_eval experiments \\
        --experiment ablation|best|transient|ball|dr|dynamics|lag|seeds|all [--episodes 1000] \\
        [--seed 0] [--out runs/experiments] [--skip-missing]
    ros2 run quad_eval experiments --controllers factory:MOD:FUNC=PARAMS.yaml,gc:NAME,rl:NAME \\
        [--vehicle quadrotor] [--task lissajous]     # any controllers, paired statistics

Evaluates every model an experiment needs on the same 'eval' episodes (batched; a cell that two
experiments share runs once), and writes <out>/<experiment>/: README.md (table, figure, the
paired statistics and the sentences they support), table.md, table.csv, stats.csv,
metrics.csv (every episode, quad_eval.metrics_csv), figures (PNG) and provenance.json (commit,
model files and their SHA-256). With several experiments
(--experiment all) it also writes the report <out>/README.md.

With --ros (best of the best) the first --ros-episodes of the same episodes also run through
the ROS nodes (`benchmark`) and the bag-based metrics are checked against the offline ones.

A model an experiment needs that is not shipped is an error (exit code 2): one line per missing
model, naming it and the command that trains or tunes it. --skip-missing runs without them and
lists them, with their commands, in the outputs.
"""

import argparse
import shlex
import sys
import time
from pathlib import Path

from quad_eval.experiments.registry import EXPERIMENTS
from quad_sim.ball import THROW_ORIGINS
from quad_sim.devices import device_arg


def build_parser():
    p = argparse.ArgumentParser(
        prog="ros2 run quad_eval experiments",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--experiment", choices=[*EXPERIMENTS, "all"], help="required unless --controllers is given"
    )
    p.add_argument(
        "--controllers",
        default=None,
        help="instead of --experiment: compare these controllers (gc:NAME, rl:NAME, "
        "factory:MODULE:FUNCTION[=PARAMS.yaml], factory:PARAMS.yaml; the first "
        "against each other) on --vehicle and --task (experiments/compare.py)",
    )
    p.add_argument("--vehicle", default="quadrotor", help="with --controllers")
    p.add_argument("--task", default="lissajous", help="with --controllers: lissajous | hover")
    p.add_argument("--episodes", type=int, default=1000, help="'eval' episodes per cell")
    p.add_argument("--seed", type=int, default=0, help="evaluation episode seed")
    p.add_argument("--out", default="runs/experiments", help="output folder")
    p.add_argument(
        "--skip-missing",
        action="store_true",
        help="run without the models that are not shipped (listed in the outputs)",
    )
    p.add_argument("--steps", type=int, default=500, help="control steps per tracking episode")
    p.add_argument(
        "--ball-evaluations",
        type=int,
        default=100,
        help="ball-catching evaluations (5 throws each) per time-to-catch",
    )
    p.add_argument(
        "--ball-throws",
        choices=THROW_ORIGINS,
        default="start",
        help="where the balls are thrown from: above the start position, every throw "
        "('start', the authors' geometry), or above the previous crossing point "
        "('previous', the project's former geometry)",
    )
    p.add_argument(
        "--ros",
        action="store_true",
        help="best of the best: also run --ros-episodes of the same episodes through "
        "the ROS nodes (benchmark) and check that the bag-based metrics equal "
        "the offline ones (exit 1 if not)",
    )
    p.add_argument(
        "--ros-episodes",
        type=int,
        default=20,
        help="episodes of the ROS parity run (the first of the same 'eval' episodes)",
    )
    p.add_argument(
        "--delta-p",
        type=float,
        default=0.1,
        help="position tolerance of the reward the statistics use (SPEC.md: 0.1); "
        "every table also shows the reward at 0.8, as the authors' evaluation "
        "scores it",
    )
    p.add_argument("--device", default="cpu", type=device_arg, help="cpu | cuda | cuda:N")
    p.add_argument("--no-progress", action="store_true")
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from quad_eval.experiments.registry import get_experiments
    from quad_eval.experiments.report import metadata, write_experiment, write_report
    from quad_eval.experiments.runner import (
        ExperimentEvaluator,
        RunOptions,
        missing_models,
        run_experiment,
    )

    try:
        options = RunOptions(
            episodes=args.episodes,
            seed=args.seed,
            steps=args.steps,
            ball_evaluations=args.ball_evaluations,
            ball_throw_origin=args.ball_throws,
            delta_p=args.delta_p,
            device=args.device,
            progress=not args.no_progress,
        )
    except ValueError as exc:
        print(f"experiments: ERROR: {exc}", file=sys.stderr)
        return 2
    if (args.experiment is None) == (args.controllers is None):
        print(
            "experiments: ERROR: give --experiment or --controllers (one of them)", file=sys.stderr
        )
        return 2
    try:
        if args.controllers is not None:
            from quad_eval.experiments.compare import compare_experiment

            experiments = [compare_experiment(args.controllers, args.vehicle, args.task)]
        else:
            experiments = get_experiments(args.experiment)
    except ValueError as exc:
        print(f"experiments: ERROR: {exc}", file=sys.stderr)
        return 2
    missing = missing_models(experiments)
    if missing and not args.skip_missing:
        for m in missing:
            print(f"experiments: ERROR: {m} (or pass --skip-missing)", file=sys.stderr)
        return 2
    for m in missing:
        print(f"experiments: warning: skipped {m}", file=sys.stderr)
    t0 = time.monotonic()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    meta = metadata()
    evaluator = ExperimentEvaluator(options)
    results, sections, failed = [], [], False
    for exp in experiments:
        t = time.monotonic()
        res = run_experiment(exp, evaluator)
        number = list(EXPERIMENTS).index(exp.name) + 1 if exp.name in EXPERIMENTS else 1
        section = write_experiment(res, out, meta, number)
        if args.ros and exp.name == "best":
            from quad_eval.experiments.ros_parity import ros_parity

            parity, ok = ros_parity(res, out, args.ros_episodes)
            with open(out / exp.name / "README.md", "a") as f:
                f.write("\n" + parity)
            section += "\n" + parity
            failed |= not ok
        sections.append(section)
        results.append(res)
        print(
            f"experiments: {exp.name}: {len(res.models)} models, {len(res.missing)} missing, "
            f"{len(res.tests)} tests, {time.monotonic() - t:.1f} s -> {out / exp.name}/",
            file=sys.stderr,
        )
    wall = time.monotonic() - t0
    if len(results) > 1:
        command = "ros2 run quad_eval experiments " + shlex.join(
            sys.argv[1:] if argv is None else list(argv)
        )
        path = write_report(results, sections, out, meta, wall, command)
        print(f"experiments: report {path}", file=sys.stderr)
    print(f"experiments: {evaluator.rollouts} batched rollouts in {wall:.1f} s", file=sys.stderr)
    if failed:
        print(
            "experiments: ERROR: the ROS parity of best of the best failed (see "
            f"{out / 'best' / 'ros_parity.json'})",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
