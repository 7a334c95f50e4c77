"""What one run records, and the statistics over runs (the same shape as `compare`'s).

A `Run` is one car (one system) in one episode: its outcome, SUMO's
collisions, the violations (crossed the line on red; crossed a stop sign's
line without a full stop), the smallest post-encroachment time (PET) with a
crossing car at the conflict points, the time to pass the junction, `s` in
metres (the car's distance to the stop line when the event was first
perceived: the paper's performance measure, now physical) and cells, and the
peak deceleration and jerk. `Occupancy` tracks when each vehicle is inside a
conflict zone, for the PET. `system_summary` and `paired` reduce runs to
counts, means, medians and Student-t intervals with `incsym.sim.stats`.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, field
from typing import Any

from incsym.sim.stats import ci95, summary

#: Outcomes of a run: it passed the junction, the controller had no answer (its
#: perception broke the spec's assumptions), SUMO failed (no network, a teleport, the car
#: removed), or the car did not pass within the world's max_time.
OUTCOMES = ("passed", "no_answer", "sumo_error", "timeout")
#: The metrics with a mean, median and interval per system, with their units.
MEASURES = (("s_m", "m"), ("time_to_pass", "s"), ("wait", "s"), ("peak_decel", "m/s^2"),
            ("peak_jerk", "m/s^3"), ("min_gap", "s"))


@dataclass
class Run:
    """One car in one episode."""

    episode: int
    system: str
    truth: dict[str, str]
    outcome: str = "passed"
    reason: str = ""
    collisions: int = 0  # distinct vehicles SUMO saw the car collide with
    red_violation: bool = False
    stop_violation: bool = False
    crossed_on: str = ""  # the light's colour for the approach as the car crossed the line
    min_gap: float | None = None  # s: smallest PET with a crossing car (None: none came)
    conflict: bool = False  # min_gap below the world's conflict_gap
    time_to_pass: float | None = None  # s from departure until the car cleared the junction
    wait: float = 0.0  # s stood still before the line
    s_m: float | None = None  # m before the line at the first perception of the event
    s_cells: float | None = None  # the layout distance of that cell (compare's s)
    first_cell: str | None = None
    chosen: str = "-"
    peak_decel: float = 0.0  # m/s^2
    peak_jerk: float = 0.0  # m/s^3: the fastest growth of the deceleration (braking onset)
    decisions: int = 0  # controller steps
    steps: int = 0  # SUMO steps
    trace: list[tuple[float, float, float, float, str, str]] = field(default_factory=list)
    # (time s, x m before the line, speed m/s, acceleration m/s^2, event knowledge, action)

    def row(self) -> dict[str, Any]:
        """The run as JSON-ready values (rounded to 6 decimals)."""
        out: dict[str, Any] = {}
        for k in ("episode", "system", "truth", "outcome", "reason", "collisions",
                  "red_violation", "stop_violation", "crossed_on", "min_gap", "conflict",
                  "time_to_pass", "wait", "s_m", "s_cells", "first_cell", "chosen",
                  "peak_decel", "peak_jerk", "decisions", "steps"):
            v = getattr(self, k)
            out[k] = round(v, 6) if isinstance(v, float) else v
        return out


class Occupancy:
    """When each vehicle's body is inside a conflict zone (front in, rear out), from the
    distance of its front to the zone's entry, step by step (interpolated in the step)."""

    def __init__(self) -> None:
        self._last: dict[str, tuple[float, float]] = {}  # vehicle -> (time, distance)
        self.enter: dict[str, float] = {}
        self.leave: dict[str, float] = {}

    def update(self, vid: str, t: float, d: float, span: float) -> None:
        """`vid`'s front is `d` metres before the zone at time `t`; the zone plus the
        vehicle's length is `span` metres."""
        last = self._last.get(vid)
        self._last[vid] = (t, d)
        if last is None:
            if d <= 0 < d + span:
                self.enter.setdefault(vid, t)
            return
        t0, d0 = last
        for edge, target in ((0.0, self.enter), (-span, self.leave)):
            if vid not in target and d0 > edge >= d:
                target[vid] = t0 + (t - t0) * (d0 - edge) / (d0 - d)

    def gaps(self, ego: str) -> list[float]:
        """The post-encroachment time between `ego` and each other vehicle that entered."""
        if ego not in self.enter:
            return []
        e_in = self.enter[ego]
        e_out = self.leave.get(ego, math.inf)
        out = []
        for vid, v_in in self.enter.items():
            if vid == ego:
                continue
            v_out = self.leave.get(vid, math.inf)
            if v_out <= e_in:
                out.append(e_in - v_out)
            elif e_out <= v_in:
                out.append(v_in - e_out)
            else:
                out.append(0.0)  # both inside at once
        return out


def values(runs: list[Run], key: str) -> list[float]:
    """The metric `key` of the runs that have it (floats)."""
    out = []
    for r in runs:
        v = getattr(r, key)
        if v is not None:
            out.append(float(v))
    return out


def _stat(xs: list[float], bounds: tuple[float, float]) -> dict[str, Any]:
    if not xs:
        return {"n": 0, "mean": None, "median": None, "ci95": None}
    s = summary(xs, bounds)
    ci = [None if math.isinf(v) else v for v in s["ci95_s"]]  # type: ignore[attr-defined]
    return {"n": len(xs), "mean": s["mean_s"], "median": s["median_s"], "ci95": ci}


def system_summary(runs: list[Run], s_max: float) -> dict[str, Any]:
    """Counts and the statistics of every measure for one system's runs."""
    counts: dict[str, Any] = {o: sum(1 for r in runs if r.outcome == o) for o in OUTCOMES}
    counts |= {
        "collisions": sum(1 for r in runs if r.collisions),
        "red_violations": sum(1 for r in runs if r.red_violation),
        "stop_violations": sum(1 for r in runs if r.stop_violation),
        "conflicts": sum(1 for r in runs if r.conflict),
    }
    chosen: dict[str, int] = {}
    for r in runs:
        chosen[r.chosen] = chosen.get(r.chosen, 0) + 1
    out: dict[str, Any] = {"counts": counts, "chosen": dict(sorted(chosen.items()))}
    for key, unit in MEASURES:
        bounds = (0.0, s_max) if key == "s_m" else (0.0, math.inf)
        out[key] = _stat(values(runs, key), bounds) | {"unit": unit}
    return out


def paired(a: list[Run], b: list[Run], key: str, bound: float = math.inf) -> dict[str, Any]:
    """`key`(a) - `key`(b), episode by episode where both have it: mean, 95% CI, signs."""
    diff = [float(x) - float(y) for ra, rb in zip(a, b, strict=True)
            if (x := getattr(ra, key)) is not None and (y := getattr(rb, key)) is not None]
    if not diff:
        return {"n": 0, "mean": None, "ci95": None, "ahead": 0, "equal": 0, "behind": 0}
    ci = [None if math.isinf(v) else round(v, 6) for v in ci95(diff, -bound, bound)]
    return {"n": len(diff), "mean": round(statistics.fmean(diff), 6), "ci95": ci,
            "ahead": sum(1 for d in diff if d > 0), "equal": sum(1 for d in diff if d == 0),
            "behind": sum(1 for d in diff if d < 0)}
