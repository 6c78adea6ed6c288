"""Paired statistics over shared episodes (scipy.stats): what a table's difference means.

For two controllers flown on the same N episodes, d_i = (a_i - b_i) oriented so that d > 0
means a is better (for an RMSE, d_i = b_i - a_i). Reported: the mean difference with a
percentile-bootstrap 95 % confidence interval, the median difference, and the two-sided p of
the Wilcoxon signed-rank test (zeros dropped; exact for N <= 50 distinct non-zero
differences, else the normal approximation with tie and continuity corrections). Rates (balls
caught) get the Wilson score interval.
Within an experiment the p-values are Holm-Bonferroni adjusted (all comparisons x measures).

Verdict at level alpha: a is better when the adjusted p < alpha and the whole CI of the mean
is above 0 (worse when below 0); 'not significant' when neither; 'mixed' when the test rejects
but the CI of the mean straddles 0 or disagrees with the median's direction (e.g. a few
failures pulling the mean against the typical episode).
"""

import math
import zlib
from dataclasses import dataclass, replace

import numpy as np
import scipy.stats

ALPHA = 0.05
BOOTSTRAP = 2000
MEASURES = {"reward": True, "pos_rmse": False, "yaw_rmse": False, "catches": True}
"""Measure -> higher is better ('catches': balls caught per ball-catching evaluation)."""
TRACKING_MEASURES = ("reward", "pos_rmse", "yaw_rmse")
UNITS = {"reward": "", "pos_rmse": " m", "yaw_rmse": " rad", "catches": " balls"}
NAMES = {
    "reward": "reward",
    "pos_rmse": "position RMSE",
    "yaw_rmse": "yaw RMSE",
    "catches": "catches per evaluation",
}


def wilcoxon_signed_rank(d) -> float:
    """Two-sided p of the Wilcoxon signed-rank test of H0: d symmetric about 0
    (scipy.stats.wilcoxon: zeros dropped; exact for N <= 50 without ties, else the normal
    approximation with tie and continuity corrections); 1 when no d is non-zero."""
    d = np.asarray(d, dtype=np.float64)
    d = d[np.isfinite(d) & (d != 0)]
    if d.size == 0:
        return 1.0
    p = scipy.stats.wilcoxon(d, zero_method="wilcox", correction=True, method="auto").pvalue
    return float(p) if math.isfinite(p) else 1.0


def bootstrap_mean_ci(
    d, rng: np.random.Generator, n_boot: int = BOOTSTRAP, level: float = 0.95
) -> tuple[float, float]:
    """Percentile bootstrap CI of the mean of d (resampling the paired episodes;
    scipy.stats.bootstrap); a single value is its own interval."""
    d = np.asarray(d, dtype=np.float64)
    if d.size < 2:
        return float(d.mean()), float(d.mean())
    ci = scipy.stats.bootstrap(
        (d,),
        np.mean,
        n_resamples=n_boot,
        confidence_level=level,
        method="percentile",
        vectorized=True,
        rng=rng,
    ).confidence_interval
    return float(ci.low), float(ci.high)


def wilson(successes: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a success rate k / n (scipy.stats.binomtest); (0, 1) when
    n = 0."""
    if n == 0:
        return (0.0, 1.0)
    ci = scipy.stats.binomtest(int(successes), int(n)).proportion_ci(level, method="wilson")
    p = successes / n  # rounding alone can put a bound 1e-16 inside p at k = n
    return (max(0.0, min(p, float(ci.low))), min(1.0, max(p, float(ci.high))))


def comparison_rng(seed: int, name: str) -> np.random.Generator:
    """The bootstrap generator of one comparison: from the run seed and the comparison's name,
    so a result does not depend on which other comparisons ran before it."""
    return np.random.default_rng([int(seed), zlib.crc32(name.encode())])


@dataclass(frozen=True)
class Test:
    a: str
    b: str
    measure: str
    n: int
    mean_diff: float
    """Mean of d (d > 0: a better), in the measure's units."""
    ci: tuple
    median_diff: float
    p: float
    """Two-sided Wilcoxon p (raw)."""
    p_adj: float = float("nan")
    """Holm-adjusted p within the experiment."""

    @property
    def verdict(self) -> str:
        """'a' | 'b' | 'not significant' | 'mixed' (at ALPHA, adjusted p)."""
        p = self.p_adj if math.isfinite(self.p_adj) else self.p
        lo, hi = self.ci
        if p >= ALPHA:
            return "not significant"
        if lo > 0 and self.median_diff >= 0:
            return "a"
        if hi < 0 and self.median_diff <= 0:
            return "b"
        return "mixed"

    @property
    def winner(self) -> str | None:
        return {"a": self.a, "b": self.b}.get(self.verdict)


def paired_test(a_name: str, b_name: str, measure: str, a, b, rng: np.random.Generator) -> Test:
    """Test of measure (a key of MEASURES) between per-episode arrays a and b (same episodes).
    A pair with an undefined value (NaN: the RMSE of an episode that failed) is left out; n
    counts the pairs tested."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"paired test {a_name} vs {b_name}: {a.shape} vs {b.shape} episodes")
    d = (a - b) if MEASURES[measure] else (b - a)
    d = d[~np.isnan(d)]
    if d.size == 0:
        return Test(a_name, b_name, measure, 0, math.nan, (math.nan, math.nan), math.nan, 1.0)
    return Test(
        a_name,
        b_name,
        measure,
        int(d.size),
        float(d.mean()),
        bootstrap_mean_ci(d, rng),
        float(np.median(d)),
        wilcoxon_signed_rank(d),
    )


def holm(tests: list) -> list:
    """The tests with Holm-Bonferroni adjusted p-values (monotone step-down)."""
    m = len(tests)
    order = sorted(range(m), key=lambda i: tests[i].p)
    adj, running = [0.0] * m, 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * tests[i].p))
        adj[i] = running
    return [replace(t, p_adj=adj[i]) for i, t in enumerate(tests)]


def format_p(p: float) -> str:
    return "p < 1e-6" if p < 1e-6 else f"p = {p:.2g}"


def describe(t: Test) -> str:
    """One clause: which is better on the measure, by how much, how sure."""
    unit, name = UNITS[t.measure], NAMES[t.measure]
    v = t.verdict
    if v in ("a", "b"):
        win, lose, s = (t.a, t.b, 1.0) if v == "a" else (t.b, t.a, -1.0)
        lo, hi = sorted((s * t.ci[0], s * t.ci[1]))
        more = "higher" if MEASURES[t.measure] else "lower"
        return (
            f"{win} beats {lose} on {name}: {s * t.mean_diff:.3g}{unit} {more} on average "
            f"[95 % CI {lo:.3g}, {hi:.3g}], Holm {format_p(t.p_adj)}"
        )
    diff = f"mean advantage of {t.a} {t.mean_diff:+.3g}{unit} [{t.ci[0]:+.3g}, {t.ci[1]:+.3g}]"
    if v == "mixed":
        return (
            f"{name}: mixed ({diff}, median {t.median_diff:+.3g}{unit}, Holm {format_p(t.p_adj)})"
        )
    return f"{name}: no significant difference ({diff}, Holm {format_p(t.p_adj)})"
