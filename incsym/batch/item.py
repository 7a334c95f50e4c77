"""One batch item's job: load, translate, synthesize, verify (and compare), judge.

`run_item` never raises for a fault of the item: a spec that cannot be
loaded, an unrealizable spec that should be realizable, a controller that
fails verification or a comparison that misses its `expect:` thresholds all
become failed `Case`s with the reason in words (the minimal core, the
counterexample, the threshold and the measured value).
"""

from __future__ import annotations

import statistics
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from incsym.batch.discover import Item
from incsym.errors import IncsymError


@dataclass
class Case:
    """One testcase: an item's variant (or its comparison) and its verdict."""

    name: str  # incremental | baseline | compare
    ok: bool
    expected: str
    got: str
    seconds: float = 0.0
    reason: str = ""  # one line, why it failed
    detail: str = ""  # more lines (core, counterexample table), for JUnit and -v
    kind: str = "failure"  # failure | error (bad input, timeout, crash, internal error)

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "ok": self.ok, "expected": self.expected, "got": self.got,
                "seconds": round(self.seconds, 3), "reason": self.reason or None,
                "detail": self.detail or None, "kind": None if self.ok else self.kind}


@dataclass
class ItemResult:
    """What the batch found for one item."""

    item: Item
    cases: list[Case]
    seconds: float = 0.0
    stats: dict[str, Any] = field(default_factory=dict)  # scenarios: the measured numbers

    @property
    def ok(self) -> bool:
        return all(c.ok for c in self.cases)


#: `Case.got` of an item that cannot be used: a file that does not load (a YAML error, an
#: unknown key, a scenario naming a missing spec), an error of exit code 2 in the CLI. It is
#: a JUnit `<error>`, and `incsym batch` exits 2, so CI tells it from a negative verdict.
BAD_INPUT = "bad input"


def _refused(exc: IncsymError) -> tuple[str, str]:
    """(got, kind) of a testcase stopped by `exc`: bad input is an error, not a verdict."""
    if exc.exit_code == 2:
        return BAD_INPUT, "error"
    return "error", "failure" if exc.exit_code == 1 else "error"


def failed_item(item: Item, got: str, reason: str, kind: str, seconds: float) -> ItemResult:
    """Every testcase of `item` failed for one reason (a load error, a timeout, a crash)."""
    expected = "to run"
    return ItemResult(item, [Case(n, False, expected, got, seconds, reason, "", kind)
                             for n in item.testcases], seconds)


def run_item(item: Item, cache: bool = True) -> ItemResult:
    """Run `item` and judge it (see the module).

    With `cache`, controllers come from the controller cache when it holds
    them (and are verified again), and new ones are stored there.
    """
    t0 = time.perf_counter()
    try:
        if item.kind == "spec":
            cases = [_spec_case(item, v, cache) for v in SPEC_VARIANTS]
            return ItemResult(item, cases, time.perf_counter() - t0)
        return _scenario(item, t0, cache)
    except IncsymError as exc:
        got, kind = _refused(exc)
        return failed_item(item, got, str(exc), kind, time.perf_counter() - t0)


def _expectation(item: Item, spec: Any) -> tuple[str, str]:
    """(realizable | unrealizable, where that expectation comes from)."""
    if spec is not None and spec.expect is not None:
        return spec.expect, f"expect: at {item.shown}:{spec.expect_line}"
    if "unrealizable" in item.path.parts:
        return "unrealizable", "the spec is under a folder named unrealizable"
    return "realizable", "the default for a spec"


SPEC_VARIANTS = ("incremental", "baseline")


def _spec_case(item: Item, variant: Any, cache: bool) -> Case:
    """One variant of a spec item: `assess` (verification on, nothing saved), judged."""
    from incsym.assess import assess

    t0 = time.perf_counter()
    try:
        rep = assess(item.path, variant, verify=True, cache=cache)
    except IncsymError as exc:
        if exc.exit_code not in (1, 2):
            raise
        got, kind = _refused(exc)
        return Case(variant, False, _expectation(item, None)[0], got,
                    time.perf_counter() - t0, str(exc), kind=kind)
    seconds = time.perf_counter() - t0
    gr1 = rep.gr1
    expected, source = _expectation(item, gr1.spec)
    got = rep.verdict
    if got == expected:
        return Case(variant, True, expected, got, seconds)
    reason, detail = f"expected {expected} ({source}), got {got}", ""
    if got == "unrealizable":
        from incsym.explain.core import minimal_core

        core, _ = minimal_core(gr1)
        reason += ": no controller meets the guarantees; minimal core: " + "; ".join(
            (f"{g.loc.file}:{g.loc.line} {g.label}" if g.loc else g.label) for g in core)
        detail = "minimal unrealizable core:\n" + "\n".join(f"  {g}" for g in core)
    elif got == "uncertified":
        head, _, table = rep.certificate_message.partition("\n")
        reason += f": the environment's counter-strategy fails its independent check: {head}"
        detail = table
    elif got == "vacuous":
        assert rep.blocking is not None
        reason += f": realizable only vacuously: {rep.blocking.message}"
        detail = f"hint: {rep.blocking.hint}" if rep.blocking.hint else ""
    elif got == "unverified":
        head, _, table = rep.verify_message.partition("\n")
        reason += f": the controller fails verification: {head}"
        detail = f"counterexample  {head}\n{table}"
    else:
        reason += ": a controller exists"
    return Case(variant, False, expected, got, seconds, reason, detail.rstrip("\n"))


