"""`ros2 run quad_eval benchmark`: run N episodes per controller through the ROS node stack and
compare them.

Starts the recorder, sim_node, trajectory_node and, one after the other, each controller node —
as separate processes (default) or all in this process on one executor (--single-process) —
runs the episodes (task, seed, indices) in lockstep (default) or real time, records everything
into one bag and writes runs/<name>/: bag/, metrics.csv, summary.md, figures/, logs/. The table
it prints is computed from the bag (quad_eval.bag_metrics), like `analyze` would.

    ros2 run quad_eval benchmark                       # GC-Opt-Liss-FF vs RL-Opt-Liss-FF, 20 eps
    ros2 run quad_eval benchmark --controllers gc:GC-Man,gc,rl --episodes 5
    ros2 run quad_eval benchmark --controllers factory:my_module:make   # any Controller
    ros2 run quad_eval benchmark --controllers factory:my_module:make=tuned.yaml,gc,rl
"""

import argparse
import math
import signal
import sys
import time
from pathlib import Path

from quad_eval.benchmark import INTERRUPTED, BenchmarkError, raise_interrupt
from quad_eval.benchmark.orchestration import run_benchmark
from quad_eval.benchmark.specs import (
    DEFAULT_GAINS,
    DEFAULT_POLICY,
    ControllerSpec,
    parse_controllers,
    reference_node,
)

MAX_EPISODES = 1_000_000
"""Episodes per controller a run may ask for (a million lockstep episodes take months)."""
MAX_INDEX = 2**63 - 1
"""Seeds and episode indices are ROS int64 parameters and uint64 hash inputs."""
MAX_STEPS = 1_000_000


def check_args(args):
    """Every option checked before anything starts (no node, no run directory): one line."""
    from quad_sim.ball import parse_task
    from quad_sim.tasks import TASKS

    def finite_positive(name, value):
        if not (math.isfinite(value) and value > 0):
            raise BenchmarkError(f"{name} must be a positive number of seconds, got {value:g}")

    try:
        ball = parse_task(args.task)
    except ValueError as exc:
        raise BenchmarkError(f"--task: {exc}") from None
    if ball is None and args.task not in TASKS:
        raise BenchmarkError(
            f"--task must be one of {sorted(TASKS)} or ball-<time-to-catch s> "
            f"(e.g. ball-1.53), got '{args.task}'"
        )
    if not 1 <= args.episodes <= MAX_EPISODES:
        raise BenchmarkError(f"--episodes must be in 1..{MAX_EPISODES:,}, got {args.episodes}")
    if not 0 <= args.seed <= MAX_INDEX:
        raise BenchmarkError(f"--seed must be in 0..2^63-1, got {args.seed}")
    if not 0 <= args.first_episode <= MAX_INDEX - args.episodes:
        raise BenchmarkError(
            f"--first-episode must be in 0..2^63-1-episodes, got {args.first_episode}"
        )
    if not 1 <= args.steps <= MAX_STEPS:
        raise BenchmarkError(f"--steps must be in 1..{MAX_STEPS:,}, got {args.steps}")
    if not (math.isfinite(args.dr_level) and 0.0 <= args.dr_level < 1.0):
        raise BenchmarkError(f"--dr-level must be in [0, 1) (0.2 = 20 %), got {args.dr_level:g}")
    finite_positive("--timeout", args.timeout)
    finite_positive("--startup-timeout", args.startup_timeout)
    finite_positive("--drain-timeout", args.drain_timeout)
    if args.episode_timeout is not None:
        finite_positive("--episode-timeout", args.episode_timeout)
    if not (math.isfinite(args.max_dropped) and 0.0 <= args.max_dropped <= 1.0):
        raise BenchmarkError(
            f"--max-dropped must be a fraction in [0, 1], got {args.max_dropped:g}"
        )
    if args.domain_id is not None and not 0 <= args.domain_id <= 232:
        raise BenchmarkError(f"--domain-id must be in 0..232, got {args.domain_id}")
    if not args.namespace.startswith("/") or args.namespace.rstrip("/") == "":
        raise BenchmarkError(
            f"--namespace must be an absolute name like /quad, got '{args.namespace}'"
        )


def validate(args, specs: list[ControllerSpec]):
    """Fail before starting anything: unknown vehicle, missing gains / policy."""
    from quad_sim.vehicles import load_vehicle

    try:
        vehicle = load_vehicle(args.vehicle)
    except (ValueError, FileNotFoundError) as exc:
        raise BenchmarkError(str(exc)) from None
    import torch

    for spec in specs:
        try:
            from quad_eval.controllers import build_controller

            build_controller(spec.kind, spec.source, vehicle, dtype=torch.float64)
        except (ValueError, FileNotFoundError, KeyError, NotImplementedError) as exc:
            raise BenchmarkError(f"controller {spec.kind}:{spec.source}: {exc}") from None
        except Exception as exc:  # a user factory that fails to build, in one line
            raise BenchmarkError(
                f"controller {spec.kind}:{spec.source}: building it failed: "
                f"{type(exc).__name__}: {exc}"
            ) from None
    return vehicle


