"""Summary statistics of s: mean, median and a Student-t 95% interval within s's range.

The interval of a mean is ``mean ± t(0.975, n-1) · sd / sqrt(n)`` (sample
standard deviation), intersected with the range the true mean can take (s is
a distance, ``0 <= s <= s_max``; a paired difference lies in
``[-s_max, s_max]``). Intersecting with the parameter's range never lowers
the coverage. With fewer than two values, or fewer than `SMALL_N` values that
are all equal, there is no spread to estimate (a sample of 2 equal values
says little about the next), and the interval is the whole range. Below
`SMALL_N` values the interval leans on the mean being roughly normal, so
callers warn (docs/semantics.md, 10.6).

References: the incomplete beta function and its continued fraction,
evaluated by the modified Lentz method: Press, Teukolsky, Vetterling,
Flannery, "Numerical Recipes", 3rd ed., Cambridge University Press 2007,
sections 6.4 (incomplete beta) and 5.2 (Lentz's method).
"""

from __future__ import annotations

import functools
import math
import statistics

#: Below this many trials the report warns that the intervals are approximate.
SMALL_N = 30
LEVEL = 0.95


def _betacf(a: float, b: float, x: float) -> float:
    """Continued fraction of the regularized incomplete beta function (modified Lentz)."""
    tiny = 1e-300
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 10_000):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-16:
            break
    return h


def _betainc(a: float, b: float, x: float) -> float:
    """The regularized incomplete beta function I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    ln = (math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
          + a * math.log(x) + b * math.log1p(-x))
    front = math.exp(ln)
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def t_cdf(t: float, df: int) -> float:
    """P(T <= t) for Student's t with `df` degrees of freedom."""
    tail = 0.5 * _betainc(df / 2.0, 0.5, df / (df + t * t))
    return 1.0 - tail if t >= 0 else tail


@functools.lru_cache(maxsize=256)
def t_quantile(p: float, df: int) -> float:
    """The `p` quantile (0.5 <= p < 1) of Student's t with `df` >= 1 degrees of freedom."""
    assert 0.5 <= p < 1.0 and df >= 1
    lo, hi = 0.0, 1.0
    while t_cdf(hi, df) < p:
        hi *= 2.0
    for _ in range(200):  # bisection to the last bit
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if t_cdf(mid, df) < p:
            lo = mid
        else:
            hi = mid
    return hi


def no_spread(xs: list[float]) -> bool:
    """True if `xs` cannot estimate a spread: fewer than 2 values, or fewer than `SMALL_N`
    that are all equal."""
    return len(xs) < 2 or (len(xs) < SMALL_N and min(xs) == max(xs))


def ci95(xs: list[float], lo: float = -math.inf, hi: float = math.inf) -> tuple[float, float]:
    """Student-t 95% interval of the mean of `xs`, intersected with [`lo`, `hi`]; the whole
    range [`lo`, `hi`] when `no_spread(xs)`."""
    if no_spread(xs):
        return (lo, hi)
    n = len(xs)
    m = statistics.fmean(xs)
    half = t_quantile(0.5 + LEVEL / 2, n - 1) * statistics.stdev(xs) / math.sqrt(n)
    return (max(lo, m - half), min(hi, m + half))


def spread_note(xs: list[float]) -> str:
    """What a report adds after an interval of `xs`: why it is the whole range, or nothing."""
    if not no_spread(xs):
        return ""
    n = len(xs)
    return f" (no spread in {n} trial{'s' if n != 1 else ''}: the whole range)"


def summary(xs: list[float], s_range: tuple[float, float]) -> dict[str, object]:
    """`mean_s`, `median_s` and `ci95_s` of `xs`, whose values lie in `s_range`."""
    lo, hi = ci95(xs, *s_range)
    return {
        "mean_s": _r(statistics.fmean(xs)),
        "median_s": _r(statistics.median(xs)),
        "ci95_s": [_r(lo), _r(hi)],
    }


def small_sample_warning(n: int) -> str | None:
    """The warning for `n` trials, or None from `SMALL_N` trials on."""
    if n >= SMALL_N:
        return None
    return (f"only {n} trial{'s' if n != 1 else ''} (fewer than {SMALL_N}): the 95% intervals "
            "assume a roughly normal mean and are approximate; use --trials 30 or more")


def _r(x: float) -> float:
    """Round for stable, readable output."""
    return round(x, 6)
