"""The end of a benchmark run: everything reported is read back from the bag
(quad_eval.bag_metrics, like `analyze`): the table printed, metrics.csv (and, unless
--no-report, summary.md, figures and a short animation of the first episode of every
controller, side by side: quad_eval.bag_report, quad_eval.animation), the real-time loop
checked against --max-dropped, every episode that ran checked to be in the bag whole, and the
exit code."""

import sys
import time
from pathlib import Path

from quad_eval import animation as anim
from quad_eval.bag import BagError
from quad_eval.bag_metrics import analyze_bag, timing_summary
from quad_eval.bag_report import (
    DISK_FULL,
    format_not_scored,
    format_table,
    format_timing_table,
    lost_episodes,
    metrics_rows,
    summary_rows,
    without_lost,
    write_report,
)
from quad_eval.metrics_csv import write_metrics_csv

ANIMATION_FPS = 12.5
"""Frames per second of the summary's animation (every 4th 50 Hz control step, real time)."""
ANIMATION_SIZE = (800, 450)
"""Its frame size, pixels: small, so that it adds a few seconds to the run."""


def first_episode_animation(bag_dir: Path, namespace: str) -> anim.AnimationRequest | None:
    """The animation of the bag's first episode of every controller (None, with a warning,
    when the bag has nothing to animate)."""
    try:
        flights = anim.load_flights(bag_dir, namespace)
        return anim.AnimationRequest(
            flights, ANIMATION_FPS, ANIMATION_SIZE, anim.output_format("auto")
        )
    except (BagError, ValueError) as exc:
        print(f"benchmark: warning: no flight animation: {exc}", file=sys.stderr)
        return None


def dropped_failures(timing: list[dict], max_dropped: float) -> list[str]:
    """One line per controller whose real-time dropped commands exceed `max_dropped` (a
    fraction) of its control steps."""
    out = []
    for s in timing:
        if s["dropped_fraction"] > max_dropped:
            p99 = s["latency_p99_ms"]
            latency = "no latency samples" if p99 is None else f"latency p99 {p99:.1f} ms"
            out.append(
                f"{s['label']}: {s['dropped_commands']} of {s['control_steps']} commands "
                f"dropped in real time ({100 * s['dropped_fraction']:.1f} % > --max-dropped "
                f"{100 * max_dropped:g} %; {latency}): the controller does not keep up, the "
                "results are not those of a 50 Hz loop"
            )
    return out


def report(
    args, run_dir: Path, bag_dir: Path, wall: float, steps: int, error, ran: list | None = None
) -> int:
    """Report the run from its bag; args: namespace, no_report, max_dropped of the options;
    ran: the end events of the episodes that ran (each must be in the bag, whole).
    Returns 1 when the run failed (error), the bag has an untrustworthy episode or lacks one
    that ran, or a controller dropped more than --max-dropped of its commands in real time,
    else 0."""
    started = time.perf_counter()
    try:
        result = analyze_bag(bag_dir, args.namespace)
    except BagError as exc:
        print(f"benchmark: ERROR: {exc}", file=sys.stderr)
        return 1
    lost = lost_episodes(result, ran)
    for w in without_lost(result.warnings, lost):
        print(f"benchmark: warning: {w}", file=sys.stderr)
    timing = timing_summary(result.rows)
    if args.no_report:
        try:
            write_metrics_csv(metrics_rows([result]), run_dir / "metrics.csv")
        except OSError as exc:
            if exc.errno not in DISK_FULL:
                raise
            result.errors.append(
                f"disk full: cannot write {run_dir / 'metrics.csv'} "
                f"({exc.strerror or exc}); the bag is kept"
            )
        table = format_table(summary_rows(result.metrics))
        if timing:
            table += "\n\n" + format_timing_table(timing)
        if not_scored := format_not_scored([result]):
            table += "\n\nEpisodes without a score:\n\n" + not_scored
    else:
        table = write_report(
            [result],
            run_dir,
            title=f"Benchmark {run_dir.name}",
            animation=first_episode_animation(bag_dir, args.namespace),
        )
    print(table)
    print(
        f"\n{steps} control steps in {wall:.1f} s ({steps / max(wall, 1e-9):.0f} steps/s "
        f"including start-up); results in {run_dir}/ (bag: {bag_dir})"
    )
    print(
        f"report (scoring, tables"
        f"{'' if args.no_report else ', figures, animation'}) in "
        f"{time.perf_counter() - started:.1f} s"
    )
    failures = list(result.errors) + lost + dropped_failures(timing, args.max_dropped)
    for f in failures:
        print(f"benchmark: ERROR: {f}", file=sys.stderr)
    return 1 if error is not None or failures else 0
