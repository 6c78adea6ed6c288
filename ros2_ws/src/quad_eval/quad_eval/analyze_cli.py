"""`ros2 run quad_eval analyze BAG [BAG ...]`: metrics, tables and figures from run bags alone.

Writes, in --out (default: <first bag>/../analysis): metrics.csv (one row per episode),
summary.md (mean ± std, median and IQR of reward, position and yaw RMSE per controller; side
by side when given several bags) and figures/ (error over time, median + IQR bands per
controller; 3-D path of the first episode of each bag), and prints the table. A bag that is
missing, truncated or corrupt fails with a message naming it (exit code 1); a bag whose
recorder was killed is analysed from the messages written before (with a warning).
"""

import argparse
import sys
from pathlib import Path

from quad_eval.analysis import DEFAULT_NAMESPACE, analyze_bag, write_report
from quad_eval.bag import BagError
from quad_eval.objective import ObjectiveConfig


def build_parser():
    p = argparse.ArgumentParser(prog="ros2 run quad_eval analyze", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("bags", nargs="+", help="rosbag2 bag directories")
    p.add_argument("--out", default=None, help="output folder")
    p.add_argument("--namespace", default=DEFAULT_NAMESPACE)
    p.add_argument("--kernel", default="squared", choices=("squared", "linear"))
    p.add_argument("--delta-p", type=float, default=0.1)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    objective = ObjectiveConfig(delta_p=args.delta_p, kernel=args.kernel)
    results = []
    for bag in args.bags:
        try:
            results.append(analyze_bag(bag, args.namespace, objective))
        except BagError as exc:
            print(f"analyze: ERROR: {exc}", file=sys.stderr)
            return 1
    for res in results:
        for w in res.warnings:
            print(f"analyze: warning: {w}", file=sys.stderr)
    out = Path(args.out) if args.out else Path(args.bags[0]).resolve().parent / "analysis"
    table = write_report(results, out, title="Analysis of " + ", ".join(args.bags))
    print(table)
    print(f"\nwritten: {out}/metrics.csv, {out}/summary.md, {out}/figures/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
