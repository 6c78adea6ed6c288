"""One benchmark run, in order: its isolation (a ROS domain of its own, discovery on this
machine only, /clock inside the namespace, a run id every episode event carries, the run
metadata), the recorder, simulator and reference nodes, then each controller node in turn and
its episodes, and at the end (error and Ctrl-C / SIGTERM included) the recorder drained (its
bag holds the last message of every episode that ended, or --drain-timeout passed) and closed,
every node stopped and the report written from the bag (quad_eval.benchmark.report), which
fails the run for every episode that ran but the bag lacks.

Only the run's controller may publish `cmd_wrench`: another publisher, or a lockstep episode
with stale commands (answers to another state than the one awaited), fails the run.

The ROS graph is reached through quad_eval.ros.orchestrator and the nodes are hosted by
quad_eval.ros.hosting, both imported when a run starts."""

import json
import os
import signal
import sys
import time
from pathlib import Path

from quad_eval.benchmark import BenchmarkError, raise_interrupt
from quad_eval.benchmark.specs import reference_node
from quad_eval.run_isolation import DISCOVERY_RANGE_ENV, DomainLease, node_environment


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


def recorder_lag(progress: dict, ends: dict) -> str | None:
    """What the recorder's bag still lacks of the episodes that ended, from its ~/status
    answer (`last_end_id`, `odom_ns`); ends: episode id -> end event. None: the bag holds the
    last episode's end event and its last state (odometry stamped end_ns)."""
    if not ends:
        return None
    last = max(ends)
    end = ends[last]
    name = f"episode {end['index']} of {end['label']}"
    if progress["last_end_id"] < last:
        return f"the end event of {name} (episode id {last})"
    if progress["odom_ns"] < end["end_ns"]:
        return f"the last odometry of {name} (stamp {end['end_ns']} ns)"
    return None


def stale_commands(end: dict, lockstep: bool) -> str | None:
    """Why a lockstep episode's commands were not the controller's alone (commands stamped for
    another state than the one awaited: a second publisher answers the simulator), or None."""
    stale = (end.get("faults") or {}).get("stale", 0)
    if lockstep and stale:
        return (
            f"{stale} stale commands (stamped for another state than the one the simulator awaited)"
        )
    return None


def abort_reason(end: dict, reference_ns: int, reference: str, controller: str) -> str:
    """The abort error of a lockstep episode with the node that actually fell silent: the
    reference node when no reference for the awaited state (stamp end_ns) was ever seen
    (the controller waits for it), else the controller."""
    error = end.get("error") or ""
    guess = "(controller silent or dead?)"
    if error.startswith("no command") and reference_ns < end["end_ns"]:
        return error.replace(
            guess,
            f"({reference} silent or dead? it published no reference "
            f"for the awaited state, stamp {end['end_ns']} ns, which "
            f"{controller} waits for)",
        )
    return error.replace(guess, f"({controller} silent or dead?)")


def finish_recording(orch, host, ends: dict, timeout: float) -> str | None:
    """Drain, then close the recorder: wait (at most `timeout` s) until its bag holds the last
    message of every episode that ended (recorder_lag), then have it close the bag. Returns
    why that failed (one line), None when the bag is complete and closed."""
    deadline = time.monotonic() + timeout
    lag = "no answer from recorder_node/status"
    while True:
        progress = orch.recorder_request("status", max(0.1, min(2.0, deadline - time.monotonic())))
        if progress is not None:
            missing = recorder_lag(progress, ends)
            if missing is None:
                break
            lag = f"its bag still lacks {missing}"
        if not host.alive("recorder_node"):
            return f"the recorder exited early: {lag}"
        if time.monotonic() >= deadline:
            return (
                f"the recorder lags or is frozen: {lag} after {timeout:g} s "
                "(--drain-timeout); it is stopped now"
            )
        orch.spin(0.05)
    closed = orch.recorder_request("close", max(1.0, min(10.0, deadline - time.monotonic())))
    if closed is None or not closed.get("closed"):
        return "the recorder did not close its bag on request (recorder_node/close)"
    return None