def _scenario(item: Item, t0: float, cache: bool) -> ItemResult:
    from incsym.assess import assess
    from incsym.scenario import load_scenario
    from incsym.sim.compare import SYSTEMS, paired_differences, s_range
    from incsym.sim.simulate import Simulator, draw_worlds, run_trials
    from incsym.sim.stats import ci95
    from incsym.translate.gr1 import translate
    from incsym.verify.check import format_counterexample

    sc = load_scenario(item.path)
    cases: dict[str, Case] = {}
    ctrls: dict[str, Any] = {}
    for v in SYSTEMS:
        t1 = time.perf_counter()
        try:
            out = assess(translate(sc.spec, v), file=sc.spec.file, verify=True,
                         certify=False, cache=cache)
            ctrl = out.require_controller()
        except IncsymError as exc:
            if exc.exit_code not in (1, 2):
                raise
            got, kind = _refused(exc)
            cases[v] = Case(v, False, "realizable", got, time.perf_counter() - t1,
                            str(exc), kind=kind)
            continue
        rep = out.verify_report
        if rep.ok:
            ctrls[v] = ctrl
            cases[v] = Case(v, True, "realizable", "realizable", time.perf_counter() - t1)
        else:
            assert rep.counterexample is not None
            ce = rep.counterexample
            cases[v] = Case(v, False, "realizable", "unverified", time.perf_counter() - t1,
                            f"the controller fails verification: {ce.message}",
                            format_counterexample(ctrl, ce).rstrip("\n"))
    stats: dict[str, Any] = {}
    want = ", ".join(e.describe() for e in sc.expect) or "to run"
    t1 = time.perf_counter()
    if len(ctrls) < len(SYSTEMS):
        cases["compare"] = Case("compare", False, want, "not run", 0.0,
                                "not run: " + "; ".join(f"{v}: {cases[v].reason}"
                                                        for v in SYSTEMS if not cases[v].ok))
    else:
        from incsym.sim.compare import EventResult

        worlds = draw_worlds(sc)
        sims = {v: Simulator(sc, ctrls[v]) for v in SYSTEMS}
        trials = run_trials(sims, worlds, jobs=1)  # one process per item already
        e = EventResult(sc, worlds, dict(trials))  # type: ignore[arg-type]
        bounds = s_range(sc)
        for v in SYSTEMS:
            xs = [float(t.s) for t in e.trials[v] if t.s is not None]
            lo, hi = ci95(xs, *bounds)
            stats[v] = {"mean_s": round(statistics.fmean(xs), 6), "ci95_s": [round(lo, 6),
                                                                              round(hi, 6)],
                        "counts": dict(sorted(Counter(t.chosen for t in e.trials[v]).items()))}
            if sc.dynamics or any(x.kind.endswith("_wait") for x in sc.expect):
                from incsym.sim.waits import wait_range, wait_summary

                stats[v].update(wait_summary(e.trials[v], wait_range(sc)))
        diff = paired_differences(e)
        lo, hi = ci95(diff, -bounds[1], bounds[1])
        stats["paired_difference"] = {"mean": round(statistics.fmean(diff), 6),
                                      "ci95": [round(lo, 6), round(hi, 6)]}
        stats["trials"], stats["seed"] = sc.trials, sc.seed
        missed = []
        for x in sc.expect:
            value, shown = _measured(x, stats)
            if not x.holds(value):
                missed.append(f"{x.key()} at {x.loc.file}:{x.loc.line}: expected "
                              f"{x.describe()}, got {shown}")
        got = (f"incremental mean s {stats['incremental']['mean_s']:.2f}, baseline "
               f"{stats['baseline']['mean_s']:.2f}")
        reason = ""
        if missed:
            reason = "; ".join(missed) + f" ({sc.trials} trials, seed {sc.seed})"
        cases["compare"] = Case("compare", not missed, want, got, time.perf_counter() - t1,
                                reason)
    return ItemResult(item, [cases[n] for n in item.testcases], time.perf_counter() - t0, stats)


def _measured(x: Any, stats: dict[str, Any]) -> tuple[float, str]:
    """The value an expectation is about, and how to show it."""
    if x.kind == "min_paired_difference":
        d = stats["paired_difference"]
        return d["mean"], (f"{d['mean']:.4g} (95% CI [{d['ci95'][0]:.4g}, "
                           f"{d['ci95'][1]:.4g}])")
    sysd = stats[x.system]
    if x.kind in ("min_mean_wait", "max_mean_wait"):
        return sysd["mean_wait"], (f"{sysd['mean_wait']:.4g} (95% CI "
                                   f"[{sysd['ci95_wait'][0]:.4g}, {sysd['ci95_wait'][1]:.4g}])")
    if x.kind in ("min_mean_s", "max_mean_s"):
        return sysd["mean_s"], (f"{sysd['mean_s']:.4g} (95% CI [{sysd['ci95_s'][0]:.4g}, "
                                f"{sysd['ci95_s'][1]:.4g}])")
    n = sysd["counts"].get(x.action, 0)
    return float(n), f"{n}"
