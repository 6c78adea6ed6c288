"""`ros2 run quad_eval evaluate`: evaluate one controller on held-out episodes (batched).

    ros2 run quad_eval evaluate --controller gc --gains GC-Opt-Liss-FF --task lissajous \
        --vehicle quadrotor --dynamics simple --dr-level 0 --episodes 1000 --seed 0 \
        --out runs/eval

Episodes are (task, seed, index) with purpose 'eval', which never coincide with the 'tune' or
'train' episodes used for optimisation. Writes into --out:
  metrics.csv    one row per episode (quad_eval.metrics_csv: the columns every run writes)
  summary.json   exactly: episodes, reward_mean, reward_std, pos_rmse_mean, pos_rmse_std,
                 yaw_rmse_mean, yaw_rmse_std, failures
  run.json       provenance (options, command) and the full summary (medians, IQRs)
  errors.png     position and yaw error over time (median, inter-quartile band)
"""

import argparse
import json
import math
import shlex
import sys
from pathlib import Path

import torch

from quad_eval.controllers import build_controller
from quad_eval.evaluation import Condition
from quad_eval.evaluation import evaluate as evaluate_condition
from quad_eval.metrics import summarize
from quad_eval.metrics_csv import offline_rows, write_metrics_csv
from quad_eval.objective import ObjectiveConfig
from quad_eval.plots import plot_error_over_time
from quad_sim.devices import device_arg
from quad_sim.tasks import CONTROL_DT, EPISODE_STEPS
from quad_sim.vehicles import TRACKED_POINTS, load_vehicle

MAX_EPISODES = 100_000
"""Episodes of one evaluate run (one batch: 1e5 x 500 steps of error history is ~0.4 GB)."""
SUMMARY_KEYS = (
    "episodes",
    "reward_mean",
    "reward_std",
    "pos_rmse_mean",
    "pos_rmse_std",
    "yaw_rmse_mean",
    "yaw_rmse_std",
    "failures",
)


def parse_args(argv=None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="evaluate", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--controller",
        required=True,
        help="gc | rl | factory:MODULE:FUNCTION[=PARAMS.yaml] | factory:PARAMS.yaml "
        "(any Controller, quad_sim.controller_factory)",
    )
    p.add_argument("--gains", help="GC gain-set NAME or YAML file (--controller gc)")
    p.add_argument("--policy", help="RL policy NAME or file (--controller rl)")
    p.add_argument("--task", choices=("lissajous", "hover"), default="lissajous")
    p.add_argument("--vehicle", default="quadrotor", help="quadrotor | aerial_manipulator | YAML")
    p.add_argument("--dynamics", choices=("simple", "realistic"), default="simple")
    p.add_argument(
        "--dr-level", type=float, default=0.0, help="domain randomisation level (0, 0.2, 0.4)"
    )
    p.add_argument(
        "--dr", type=float, dest="dr_level", default=argparse.SUPPRESS, help=argparse.SUPPRESS
    )  # the old spelling, still accepted
    p.add_argument(
        "--point",
        choices=TRACKED_POINTS,
        default=None,
        help="tracked point (default: 'ee' for a manipulator, else 'com')",
    )
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--seed", type=int, default=0, help="evaluation episode seed")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--device", default="cpu", type=device_arg, help="cpu | cuda | cuda:N")
    p.add_argument("--dtype", choices=("float32", "float64"), default="float32")
    p.add_argument("--steps", type=int, default=EPISODE_STEPS, help="control steps per episode")
    p.add_argument(
        "--delta-p",
        type=float,
        default=0.1,
        help="position tolerance of the reward (SPEC.md: 0.1; the authors' "
        "evaluation scores at 0.8)",
    )
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    if args.controller.startswith("factory:"):
        args.controller, source = "factory", args.controller.removeprefix("factory:")
    elif args.controller not in ("gc", "rl"):
        p.error(
            "--controller must be gc, rl or factory:MODULE:FUNCTION[=PARAMS.yaml], got "
            f"'{args.controller}'"
        )
    else:
        source = args.gains if args.controller == "gc" else args.policy
    if source is None:
        need = "gains" if args.controller == "gc" else "policy"
        p.error(f"--controller {args.controller} needs --{need}")
    if not 1 <= args.episodes <= MAX_EPISODES:
        p.error(
            f"--episodes must be in 1..{MAX_EPISODES:,} (all episodes run as one batch), "
            f"got {args.episodes}"
        )
    if not 0 <= args.seed <= 2**63 - 1:
        p.error(f"--seed must be in 0..2^63-1, got {args.seed}")
    if not 1 <= args.steps <= 100_000:
        p.error(f"--steps must be in 1..100000, got {args.steps}")
    if not (math.isfinite(args.delta_p) and args.delta_p > 0):
        p.error(f"--delta-p must be a positive number, got {args.delta_p}")
    if not (math.isfinite(args.dr_level) and 0.0 <= args.dr_level < 1.0):
        p.error(f"--dr-level must be in [0, 1), got {args.dr_level:g}")
    args.source = source
    args.argv = list(sys.argv[1:] if argv is None else argv)
    return args


