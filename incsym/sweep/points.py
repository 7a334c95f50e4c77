"""One grid point of a sweep: its values and either its statistics or why it is invalid.

`PointResult` is a compare point (`incsym.sweep.run`); `incsym.sweep.drive.DrivePoint`
extends it for a drive sweep.
"""

from __future__ import annotations

import statistics
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from incsym.scenario.loader import Scenario
from incsym.sweep.params import Value
from incsym.sweep.work import SYSTEMS


@dataclass
class PointResult:
    """One grid point: its values and either its statistics or why it is invalid."""

    index: int
    values: dict[str, Value]
    scenario: Scenario | None = None
    derived: dict[str, Value] = field(default_factory=dict)  # the --complement values
    _stats: dict[str, Any] | None = field(default=None, repr=False, compare=False)
    reason: str = ""  # invalid: why
    s: dict[str, list[float]] = field(default_factory=dict)
    chosen: dict[str, list[str]] = field(default_factory=dict)
    waited: dict[str, list[int]] = field(default_factory=dict)  # steps waited at the line

    @property
    def ok(self) -> bool:
        return not self.reason

    def stats(self) -> dict[str, Any]:
        """Per system mean, median, 95% CI and action counts; the paired difference
        (computed once: exact standard deviations of 10^5 values take a while)."""
        if self._stats is None:
            self._stats = self._compute_stats()
        return self._stats

    def _compute_stats(self) -> dict[str, Any]:
        from incsym.sim.compare import s_range
        from incsym.sim.stats import ci95
        from incsym.sim.waits import shows_waits, wait_range, wait_summary

        assert self.scenario is not None and self.ok
        bounds = s_range(self.scenario)
        out: dict[str, Any] = {}
        names = list(self.scenario.spec.actions.names)
        for v in SYSTEMS:
            xs = self.s[v]
            lo, hi = ci95(xs, *bounds)
            counts = Counter(self.chosen[v])
            order = [a for a in names if counts.get(a)] + sorted(a for a in counts
                                                                 if a not in names)
            out[v] = {"mean_s": _r(statistics.fmean(xs)), "median_s": _r(statistics.median(xs)),
                      "ci95_s": [_r(lo), _r(hi)], "actions": {a: counts[a] for a in order}}
            if shows_waits(self.scenario) and self.waited.get(v):  # a world that changes
                out[v].update(wait_summary(self.waited[v], wait_range(self.scenario)))
        diff = [a - b for a, b in zip(self.s["incremental"], self.s["baseline"], strict=True)]
        lo, hi = ci95(diff, -bounds[1], bounds[1])
        out["paired_difference"] = {"mean": _r(statistics.fmean(diff)), "ci95": [_r(lo), _r(hi)]}
        out["s_range"] = list(bounds)
        return out


def _r(x: float) -> float:
    return round(x, 6)
