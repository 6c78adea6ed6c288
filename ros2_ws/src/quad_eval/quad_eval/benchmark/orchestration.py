"""One benchmark run, in order: its isolation (a ROS domain of its own, discovery on this
machine only, /clock inside the namespace, a run id every episode event carries, the run
metadata), the recorder, simulator and reference nodes, then each controller node in turn and
its episodes, and at the end (error and Ctrl-C / SIGTERM included) every node stopped, the bag
closed and the report written from it (quad_eval.benchmark.report).

The ROS graph is reached through quad_eval.ros.orchestrator and the nodes are hosted by
quad_eval.ros.hosting, both imported when a run starts."""

import json
import os
import signal
import sys
import time
from pathlib import Path

from quad_eval.benchmark import BenchmarkError
from quad_eval.benchmark.specs import reference_node
from quad_eval.run_isolation import DomainLease


def raise_interrupt(signum, frame):
    """SIGTERM handler: unwind like Ctrl-C (stop the nodes, keep what was recorded)."""
    raise KeyboardInterrupt


def episode_deadline(args) -> float:
    """Wall seconds after which the benchmark gives up on an episode that has not ended: a
    safety net behind the simulator's own per-step watchdog (--timeout), so it allows every
    step its full --timeout (lockstep) or the episode's wall duration (real time), plus 30 s.
    --episode-timeout overrides it."""
    if args.episode_timeout is not None:
        return args.episode_timeout
    if args.clock == "lockstep":
        return (args.steps + 1) * args.timeout + 30.0
    return 2 * args.steps * 0.02 + 4 * args.timeout + 30.0


def run_benchmark(args, specs, run_dir: Path) -> int:
    """Run the checked options (quad_eval.benchmark.cli.check_args) on a ROS domain leased for
    this run; returns the exit code."""
    try:
        lease = (DomainLease.acquire() if args.domain_id is None
                 else DomainLease.fixed(args.domain_id))
    except (RuntimeError, OSError) as exc:
        raise BenchmarkError(str(exc)) from None
    try:
        return _run(args, specs, run_dir, run_dir / "bag", lease)
    finally:
        lease.release()


