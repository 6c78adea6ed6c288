"""Order statistics of timings (pure): one percentile definition for every node and report."""

import math


def percentiles(values, qs=(50, 99)) -> dict:
    """Nearest-rank percentiles: {'p<q>': the ceil(q/100 * n)-th smallest value, 'max', 'count'};
    the values are None (count 0) when `values` is empty."""
    if not values:
        return {f"p{q}": None for q in qs} | {"max": None, "count": 0}
    x = sorted(values)
    out = {f"p{q}": x[min(len(x) - 1, max(0, math.ceil(q / 100 * len(x)) - 1))] for q in qs}
    return out | {"max": x[-1], "count": len(x)}
