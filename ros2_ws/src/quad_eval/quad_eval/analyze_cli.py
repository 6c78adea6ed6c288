"""`ros2 run quad_eval analyze BAG [BAG ...]`: metrics, tables and figures from run bags alone.

Writes, in --out (default: <first bag>/../analysis): metrics.csv (one row per episode),
summary.md (mean ± std, median and IQR of reward, position and yaw RMSE per controller; side
by side when given several bags) and figures/ (error over time, median + IQR bands per
controller; 3-D path of the first episode of each bag), and prints the table. A bag that is
missing, truncated or corrupt fails with a message naming it (exit code 1); a bag whose
recorder was killed is analysed from the messages written before (with a warning), but an
episode the bag shows to have run and lost (odometry missing, an episode id missing between
recorded ones, an end event missing before a later episode) fails it too, one line each.

--animate also writes figures/flight_<task>_episode<N>.mp4 (GIF without ffmpeg), linked in
summary.md: episode N (--episode; default the first) of every controller (--controllers) of
every bag, side by side, played in real time (quad_eval.animation).

    ros2 run quad_eval analyze runs/A/bag --animate --episode 3 --controllers GC-Opt-Liss-FF
    ros2 run quad_eval analyze runs/GC/bag runs/RL/bag --animate --episode 0
"""

import argparse
import sys
from pathlib import Path

from quad_eval import animation as anim
from quad_eval.bag import BagError
from quad_eval.bag_metrics import DEFAULT_NAMESPACE, analyze_bag, bag_labels
from quad_eval.bag_report import lost_episodes, without_lost, write_report
from quad_eval.objective import ObjectiveConfig


def build_parser():
    p = argparse.ArgumentParser(
        prog="ros2 run quad_eval analyze",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("bags", nargs="+", help="rosbag2 bag directories")
    p.add_argument("--out", default=None, help="output folder")
    p.add_argument("--namespace", default=DEFAULT_NAMESPACE)
    p.add_argument("--kernel", default="squared", choices=("squared", "linear"))
    p.add_argument("--delta-p", type=float, default=0.1)
    p.add_argument(
        "--label",
        action="append",
        default=None,
        help="name of a bag in the tables (once per bag, in order; default: the run "
        "name, runs/<name>/bag -> <name>, lengthened until unique)",
    )
    a = p.add_argument_group("flight animation")
    a.add_argument(
        "--animate",
        action="store_true",
        help="also write an animation of one episode (figures/, linked in summary.md)",
    )
    a.add_argument(
        "--episode",
        type=int,
        default=None,
        help="episode index to animate (default: the first of the first bag)",
    )
    a.add_argument(
        "--controllers",
        default=None,
        help="comma list of the controller labels to animate (default: all)",
    )
    a.add_argument(
        "--fps",
        type=float,
        default=anim.FPS,
        help="frames per second, played in real time (default %(default)g)",
    )
    a.add_argument(
        "--size",
        default="x".join(map(str, anim.SIZE)),
        help="frame size WIDTHxHEIGHT in pixels (default %(default)s)",
    )
    a.add_argument(
        "--animation-format",
        default="auto",
        choices=anim.FORMATS,
        help="auto: MP4 with imageio-ffmpeg's ffmpeg, else GIF",
    )
    return p


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"--size: expected WIDTHxHEIGHT in pixels, got '{text}'") from None
    if not (64 <= w <= 3840 and 64 <= h <= 2160):
        raise ValueError(f"--size: {w}x{h} outside 64x64..3840x2160")
    return w, h


def animation_request(args, labels) -> anim.AnimationRequest:
    """The flights of --episode of --controllers of every bag (ValueError, BagError: one
    line naming what the bags hold)."""
    controllers = (
        [c.strip() for c in args.controllers.split(",") if c.strip()] if args.controllers else None
    )
    several = len(args.bags) > 1
    flights, episode = [], args.episode
    for bag, label in zip(args.bags, labels, strict=True):
        got = anim.load_flights(
            bag,
            args.namespace,
            episode,
            controllers,
            label if several else None,
            require_all=not several,
        )
        episode = got[0].index
        flights += got
    if controllers:
        drawn = {f.label.split(": ", 1)[-1] if several else f.label for f in flights}
        missing = [c for c in controllers if c not in drawn]
        if missing:
            raise ValueError(f"--controllers: no bag holds {', '.join(missing)}")
    return anim.AnimationRequest(
        flights, args.fps, parse_size(args.size), anim.output_format(args.animation_format)
    )


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        objective = ObjectiveConfig(delta_p=args.delta_p, kernel=args.kernel)
        labels = bag_labels(args.bags, args.label)
    except ValueError as exc:
        print(f"analyze: ERROR: {exc}", file=sys.stderr)
        return 2
    if not args.animate and (args.episode is not None or args.controllers):
        print(
            "analyze: ERROR: --episode and --controllers choose what --animate draws: add "
            "--animate",
            file=sys.stderr,
        )
        return 2
    request = None
    if args.animate:
        try:
            request = animation_request(args, labels)
        except BagError as exc:
            print(f"analyze: ERROR: {exc}", file=sys.stderr)
            return 1
        except ValueError as exc:
            print(f"analyze: ERROR: {exc}", file=sys.stderr)
            return 2
    out = Path(args.out) if args.out else Path(args.bags[0]).resolve().parent / "analysis"
    if out.exists() and not out.is_dir():
        print(f"analyze: ERROR: --out '{out}' exists and is not a folder", file=sys.stderr)
        return 2
    results = []
    for bag, label in zip(args.bags, labels, strict=True):
        try:
            res = analyze_bag(bag, args.namespace, objective)
        except BagError as exc:
            print(f"analyze: ERROR: {exc}", file=sys.stderr)
            return 1
        res.label = label
        results.append(res)
    lost = {id(res): lost_episodes(res) for res in results}
    for res in results:
        for w in without_lost(res.warnings, lost[id(res)]):
            print(f"analyze: warning: {w}", file=sys.stderr)
    try:
        table = write_report(
            results, out, title="Analysis of " + ", ".join(args.bags), animation=request
        )
    except OSError as exc:
        print(
            f"analyze: ERROR: cannot write the report to '{out}': {exc.strerror or exc}",
            file=sys.stderr,
        )
        return 2
    print(table)
    print(f"\nwritten: {out}/metrics.csv, {out}/summary.md, {out}/figures/")
    if request is not None and (out / "figures" / request.file_name()).is_file():
        print(f"animation: {out}/figures/{request.file_name()}")
    errors = [e for res in results for e in res.errors + lost[id(res)]]
    for e in errors:
        print(f"analyze: ERROR: {e}", file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    raise SystemExit(main())