def _run(args, specs, run_dir: Path, bag_dir: Path, lease) -> int:
    """The run on its leased domain; returns the exit code (130 after an interrupt)."""
    import uuid

    from quad_eval.run_metadata import run_metadata

    # Isolation (docs/ros_interface.md): a ROS domain of this run's own, discovery on this
    # machine only, /clock inside the namespace, and a run id every episode event carries.
    if args.domain_id is None:
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ["ROS_DOMAIN_ID"] = str(lease.domain_id)
    run_id = f"{run_dir.name}-{uuid.uuid4().hex[:8]}"
    ns = args.namespace.rstrip("/")
    clock_topic = f"{ns}/clock"
    remaps = (f"/clock:={clock_topic}",)
    run_dir.mkdir(parents=True, exist_ok=True)
    meta = run_metadata(
        controllers=[vars(s) for s in specs], task=args.task, seed=args.seed,
        episodes={"first": args.first_episode, "count": args.episodes},
        vehicle=args.vehicle, dynamics=args.dynamics, dr_level=args.dr_level, steps=args.steps,
        clock_mode=args.clock, single_process=args.single_process, dtype=args.dtype,
        storage=args.storage, run_id=run_id, ros_domain_id=lease.domain_id,
        namespace=args.namespace, clock_topic=clock_topic)
    if not args.quiet:
        print(f"benchmark: run {run_id} on ROS_DOMAIN_ID={lease.domain_id}"
              + (" (isolated; --domain-id to choose)" if args.domain_id is None else "")
              + f", namespace {args.namespace}, clock {clock_topic}", file=sys.stderr, flush=True)

    from quad_eval.benchmark.report import report
    from quad_eval.ros.hosting import InProcessHost, ProcessHost
    from quad_eval.ros.orchestrator import Orchestrator

    # Ctrl-C and SIGTERM unwind through `finally` below, which stops every node (the recorder
    # closes the bag), and the report is still written: rclpy's own handlers would only shut
    # the context down (Orchestrator.start installs none).
    orch = Orchestrator.start(lease.domain_id, args.namespace, run_id)
    signal.signal(signal.SIGTERM, raise_interrupt)
    host = (InProcessHost(orch.executor, args.namespace, remaps=remaps) if args.single_process
            else ProcessHost(run_dir, args.namespace, remaps=remaps))
    common = {"clock_mode": args.clock}
    t_start = time.monotonic()
    error = None
    interrupted = False
    steps_done = 0
    try:
        host.start("recorder_node", {"bag": str(bag_dir), "storage": args.storage,
                                     "metadata": json.dumps(meta, default=str)})
        host.start("sim_node", common | {"vehicle": args.vehicle, "dynamics": args.dynamics,
                                         "dr_level": args.dr_level, "steps": args.steps,
                                         "lockstep_timeout": args.timeout, "dtype": args.dtype,
                                         "min_subscribers": 2, "run_id": run_id})
        # ball catching ('ball-<T>'): the ball node serves the goals and publishes the ball
        host.start(reference_node(args.task), common)
        lockstep = args.clock == "lockstep"
        orch.wait_graph(host, {f"{ns}/odom": (1, 1), f"{ns}/episode": (1, 2),
                               f"{ns}/reference": (1, 1)}
                        | ({clock_topic: (1, 2)} if lockstep else {}),
                        args.startup_timeout, "simulator, trajectory and recorder")
        for client in (orch.set_params, orch.reset):
            if not client.wait_for_service(timeout_sec=args.startup_timeout):
                raise BenchmarkError(f"service {client.srv_name} not available")
        total = len(specs) * args.episodes
        done = 0
        for spec in specs:
            host.start(spec.node, common | spec.params() | {"vehicle": args.vehicle,
                                                           "dtype": args.dtype,
                                                           "min_command_subscribers": 2})
            orch.wait_ready(host, f"{ns}/{spec.node}", args.startup_timeout)
            orch.wait_graph(host, {f"{ns}/cmd_wrench": (1, 2), f"{ns}/odom": (1, 2),
                                   f"{ns}/reference": (1, 2)},
                            args.startup_timeout, f"controller {spec.label} ({spec.node})")
            for index in range(args.first_episode, args.first_episode + args.episodes):
                params = {"task": args.task, "seed": args.seed, "episode_index": index,
                          "label": spec.label}
                t0 = time.monotonic()
                end = orch.run_episode(host, params, timeout=episode_deadline(args))
                done += 1
                steps_done += end["steps_done"]
                if end["status"] == "aborted":
                    raise BenchmarkError(f"episode {index} of {spec.label} aborted: "
                                         f"{end['error']}")
                if not args.quiet:
                    wall = time.monotonic() - t0
                    eta = (time.monotonic() - t_start) / done * (total - done)
                    print(f"[{done}/{total}] {spec.label} episode {index}: {end['status']}, "
                          f"{end['steps_done'] / wall:.0f} control steps/s, ETA {eta:.0f} s",
                          file=sys.stderr, flush=True)
            host.stop(spec.node)
            orch.wait_node(host, spec.node, False, args.startup_timeout)
    except BenchmarkError as exc:
        error = exc
        print(f"benchmark: ERROR: {exc}", file=sys.stderr, flush=True)
    except KeyboardInterrupt:
        interrupted = True
        error = BenchmarkError("interrupted (SIGINT / SIGTERM) after "
                               f"{steps_done} control steps")
        print(f"benchmark: {error}: stopping the nodes, keeping what was recorded",
              file=sys.stderr, flush=True)
    finally:
        # a second Ctrl-C must not abandon the nodes half-stopped
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        try:
            host.stop_all()
            orch.close()
        finally:
            signal.signal(signal.SIGINT, previous)
            signal.signal(signal.SIGTERM, raise_interrupt)
    wall = time.monotonic() - t_start
    faults = [e for e in orch.events
              if e.get("kind") not in ("controller_stats", "controller_ready")]
    for e in faults[:10]:
        print(f"benchmark: event from {e.get('node')}: {e.get('kind')}: {e.get('detail')}",
              file=sys.stderr)
    if error is not None:
        print(f"benchmark: ERROR: {error}\nbenchmark: the bag keeps everything recorded before: "
              f"{bag_dir}", file=sys.stderr)
    code = report(args, run_dir, bag_dir, wall, steps_done, error)
    return 130 if interrupted else code