def run_benchmark(args, specs, run_dir: Path) -> int:
    """Run the checked options (quad_eval.benchmark.cli.check_args) on a ROS domain leased for
    this run; returns the exit code."""
    try:
        lease = (
            DomainLease.acquire() if args.domain_id is None else DomainLease.fixed(args.domain_id)
        )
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
    # Discovery stays on this machine by default (forced on the isolated domain), and Fast DDS
    # listens on loopback and shared memory only (run_isolation.node_environment).
    if args.domain_id is None:
        os.environ[DISCOVERY_RANGE_ENV] = "LOCALHOST"
    os.environ["ROS_DOMAIN_ID"] = str(lease.domain_id)
    run_id = f"{run_dir.name}-{uuid.uuid4().hex[:8]}"
    ns = args.namespace.rstrip("/")
    clock_topic = f"{ns}/clock"
    remaps = (f"/clock:={clock_topic}",)
    run_dir.mkdir(parents=True, exist_ok=True)
    os.environ.update(node_environment(dict(os.environ), run_dir / "params"))
    meta = run_metadata(
        controllers=[vars(s) for s in specs],
        task=args.task,
        seed=args.seed,
        episodes={"first": args.first_episode, "count": args.episodes},
        vehicle=args.vehicle,
        dynamics=args.dynamics,
        dr_level=args.dr_level,
        steps=args.steps,
        clock_mode=args.clock,
        single_process=args.single_process,
        dtype=args.dtype,
        storage=args.storage,
        run_id=run_id,
        ros_domain_id=lease.domain_id,
        namespace=args.namespace,
        clock_topic=clock_topic,
    )
    if not args.quiet:
        print(
            f"benchmark: run {run_id} on ROS_DOMAIN_ID={lease.domain_id}"
            + (" (isolated; --domain-id to choose)" if args.domain_id is None else "")
            + f", namespace {args.namespace}, clock {clock_topic}",
            file=sys.stderr,
            flush=True,
        )

    from quad_eval.benchmark.report import report
    from quad_eval.ros.hosting import InProcessHost, ProcessHost
    from quad_eval.ros.orchestrator import Orchestrator

    # Ctrl-C and SIGTERM unwind through `finally` below, which stops every node (the recorder
    # closes the bag), and the report is still written: rclpy's own handlers would only shut
    # the context down (Orchestrator.start installs none).
    orch = Orchestrator.start(lease.domain_id, args.namespace, run_id)
    signal.signal(signal.SIGTERM, raise_interrupt)
    host = (
        InProcessHost(orch.executor, args.namespace, remaps=remaps)
        if args.single_process
        else ProcessHost(run_dir, args.namespace, remaps=remaps)
    )
    common = {"clock_mode": args.clock}
    t_start = time.monotonic()
    error = None
    interrupted = False
    steps_done = 0
    try:
        host.start(
            "recorder_node",
            {
                "bag": str(bag_dir),
                "storage": args.storage,
                "metadata": json.dumps(meta, default=str),
            },
        )
        host.start(
            "sim_node",
            common
            | {
                "vehicle": args.vehicle,
                "dynamics": args.dynamics,
                "dr_level": args.dr_level,
                "steps": args.steps,
                "lockstep_timeout": args.timeout,
                "dtype": args.dtype,
                "min_subscribers": 2,
                "run_id": run_id,
            },
        )
        # ball catching ('ball-<T>'): the ball node serves the goals and publishes the ball
        host.start(reference_node(args.task), common)
        lockstep = args.clock == "lockstep"
        # (the benchmark subscribes `episode` and `reference` itself: 2 = it + the recorder)
        orch.wait_graph(
            host,
            {f"{ns}/odom": (1, 1), f"{ns}/episode": (1, 2), f"{ns}/reference": (1, 2)}
            | ({clock_topic: (1, 2)} if lockstep else {}),
            args.startup_timeout,
            "simulator, trajectory and recorder",
        )
        for client in (orch.set_params, orch.reset):
            if not client.wait_for_service(timeout_sec=args.startup_timeout):
                raise BenchmarkError(f"service {client.srv_name} not available")
        total = len(specs) * args.episodes
        done = 0
        for spec in specs:
            host.start(
                spec.node,
                common
                | spec.params()
                | {"vehicle": args.vehicle, "dtype": args.dtype, "min_command_subscribers": 2},
            )
            orch.wait_ready(host, f"{ns}/{spec.node}", args.startup_timeout)
            orch.wait_graph(
                host,
                {f"{ns}/cmd_wrench": (1, 2), f"{ns}/odom": (1, 2), f"{ns}/reference": (1, 3)},
                args.startup_timeout,
                f"controller {spec.label} ({spec.node})",
            )
            orch.wait_sole_commander(host, spec.node, min(args.startup_timeout, 10.0))
            orch.wait_recorded(
                host, f"{ns}/cmd_wrench", args.startup_timeout, f"controller {spec.label}"
            )
            for index in range(args.first_episode, args.first_episode + args.episodes):
                params = {
                    "task": args.task,
                    "seed": args.seed,
                    "episode_index": index,
                    "label": spec.label,
                }
                t0 = time.monotonic()
                end = orch.run_episode(
                    host, params, timeout=episode_deadline(args), controller=spec.node
                )
                done += 1
                steps_done += end["steps_done"]
                if end["status"] == "aborted":
                    why = (
                        abort_reason(end, orch.reference_ns, reference_node(args.task), spec.node)
                        if lockstep
                        else end["error"]
                    )
                    raise BenchmarkError(f"episode {index} of {spec.label} aborted: {why}")
                stale = stale_commands(end, lockstep)
                if stale:
                    raise BenchmarkError(
                        f"episode {index} of {spec.label}: {stale} on {orch.cmd_topic}, "
                        f"published by {', '.join(orch.command_publishers()) or '?'}: another "
                        "process answers the simulator; the episode is not the controller's"
                    )
                if not args.quiet:
                    wall = time.monotonic() - t0
                    eta = (time.monotonic() - t_start) / done * (total - done)
                    print(
                        f"[{done}/{total}] {spec.label} episode {index}: {end['status']}, "
                        f"{end['steps_done'] / wall:.0f} control steps/s, ETA {eta:.0f} s",
                        file=sys.stderr,
                        flush=True,
                    )
            host.stop(spec.node)
            orch.wait_node(host, spec.node, False, args.startup_timeout)
    except BenchmarkError as exc:
        error = exc
        print(f"benchmark: ERROR: {exc}", file=sys.stderr, flush=True)  # (printed once)
    except KeyboardInterrupt:
        interrupted = True
        error = BenchmarkError(f"interrupted (SIGINT / SIGTERM) after {steps_done} control steps")
        print(
            f"benchmark: {error}: stopping the nodes, keeping what was recorded",
            file=sys.stderr,
            flush=True,
        )
    finally:
        # a second Ctrl-C must not abandon the nodes half-stopped
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        lag = None
        try:
            if host.alive("recorder_node"):
                lag = finish_recording(orch, host, orch.ends, args.drain_timeout)
            host.stop_all(recorder_timeout=2.0 if lag else 10.0)
            orch.close()
        finally:
            signal.signal(signal.SIGINT, previous)
            signal.signal(signal.SIGTERM, raise_interrupt)
    wall = time.monotonic() - t_start
    faults = [
        e for e in orch.events if e.get("kind") not in ("controller_stats", "controller_ready")
    ]
    for e in faults[:10]:
        print(
            f"benchmark: event from {e.get('node')}: {e.get('kind')}: {e.get('detail')}",
            file=sys.stderr,
        )
    if lag is not None:
        print(f"benchmark: ERROR: {lag}", file=sys.stderr)
        error = error or BenchmarkError(lag)
    if error is not None:
        print(f"benchmark: the bag keeps everything recorded before: {bag_dir}", file=sys.stderr)
    code = report(args, run_dir, bag_dir, wall, steps_done, error, ran=list(orch.ends.values()))
    return 130 if interrupted else code
