"""`ros2 run quad_eval analyze BAG [BAG ...]`: metrics, tables and figures from run bags alone.

Writes, in --out (default: <first bag>/../analysis): metrics.csv (one row per episode),
summary.md (mean ± std, median and IQR of reward, position and yaw RMSE per controller; side
by side when given several bags) and figures/ (error over time, median + IQR bands per
controller; 3-D path of the first episode of each bag), and prints the table. A bag that is
missing, truncated or corrupt fails with a message naming it (exit code 1); a bag whose
recorder was killed is analysed from the messages written before (with a warning), but an
episode the bag shows to have run and lost (odometry missing, an episode id missing between
recorded ones, an end event missing before a later episode) fails it too, one line each.
"""

import argparse
import sys
from pathlib import Path

from quad_eval.bag import BagError
from quad_eval.bag_metrics import DEFAULT_NAMESPACE, analyze_bag, bag_labels
from quad_eval.bag_report import lost_episodes, without_lost, write_report
from quad_eval.objective import ObjectiveConfig


def build_parser():
    p = argparse.ArgumentParser(prog="ros2 run quad_eval analyze", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("bags", nargs="+", help="rosbag2 bag directories")
    p.add_argument("--out", default=None, help="output folder")
    p.add_argument("--namespace", default=DEFAULT_NAMESPACE)
    p.add_argument("--kernel", default="squared", choices=("squared", "linear"))
    p.add_argument("--delta-p", type=float, default=0.1)
    p.add_argument("--label", action="append", default=None,
                   help="name of a bag in the tables (once per bag, in order; default: the run "
                        "name, runs/<name>/bag -> <name>, lengthened until unique)")
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        objective = ObjectiveConfig(delta_p=args.delta_p, kernel=args.kernel)
        labels = bag_labels(args.bags, args.label)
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
        table = write_report(results, out, title="Analysis of " + ", ".join(args.bags))
    except OSError as exc:
        print(f"analyze: ERROR: cannot write the report to '{out}': {exc.strerror or exc}",
              file=sys.stderr)
        return 2
    print(table)
    print(f"\nwritten: {out}/metrics.csv, {out}/summary.md, {out}/figures/")
    errors = [e for res in results for e in res.errors + lost[id(res)]]
    for e in errors:
        print(f"analyze: ERROR: {e}", file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    raise SystemExit(main())