def argv_list(args: argparse.Namespace) -> list[str]:
    return list(getattr(args, "argv", []))


class EvaluateError(Exception):
    """A reason evaluate cannot run or write its outputs (one line, exit 2)."""


def prepare_output(out: Path) -> Path:
    """Create --out (a folder) and prove it writable before any work is done."""
    if out.exists() and not out.is_dir():
        raise EvaluateError(f"--out '{out}' exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".evaluate-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise EvaluateError(f"--out '{out}': cannot write there ({exc.strerror or exc})") from None
    return out


def strict_json(value):
    """VALUE with every NaN float as None (null): an undefined RMSE, strict JSON."""
    if isinstance(value, dict):
        return {k: strict_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json(v) for v in value]
    return None if isinstance(value, float) and math.isnan(value) else value


def evaluate(args: argparse.Namespace) -> dict:
    out = prepare_output(Path(args.out))
    dtype = getattr(torch, args.dtype)
    vehicle = load_vehicle(args.vehicle)
    controller = build_controller(
        args.controller, args.source, vehicle, device=args.device, dtype=dtype
    )
    condition = Condition(
        vehicle,
        args.task,
        args.dynamics,
        args.dr_level,
        "eval",
        args.seed,
        args.episodes,
        args.steps,
        args.point,
        ObjectiveConfig(delta_p=args.delta_p),
        dtype=args.dtype,
        device=args.device,
    )
    bar = None
    if not args.no_progress:
        from tqdm import tqdm

        bar = tqdm(total=args.steps, unit="step", desc=f"evaluate {args.source}")
    result = evaluate_condition(
        controller,
        condition,
        keep_history=True,
        progress=(lambda k, n: bar.update(1)) if bar else None,
    )
    if bar is not None:
        bar.close()
    m, episodes = result.metrics, result.episodes
    write_metrics_csv(
        offline_rows(
            m,
            run=out.resolve().name,
            label=args.source,
            vehicle=vehicle.name,
            task=args.task,
            seed=args.seed,
            indices=episodes.indices.tolist(),
            purpose="eval",
            dynamics=args.dynamics,
            dr_level=args.dr_level,
        ),
        out / "metrics.csv",
    )
    full = summarize(m)
    summary = {k: full[k] for k in SUMMARY_KEYS}
    (out / "summary.json").write_text(json.dumps(strict_json(summary), indent=2) + "\n")
    run = {
        "controller": args.controller,
        "source": args.source,
        **condition.record(),
        "device": args.device,
        "command": "evaluate " + shlex.join(argv_list(args)),
        "summary": full,
    }
    (out / "run.json").write_text(json.dumps(strict_json(run), indent=2) + "\n")
    plot_error_over_time(
        {args.source: m.error_history},
        CONTROL_DT,
        out / "errors.png",
        title=f"{args.source} · {vehicle.name} · {args.task} · {args.dynamics}"
        f" · DR {args.dr_level:g}",
    )
    return summary


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        summary = evaluate(args)
    except (EvaluateError, ValueError, FileNotFoundError, KeyError, NotImplementedError) as exc:
        print(f"evaluate: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(
            f"evaluate: error: cannot write '{exc.filename}': {exc.strerror or exc}",
            file=sys.stderr,
        )
        return 2
    print(json.dumps(strict_json({k: summary[k] for k in SUMMARY_KEYS})))
    return 0


if __name__ == "__main__":
    sys.exit(main())
