"""Statistics of s: the Student-t quantile, intervals within s's range, small samples."""

from __future__ import annotations

import math
import random
import statistics

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from incsym.sim.stats import (
    SMALL_N,
    ci95,
    no_spread,
    small_sample_warning,
    spread_note,
    summary,
    t_cdf,
    t_quantile,
)

# t(0.975, df), as printed in every t table (e.g. 12.706 for df = 1)
TABLE = {1: 12.706204736, 2: 4.302652730, 3: 3.182446305, 5: 2.570581836, 10: 2.228138852,
         29: 2.045229642, 99: 1.984216952}


@pytest.mark.parametrize(("df", "q"), sorted(TABLE.items()))
def test_t_quantile_matches_the_tables(df: int, q: float) -> None:
    assert t_quantile(0.975, df) == pytest.approx(q, abs=1e-9)
    assert t_cdf(t_quantile(0.975, df), df) == pytest.approx(0.975, abs=1e-12)


def test_t_quantile_matches_scipy_and_tends_to_the_normal() -> None:
    stats = pytest.importorskip("scipy.stats")
    for df in (1, 2, 4, 7, 30, 100, 1000):
        for p in (0.5, 0.9, 0.975, 0.995):
            assert t_quantile(p, df) == pytest.approx(float(stats.t.ppf(p, df)), abs=1e-9)
    assert t_quantile(0.975, 10**6) == pytest.approx(1.959964, abs=1e-5)


def test_small_samples_use_the_t_interval_and_stay_within_the_range() -> None:
    # mean 2, sd 1, n 3: 2 ± 4.3027 / sqrt(3) = [-0.484, 4.484], clipped to [0, 4]
    assert ci95([1.0, 2.0, 3.0]) == pytest.approx((2 - 4.302652730 / math.sqrt(3),
                                                   2 + 4.302652730 / math.sqrt(3)))
    assert ci95([1.0, 2.0, 3.0], 0.0, 4.0) == (0.0, 4.0)
    # the example: --trials 3 gave a baseline interval [-0.13, 2.13]
    lo, hi = ci95([0.0, 1.0, 2.0], 0.0, 4.0)
    assert lo == 0.0 and hi == pytest.approx(1 + 4.302652730 / math.sqrt(3))


def test_no_spread_to_estimate_gives_the_whole_range() -> None:
    # one value, or fewer than 30 equal ones: no spread to estimate, so the whole range
    assert ci95([3.0], 0.0, 4.0) == (0.0, 4.0)
    assert ci95([3.0]) == (-math.inf, math.inf)
    assert ci95([3.0, 3.0], -4.0, 4.0) == (-4.0, 4.0)
    assert ci95([2.0] * (SMALL_N - 1), 0.0, 4.0) == (0.0, 4.0)
    assert no_spread([2.0] * (SMALL_N - 1)) and no_spread([]) and no_spread([1.0])
    # from 30 equal values on, the sample's (zero) spread is taken at its word
    assert ci95([2.0] * SMALL_N, 0.0, 4.0) == (2.0, 2.0)
    assert not no_spread([2.0] * SMALL_N) and not no_spread([2.0, 3.0])
    assert spread_note([3.0, 3.0]) == " (no spread in 2 trials: the whole range)"
    assert spread_note([3.0]) == " (no spread in 1 trial: the whole range)"
    assert spread_note([2.0, 3.0]) == "" and spread_note([2.0] * SMALL_N) == ""


def test_the_t_interval_covers_the_mean_95_percent_of_the_time_at_n_3() -> None:
    # a z interval (1.96) covers only about 80% here; the t interval 95%
    rng = random.Random(7)
    runs, hits = 4000, 0
    for _ in range(runs):
        xs = [rng.gauss(2.0, 1.0) for _ in range(3)]
        lo, hi = ci95(xs)
        hits += lo <= 2.0 <= hi
    assert 0.94 <= hits / runs <= 0.96


@settings(deadline=None)  # the machine is shared: no per-example time limit
@given(st.lists(st.sampled_from([0.0, 0.5, 1.0, 2.0, 3.0, 4.0]), min_size=1, max_size=60))
def test_intervals_lie_in_the_range_of_s_and_hold_the_mean(xs: list[float]) -> None:
    lo, hi = ci95(xs, 0.0, 4.0)
    assert 0.0 <= lo <= statistics.fmean(xs) <= hi <= 4.0
    out = summary(xs, (0.0, 4.0))
    assert out["ci95_s"] == [round(lo, 6), round(hi, 6)]
    assert out["mean_s"] == round(statistics.fmean(xs), 6)
    assert out["median_s"] == round(statistics.median(xs), 6)


def test_a_warning_below_30_trials() -> None:
    assert SMALL_N == 30
    assert small_sample_warning(30) is None and small_sample_warning(100) is None
    assert small_sample_warning(29) == (
        "only 29 trials (fewer than 30): the 95% intervals assume a roughly normal mean and "
        "are approximate; use --trials 30 or more")
    assert small_sample_warning(1) is not None and "only 1 trial " in small_sample_warning(1)
