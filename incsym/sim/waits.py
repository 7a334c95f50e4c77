"""Time waited at the line: per trial, the steps the car stood still with the event's
object at the target (docs/semantics.md, 10.8), and its summary statistics.

A world that changes (a scenario's ``dynamics:``) can keep a car waiting: a red
light, a pedestrian on the crosswalk, lowered barriers. The wait is recorded
for every trial (`TrialResult.waited`); reports and result files show it for
scenarios with dynamics only, so the outputs of static scenarios stay as they
were.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence
from typing import Any

from incsym.scenario.loader import Scenario
from incsym.sim.simulate import TrialResult, step_limit
from incsym.sim.stats import ci95


def shows_waits(sc: Scenario) -> bool:
    """Whether reports and files of `sc` carry the time waited (a world that changes)."""
    return bool(sc.dynamics)


def wait_range(sc: Scenario) -> tuple[float, float]:
    """The values a wait can take: 0 to the trial's step limit (`step_limit`)."""
    return (0.0, float(step_limit(sc)))


def wait_summary(trials: Sequence[TrialResult] | Sequence[int],
                 bounds: tuple[float, float]) -> dict[str, Any]:
    """`mean_wait`, `median_wait`, `max_wait` and `ci95_wait` (steps) of one system's
    trials (or of their waits)."""
    waits = [t if isinstance(t, int) else t.waited for t in trials]
    xs = [float(w) for w in waits]
    lo, hi = ci95(xs, *bounds)
    return {"mean_wait": round(statistics.fmean(xs), 6),
            "median_wait": round(statistics.median(xs), 6),
            "max_wait": max(waits),
            "ci95_wait": [round(lo, 6), round(hi, 6)]}


def wait_lines(sc: Scenario, systems: dict[str, list[TrialResult]]) -> list[str]:
    """The report's lines on the time waited, one per system (none for a static world)."""
    if not shows_waits(sc):
        return []
    out = []
    for v, trials in systems.items():
        w = wait_summary(trials, wait_range(sc))
        lo, hi = w["ci95_wait"]
        out.append(f"{v:<12} waited at the line: mean {w['mean_wait']:.2f} steps  median "
                   f"{w['median_wait']:g}  max {w['max_wait']}  95% CI [{lo:.2f}, {hi:.2f}]")
    return out


def wait_fields(sc: Scenario, trials: list[TrialResult], per_trial: bool = True
                ) -> dict[str, Any]:
    """results.json's fields on the time waited of one system (none for a static world);
    without `per_trial` (``compare --summary-only``), no array ``wait``."""
    if not shows_waits(sc):
        return {}
    return {**({"wait": [t.waited for t in trials]} if per_trial else {}),
            **wait_summary(trials, wait_range(sc))}