def run_dir_for(args) -> Path:
    """runs/<name>/, refused before anything starts when it exists already with anything in
    it (a bag, or the files of a run that made none: they would be overwritten)."""
    name = args.name or time.strftime("bench-%Y%m%d-%H%M%S", time.gmtime())
    if not name or "/" in name or name in (".", ".."):
        raise BenchmarkError(f"--name must be a plain folder name, got '{name}'")
    runs = Path(args.runs_dir)
    if runs.exists() and not runs.is_dir():
        raise BenchmarkError(f"--runs-dir '{runs}' is a file, not a folder")
    run_dir = runs / name
    if (run_dir / "bag").exists():
        raise BenchmarkError(f"{run_dir / 'bag'} exists already: choose another --name")
    if run_dir.exists() and not run_dir.is_dir():
        raise BenchmarkError(f"{run_dir} exists and is not a folder: choose another --name")
    if run_dir.is_dir() and any(run_dir.iterdir()):
        raise BenchmarkError(
            f"{run_dir} exists already and is not empty (a run of that name "
            "without a bag): choose another --name or remove it"
        )
    try:  # made (and its writability proven) before any node starts
        run_dir.mkdir(parents=True, exist_ok=True)
        probe = run_dir / ".write-probe"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        where = "--runs-dir" if args.runs_dir != "runs" else "the working directory's runs/"
        raise BenchmarkError(
            f"cannot write the run folder {run_dir} ({where} '{runs}'): {exc.strerror or exc}"
        ) from None
    return run_dir


def build_parser():
    p = argparse.ArgumentParser(
        prog="ros2 run quad_eval benchmark",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--controllers",
        default="gc,rl",
        help="comma list of gc[:GAINS], rl[:POLICY], "
        "factory:MODULE:FUNCTION[=PARAMS.yaml], factory:PARAMS.yaml (a "
        "parameter file: factory, params, metadata; default: gc,rl)",
    )
    p.add_argument("--gains", default=DEFAULT_GAINS, help="gain set of a bare 'gc'")
    p.add_argument("--policy", default=DEFAULT_POLICY, help="policy of a bare 'rl'")
    p.add_argument("--episodes", type=int, default=20, help="episodes per controller")
    p.add_argument("--first-episode", type=int, default=0, help="first episode index")
    p.add_argument(
        "--task",
        default="lissajous",
        help="lissajous | hover | ball-<time-to-catch s> (ball catching, e.g. "
        "ball-1.53: ball_node replaces trajectory_node)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--vehicle", default="quadrotor")
    p.add_argument("--dynamics", default="simple", choices=("simple", "realistic"))
    p.add_argument("--dr-level", type=float, default=0.0)
    p.add_argument("--steps", type=int, default=500, help="control steps per episode")
    p.add_argument("--clock", default="lockstep", choices=("lockstep", "realtime"))
    p.add_argument(
        "--single-process", action="store_true", help="all nodes in this process on one executor"
    )
    p.add_argument("--storage", default="mcap", choices=("mcap", "sqlite3"))
    p.add_argument("--name", default=None, help="run name (default: bench-<UTC time>)")
    p.add_argument("--runs-dir", default="runs")
    p.add_argument("--namespace", default="/quad")
    p.add_argument(
        "--timeout",
        type=float,
        default=5.0,
        help="lockstep: seconds the simulator waits for a command",
    )
    p.add_argument("--startup-timeout", type=float, default=60.0)
    p.add_argument(
        "--drain-timeout",
        type=float,
        default=60.0,
        help="seconds the recorder is given, after the last episode, to write every "
        "episode's last message into the bag (a lagging recorder)",
    )
    p.add_argument(
        "--episode-timeout",
        type=float,
        default=None,
        help="wall seconds before an episode that has not ended is given up "
        "(default: lockstep (steps + 1) x --timeout + 30, real time "
        "2 x steps x 0.02 + 4 x --timeout + 30)",
    )
    p.add_argument(
        "--max-dropped",
        type=float,
        default=0.01,
        help="real time: a controller whose dropped commands exceed this fraction "
        "of its control steps fails the run (default 0.01 = 1 %%)",
    )
    p.add_argument(
        "--domain-id",
        type=int,
        default=None,
        help="ROS_DOMAIN_ID of the run (default: a free one of its own, 210..232 or "
        "101..109, with discovery on this machine only)",
    )
    p.add_argument("--dtype", default="float64", choices=("float64", "float32"))
    p.add_argument("--no-report", action="store_true", help="skip figures and summary")
    p.add_argument("--quiet", action="store_true", help="no per-episode progress")
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    # SIGINT and SIGTERM end the run keeping what was recorded, even when this process was
    # started with SIGINT ignored (a background job of a non-interactive shell)
    INTERRUPTED.clear()
    previous = (
        signal.signal(signal.SIGINT, raise_interrupt),
        signal.signal(signal.SIGTERM, raise_interrupt),
    )
    try:
        return run(args)
    except BenchmarkError as exc:
        print(f"benchmark: ERROR: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("benchmark: interrupted", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGINT, previous[0])
        signal.signal(signal.SIGTERM, previous[1])


def run(args) -> int:
    """Check every option (nothing started, no run directory made on failure), then run."""
    check_args(args)
    specs = parse_controllers(args.controllers, args.gains, args.policy)
    validate(args, specs)
    reference_node(args.task)
    return run_benchmark(args, specs, run_dir_for(args))


if __name__ == "__main__":
    raise SystemExit(main())
