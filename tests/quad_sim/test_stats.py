"""quad_sim.stats.percentiles: nearest rank, measured values only, empty input."""

import pytest

from quad_sim.stats import percentiles


def test_nearest_rank_of_one_to_a_hundred():
    values = list(range(100, 0, -1))  # order does not matter
    p = percentiles(values, qs=(1, 50, 99, 100))
    assert p == {"p1": 1, "p50": 50, "p99": 99, "p100": 100, "max": 100, "count": 100}


def test_default_keys_and_small_samples():
    assert percentiles([3.0]) == {"p50": 3.0, "p99": 3.0, "max": 3.0, "count": 1}
    # ceil(0.5 * 4) = 2nd smallest; ceil(0.99 * 4) = 4th
    assert percentiles([4.0, 1.0, 3.0, 2.0]) == {"p50": 2.0, "p99": 4.0, "max": 4.0, "count": 4}
    assert percentiles([1, 2, 3], qs=(0,))["p0"] == 1  # the minimum, never wraps to the max
    assert percentiles(iter([5, 7]))["count"] == 2


def test_empty_and_invalid():
    assert percentiles([]) == {"p50": None, "p99": None, "max": None, "count": 0}
    assert percentiles([], qs=(90,)) == {"p90": None, "max": None, "count": 0}
    with pytest.raises(ValueError, match="101"):
        percentiles([1.0], qs=(50, 101))


def test_equals_the_sim_node_definition():
    """The same numbers as sim_node's former private _percentiles (for 0 < q <= 100)."""
    import math

    def sim_node_percentiles(values, qs=(50, 99)):
        x = sorted(values)
        out = {f"p{q}": x[min(len(x) - 1, int(math.ceil(q / 100 * len(x))) - 1)] for q in qs}
        return out | {"max": x[-1], "count": len(x)}

    for n in (1, 2, 7, 99, 100, 101, 1000):
        values = [(i * 7919) % 1009 / 10 for i in range(n)]
        assert percentiles(values, (50, 90, 99, 99.9)) == sim_node_percentiles(
            values, (50, 90, 99, 99.9)
        )
