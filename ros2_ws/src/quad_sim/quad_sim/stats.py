"""Order statistics of measured timings (latencies, loop periods, jitter, act times): the one
percentile definition the nodes, the benchmark and the bench scripts report.

Nearest rank: the q-th percentile of n sorted values is the ceil(q / 100 * n)-th smallest
(1-based), so every reported value is one that was measured (no interpolation), p100 is the
maximum and p99 of 100 values is the 99th smallest, not the largest.
"""

import math
from collections.abc import Iterable


def percentiles(values: Iterable[float], qs: Iterable[float] = (50, 99)) -> dict:
    """{'p<q>': nearest-rank q-th percentile for each q in qs, 'max': largest, 'count': n}.

    Empty input: every percentile and 'max' are None, 'count' is 0. Values are taken as given
    (the caller picks the unit); q must be in [0, 100] (p0 is the minimum)."""
    qs = tuple(qs)
    bad = [q for q in qs if not 0 <= q <= 100]
    if bad:
        raise ValueError(f"percentiles must be in [0, 100], got {bad}")
    x = sorted(values)
    n = len(x)
    if n == 0:
        return {f"p{q}": None for q in qs} | {"max": None, "count": 0}
    out = {f"p{q}": x[min(n - 1, max(0, math.ceil(q / 100 * n) - 1))] for q in qs}
    return out | {"max": x[-1], "count": n}
