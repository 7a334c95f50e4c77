"""Summary statistics: mean, median and a 95% confidence interval of the mean."""

from __future__ import annotations

import math
import statistics

Z95 = 1.959963984540054


def ci95(xs: list[float]) -> tuple[float, float]:
    """Normal-approximation 95% interval of the mean (t would differ by <1% at n=100)."""
    n = len(xs)
    m = statistics.fmean(xs)
    if n < 2:
        return (m, m)
    half = Z95 * statistics.stdev(xs) / math.sqrt(n)
    return (m - half, m + half)


def summary(xs: list[float]) -> dict[str, object]:
    lo, hi = ci95(xs)
    return {
        "mean_s": _r(statistics.fmean(xs)),
        "median_s": _r(statistics.median(xs)),
        "ci95_s": [_r(lo), _r(hi)],
    }


def _r(x: float) -> float:
    """Round for stable, readable output."""
    return round(x, 6)
