"""`incsym compare`: the paired baseline-versus-incremental experiment and its files.

Reproduces case study II of Kamale, Haesaert, Vasile (ICRA 2023, Sec. V-B,
Table I, Fig. 5) for any scenario.
"""

from __future__ import annotations

import csv
import io
import statistics
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from incsym import __version__
from incsym.atomic import OutputSet
from incsym.errors import Location, ScenarioError
from incsym.figures import S_MEANING, save_figure
from incsym.scenario.loader import Scenario, load_scenario
from incsym.sim.simulate import Simulator, TrialResult, World, draw_worlds, run_trials
from incsym.sim.stats import ci95, small_sample_warning, spread_note, summary
from incsym.sim.waits import shows_waits, wait_fields, wait_lines, wait_range
from incsym.synth.controller import Controller
from incsym.translate.gr1 import Variant, translate

SYSTEMS: tuple[Variant, ...] = ("baseline", "incremental")


@dataclass
class EventResult:
    """Both systems' trials on one scenario."""

    scenario: Scenario
    worlds: list[World]
    trials: dict[Variant, list[TrialResult]]
    #: a scenario with step-by-step faults: every system under every monitor policy
    #: (`trials` is the one of `policy`)
    policies: dict[tuple[Variant, str], list[TrialResult]] = field(default_factory=dict)
    policy: str = "error"

    @property
    def name(self) -> str:
        return self.scenario.name


def controller_for(sc: Scenario, variant: Variant, cache: bool = True) -> Controller:
    """Synthesize (and vacuity-check) the controller of one system, or load it
    from the controller cache (`cache`)."""
    from incsym.assess import controller_of

    return controller_of(translate(sc.spec, variant), sc.spec.file, cache)


def run_event(sc: Scenario, progress: Callable[[int], None] | None = None,
              keep_steps: bool = False, jobs: int = 1, cache: bool = True,
              on_violation: str = "error") -> EventResult:
    """Run every paired trial of `sc` (same worlds for both systems).

    The worlds are drawn once, in trial order, from the scenario's seed; the
    trials may run on up to `jobs` processes (`run_trials`) and come back in
    trial order, so the result does not depend on `jobs`. A scenario with
    step-by-step faults runs each system under every monitor policy on the
    same worlds (`EventResult.policies`); `trials` is the one of `on_violation`.
    """
    from incsym.sim.faults import POLICIES

    worlds = draw_worlds(sc)
    ctrls = {v: controller_for(sc, v, cache) for v in SYSTEMS}
    policies = tuple(p for p in POLICIES if p != "fallback" or sc.spec.fallback is not None) \
        if sc.fault_models else (on_violation,)
    if on_violation not in policies:
        policies = (*policies, on_violation)
    fbs = {v: fallback_for(sc, v, ctrls[v], cache) for v in SYSTEMS} \
        if "fallback" in policies else {}
    sims = {(v, p): Simulator(sc, ctrls[v], on_violation=p, fallback=fbs.get(v))
            for v in SYSTEMS for p in policies}
    trials = run_trials(sims, worlds, keep_steps, jobs, progress)
    out: dict[Variant, list[TrialResult]] = {v: trials[v, on_violation] for v in SYSTEMS}
    return EventResult(sc, worlds, out, dict(trials) if sc.fault_models else {}, on_violation)


def fallback_for(sc: Scenario, variant: Variant, primary: Controller,
                 cache: bool = True) -> Controller:
    """The spec's fallback controller, checked to take over from every state `primary`
    reaches; a spec without one, or whose fallback cannot take over somewhere, is refused
    (the state named)."""
    from incsym.assess.fallback import check_fallback
    from incsym.errors import SpecError

    spec = sc.spec
    if spec.fallback is None:
        raise ScenarioError(Location(sc.file, 0, "spec"), f"--on-violation fallback needs a "
                            f"fallback: block in the spec ({spec.file}); see docs/faults.md")
    fb, where = check_fallback(spec, primary, variant, cache)
    if where is not None:
        raise SpecError(Location(spec.file, spec.fallback_line, "fallback"),
                        f"the fallback cannot take over from the {variant} controller at "
                        f"{where}")
    return fb


def s_range(sc: Scenario) -> tuple[float, float]:
    """The values s can take: 0 (sensed at the target) to the farthest horizon cell's distance."""
    lay = sc.spec.layout
    return (0.0, max(lay.distance[c] for c in lay.cells_within(sc.spec.perception.horizon)))


def paired_differences(e: EventResult) -> list[float]:
    """s(incremental) - s(baseline), trial by trial (of the trials both finished)."""
    return [float(a.s) - float(b.s)
            for a, b in zip(e.trials["incremental"], e.trials["baseline"], strict=True)
            if a.s is not None and b.s is not None]


def event_warnings(e: EventResult) -> list[str]:
    """What the reader of this event's statistics should be told (a small sample)."""
    w = small_sample_warning(len(e.worlds))
    return [w] if w else []


@dataclass
class SystemRun:
    """One system's trials on the worlds of a scenario (`incsym simulate`)."""

    scenario: Scenario
    variant: Variant
    trials: list[TrialResult]


def run_system(spec_file: str | Path, scenario_file: str | Path, variant: Variant,
               trials: int | None = None, seed: int | None = None,
               keep_steps: bool = False, jobs: int = 1, cache: bool = True,
               on_violation: str = "error") -> SystemRun:
    """Simulate `variant` of the spec on the worlds of the scenario, which must name that spec.

    Trials may run on up to `jobs` processes (`run_trials`); the result does not
    depend on `jobs`.
    """
    sc = load_scenario(scenario_file, trials, seed)
    if Path(spec_file).resolve() != sc.spec_path.resolve():
        raise ScenarioError(Location(str(scenario_file), 0, "spec"),
                            f'the scenario names spec "{sc.spec_path}", not "{spec_file}"')
    ctrl = controller_for(sc, variant, cache=cache)
    fb = fallback_for(sc, variant, ctrl, cache) if on_violation == "fallback" else None
    sim = Simulator(sc, ctrl, on_violation=on_violation, fallback=fb)
    return SystemRun(sc, variant, run_trials({variant: sim}, draw_worlds(sc), keep_steps,
                                             jobs)[variant])


def system_text(run: SystemRun) -> str:
    """The report of `incsym simulate`: counts per action, mean, median and interval of s."""
    results = run.trials
    lines = [f"{run.scenario.name} ({run.variant}): {len(results)} trials, seed "
             f"{run.scenario.seed}"]
    warning = small_sample_warning(len(results))
    if warning:
        lines.append(f"warning: {warning}")
    counts = Counter(r.chosen for r in results)
    lines += [f"  {a:<16}{n:>5}" for a, n in sorted(counts.items(), key=lambda x: -x[1])]
    xs = [float(r.s) for r in results if r.s is not None]
    if xs:
        lo, hi = ci95(xs, *s_range(run.scenario))
        lines.append(f"  mean s {statistics.fmean(xs):.2f}  median s "
                     f"{statistics.median(xs):g}  95% CI [{lo:.2f}, {hi:.2f}]{spread_note(xs)}")
    lines += [f"  {line.split(None, 1)[1]}" for line in
              wait_lines(run.scenario, {run.variant: results})]
    lines += fault_lines(results)
    return "\n".join(lines) + "\n"


def fault_summary(trials: list[TrialResult]) -> dict[str, Any] | None:
    """What the faults did over `trials` (None: the scenario has no step-by-step faults):
    trials finished, perceptions injected per fault and broken per assumption, held
    steps, bad actions by the ground truth and deviations (incsym.sim.faults)."""
    reports = [t.faults for t in trials if t.faults is not None]
    if not reports:
        return None
    injected: Counter[str] = Counter()
    violations: Counter[str] = Counter()
    for r in reports:
        injected.update(r["injected"])
        violations.update(r["violations"])
    stopped = [{"trial": t.trial, **t.faults["stopped"]} for t in trials
               if t.faults is not None and t.faults["stopped"]]
    bad = [{"trial": t.trial, **b} for t in trials if t.faults is not None
           for b in t.faults["bad_actions"]]
    by_rule = Counter(g.split(":")[0] for b in bad for g in b["guarantees"])
    return {"finished": sum(1 for r in reports if r["finished"]), "trials": len(reports),
            "injected": dict(sorted(injected.items())),
            "violations": dict(sorted(violations.items(), key=lambda x: (-x[1], x[0]))),
            "held": sum(r["held"] for r in reports),
            "bad_actions": len(bad), "first_bad_action": bad[0] if bad else None,
            "bad_by_guarantee": dict(sorted(by_rule.items(), key=lambda x: (-x[1], x[0]))),
            "fallback_trials": sum(1 for r in reports if r.get("fallback_step") is not None),
            "deviations": sum(len(r["deviations"]) for r in reports),
            "first_stop": stopped[0] if stopped else None}


def fault_lines(trials: list[TrialResult]) -> list[str]:
    """`fault_summary` as report lines ([] without faults)."""
    f = fault_summary(trials)
    if f is None:
        return []
    inj = ", ".join(f"{k} {v}" for k, v in f["injected"].items()) or "none"
    out = [f"  faults: {f['finished']} of {f['trials']} trials finished; perceptions with "
           f"faults: {inj}; held {f['held']}; bad actions by the ground truth "
           f"{f['bad_actions']}; deviations {f['deviations']}"]
    for name, n in f["violations"].items():
        out.append(f"    {n:>5} broke {name}")
    out += [f"    {line}" for line in _firsts(f)]
    return out


def _firsts(f: dict[str, Any]) -> list[str]:
    """The first stop and the first bad action of a faults summary, in words."""
    out = []
    if f["first_stop"]:
        s = f["first_stop"]
        out.append(f"first stop: trial {s['trial']}, step {s['step']}: "
                   f"{'; '.join(s['broken'])}")
    if f["first_bad_action"]:
        b = f["first_bad_action"]
        out.append(f"first bad action: trial {b['trial']}, step {b['step']}: "
                   f"{'+'.join(b['actions'])} breaks {'; '.join(b['guarantees'])}")
    return out


def system_trace_json(run: SystemRun) -> str:
    """Every trial of `run` with its steps (perception, actions), as `simulate -o` writes."""
    from incsym.jsondoc import dumps

    sc = run.scenario
    waits = shows_waits(sc)
    return dumps("simulate", {
        "name": sc.name, "scenario": sc.file, "spec": str(sc.spec_path), "variant": run.variant,
        "seed": sc.seed,
        "trials": [{"trial": r.trial, "ground_truth": r.truth, "first_cell": r.first_cell,
                    "s": r.s, "chosen": r.chosen, **({"waited": r.waited} if waits else {}),
                    "steps": r.steps, **({"faults": r.faults} if r.faults is not None else {})}
                   for r in run.trials]},
        indent=1)


def system_json(trials: list[TrialResult], actions: list[str],
                bounds: tuple[float, float], per_trial: bool = True) -> dict[str, Any]:
    """One system's entry of results.json; without `per_trial`, no arrays ``s``, ``chosen``."""
    xs = [float(t.s) for t in trials if t.s is not None]
    counts = Counter(t.chosen for t in trials)
    out: dict[str, Any] = {
        "actions": {a: counts.get(a, 0) for a in actions if counts.get(a, 0)} |
        {a: c for a, c in sorted(counts.items()) if a not in actions},
    }
    if per_trial:
        out.update(s=xs, chosen=[t.chosen for t in trials])
    if xs:  # every trial of a faulty run may have stopped
        out.update(summary(xs, bounds))
    faults = fault_summary(trials)
    if faults is not None:
        out["faults"] = faults
    return out


def results_json(events: list[EventResult], seed: int | None, trials: int | None,
                 per_trial: bool = True) -> str:
    """The results.json contract (see docs); without `per_trial` (``compare
    --summary-only``) the systems carry no per-trial arrays."""
    evs = []
    for e in events:
        actions = list(e.scenario.spec.actions.names)
        bounds = s_range(e.scenario)
        systems = {v: system_json(e.trials[v], actions, bounds, per_trial) |
                   wait_fields(e.scenario, e.trials[v], per_trial) for v in SYSTEMS}
        diff = paired_differences(e)
        lo, hi = ci95(diff, -bounds[1], bounds[1])
        bad = list(e.scenario.bad_actions)
        evs.append({
            "name": e.name,
            "spec": e.scenario.spec.file,
            "scenario": e.scenario.file,
            "seed": e.scenario.seed,
            "trials": e.scenario.trials,
            "s_range": list(bounds),
            **({"wait_range": list(wait_range(e.scenario))} if shows_waits(e.scenario) else {}),
            "warnings": event_warnings(e),
            "systems": systems,
            "paired_difference": {"mean": round(statistics.fmean(diff), 6),
                                  "ci95": [round(lo, 6), round(hi, 6)]},
            "bad_actions": bad,
            "bad_counts": {v: sum(1 for t in e.trials[v] if t.chosen in bad) for v in SYSTEMS},
            **({"faults": faults_json(e)} if e.policies else {}),
        })
    seeds = {e.scenario.seed for e in events}
    counts = {e.scenario.trials for e in events}
    payload = {
        "incsym_version": __version__,
        # the run's seed and trial count; null when the events differ (see each event)
        "seed": seed if seed is not None else (seeds.pop() if len(seeds) == 1 else None),
        "trials": trials if trials is not None else (counts.pop() if len(counts) == 1
                                                     else None),
        "events": evs,
    }
    from incsym.jsondoc import dumps

    return dumps("compare", payload)


def trials_csv(events: list[EventResult]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    waits = any(shows_waits(e.scenario) for e in events)  # a column only when it says something
    w.writerow(["event", "trial", "system", "ground_truth", "first_cell", "s", "chosen",
                *(["waited"] if waits else [])])
    for e in events:
        for i in range(len(e.worlds)):
            for v in SYSTEMS:
                t = e.trials[v][i]
                gt = ";".join(f"{k}={val}" for k, val in t.truth.items())
                w.writerow([e.name, t.trial, v, gt, t.first_cell,
                            "" if t.s is None else f"{t.s:g}", t.chosen,
                            *([t.waited] if waits else [])])
    return buf.getvalue()


def action_order(e: EventResult) -> list[tuple[str, float]]:
    """Chosen actions with their mean s, ordered by s (the x-axis of Fig. 5)."""
    by: dict[str, list[float]] = {}
    for v in SYSTEMS:
        for t in e.trials[v]:
            if t.s is not None:  # a trial stopped by the monitor has none
                by.setdefault(t.chosen, []).append(t.s)
    return sorted(((a, statistics.fmean(s)) for a, s in by.items()), key=lambda x: (x[1], x[0]))


def mean_s(e: EventResult, system: Variant, action: str) -> float | None:
    """Mean s of one system's trials that chose `action` (None if it never did)."""
    xs = [float(t.s) for t in e.trials[system] if t.chosen == action and t.s is not None]
    return statistics.fmean(xs) if xs else None


def report_text(events: list[EventResult]) -> str:
    """The terminal report: per event and system, counts, mean/median s with CI."""
    lines: list[str] = []
    for e in events:
        sc = e.scenario
        lines.append(f"== {e.name}  ({sc.trials} paired trials, seed {sc.seed}; spec "
                     f"{sc.spec.file})")
        lines += [f"warning: {w}" for w in event_warnings(e)]
        order = action_order(e)
        head = f"{'action':<16}" + "".join(f"{v:>13}{'s':>7}" for v in SYSTEMS)
        lines.append(head)
        for a, _ in order:
            cells = []
            for v in SYSTEMS:
                n = sum(1 for t in e.trials[v] if t.chosen == a)
                m = mean_s(e, v, a)
                cells.append(f"{n:>13}{'-' if m is None else f'{m:.2f}':>7}")
            lines.append(f"{a:<16}" + "".join(cells))
        bounds = s_range(sc)
        for v in SYSTEMS:
            xs = [float(t.s) for t in e.trials[v] if t.s is not None]
            if not xs:
                lines.append(f"{v:<12} no trial finished")
                continue
            lo, hi = ci95(xs, *bounds)
            lines.append(f"{v:<12} mean s {statistics.fmean(xs):.2f}  median "
                         f"{statistics.median(xs):g}  95% CI [{lo:.2f}, {hi:.2f}]"
                         f"{spread_note(xs)}")
        diff = paired_differences(e) or [0.0]
        lo, hi = ci95(diff, -bounds[1], bounds[1])
        lines.append("paired difference (incremental - baseline): mean "
                     f"{statistics.fmean(diff):.2f}  95% CI [{lo:.2f}, {hi:.2f}]"
                     f"{spread_note(diff)}; "
                     "incremental ahead in "
                     f"{sum(1 for d in diff if d > 0)}, equal in "
                     f"{sum(1 for d in diff if d == 0)}, behind in "
                     f"{sum(1 for d in diff if d < 0)} trials")
        lines += wait_lines(sc, {v: e.trials[v] for v in SYSTEMS})
        bad = sc.bad_actions
        if bad:
            nbad = {v: sum(1 for t in e.trials[v] if t.chosen in bad) for v in SYSTEMS}
            lines.append(f"{' / '.join(bad)}: baseline {nbad['baseline']}, incremental "
                         f"{nbad['incremental']}")
        if e.policies:
            lines += faults_text(e)
        lines.append("")
    return "\n".join(lines)


def faults_json(e: EventResult) -> dict[str, Any]:
    """Per system and monitor policy (``baseline/error``, ...): `fault_summary`, the share
    of trials finished and the mean s of the finished ones."""
    from incsym.scenario.faults import describe

    out: dict[str, Any] = {"policy": e.policy, "models": describe(e.scenario.fault_models),
                           "systems": {}}
    for (v, p), trials in e.policies.items():
        f = fault_summary(trials)
        assert f is not None
        xs = [float(t.s) for t in trials if t.s is not None]
        out["systems"][f"{v}/{p}"] = {
            **f, "finished_share": round(f["finished"] / max(1, f["trials"]), 6),
            "mean_s": round(statistics.fmean(xs), 6) if xs else None}
    return out


def faults_text(e: EventResult) -> list[str]:
    """The report's table of the controllers under faults, and each one's first problem."""
    data = faults_json(e)["systems"]
    lines = [f"faults (the rows above: --on-violation {e.policy}); bad actions by the ground "
             "truth:",
             f"{'system/policy':<22}{'finished':>10}{'bad':>6}{'deviate':>9}{'held':>7}"
             f"{'fallback':>9}{'mean s':>8}"]
    notes = []
    for key, f in data.items():
        m = "-" if f["mean_s"] is None else f"{f['mean_s']:.2f}"
        done = f"{f['finished']}/{f['trials']}"
        lines.append(f"{key:<22}{done:>10}{f['bad_actions']:>6}{f['deviations']:>9}"
                     f"{f['held']:>7}{f['fallback_trials']:>9}{m:>8}")
        notes += [f"  {key}: {line}" for line in _firsts(f)]
        if f["first_bad_action"]:
            notes.append(f"  {key}: bad actions by guarantee: " + ", ".join(
                f"{g} {n}" for g, n in f["bad_by_guarantee"].items()))
    return lines + notes


#: Fill, edge and hatch of each system's bars (incremental solid blue, baseline hatched grey).
BAR_STYLE: dict[Variant, dict[str, Any]] = {
    "incremental": {"color": "#1f77b4"},
    "baseline": {"color": "white", "edgecolor": "0.45", "hatch": "///"},
}
LEGEND: dict[Variant, str] = {"incremental": "incremental",
                              "baseline": "baseline (exact symbols only)"}


def counts(e: EventResult, system: Variant) -> list[tuple[str, int]]:
    """How often `system` chose each action, in the order of `action_order` (zeros kept)."""
    return [(a, sum(1 for t in e.trials[system] if t.chosen == a)) for a, _ in action_order(e)]


def event_figure(e: EventResult) -> Any:
    """The Fig. 5-style bar chart of one event, as a matplotlib Figure (not yet saved).

    Per action (x-axis, ordered by mean s), one bar per system: its count. Each
    bar's artist has the gid ``bar-<system>-<action>`` (kept in the SVG), and a
    non-empty bar is labelled with its count and that system's mean s.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = [a for a, _ in action_order(e)]
    xs = list(range(len(labels)))
    w = 0.38
    fig, ax = plt.subplots(figsize=(max(4.5, 1.25 * len(labels) + 1.5), 3.4))
    tallest = 1
    sides: tuple[tuple[float, Variant], ...] = ((-w / 2, "incremental"), (w / 2, "baseline"))
    for side, system in sides:
        vals = [n for _, n in counts(e, system)]
        tallest = max(tallest, *vals)
        bars = ax.bar([x + side for x in xs], vals, w, label=LEGEND[system],
                      **BAR_STYLE[system])
        for rect, a, v, x in zip(bars, labels, vals, xs, strict=True):
            rect.set_gid(f"bar-{system}-{a}")
            m = mean_s(e, system, a)
            if v and m is not None:
                ax.text(x + side, v, f"{v}\ns={_num(m)}", ha="center", va="bottom",
                        fontsize=7, gid=f"label-{system}-{a}")
    ax.set_xticks(xs, labels, fontsize=8)
    ax.set_ylabel("trials (count)")
    ax.set_xlabel(f"chosen action at first sensing, by mean s (labels: count, mean s)\n"
                  f"{S_MEANING}", fontsize=8)
    ax.set_title(f"{e.name}: {e.scenario.trials} trials", fontsize=10)
    ax.legend(fontsize=8, frameon=False)
    ax.set_ylim(0, tallest * 1.2)
    ax.spines[["top", "right"]].set_visible(False)
    fig.tight_layout()
    return fig


def write_figure(e: EventResult, out_dir: Path) -> list[Path]:
    """Write `event_figure(e)` as ``<event>.png`` and ``<event>.svg`` into `out_dir`."""
    import matplotlib.pyplot as plt

    fig = event_figure(e)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / f"{e.name}.{ext}" for ext in ("png", "svg")]
    try:
        for final in paths:
            save_figure(fig, final)
    finally:
        plt.close(fig)
    return paths


def _num(x: float) -> str:
    return f"{x:.2f}".rstrip("0").rstrip(".")


def run_compare(paths: list[Path] | list[Scenario], trials: int | None = None,
                seed: int | None = None, out_dir: Path | None = None, figures: bool = True,
                progress: Callable[[int], None] | None = None, jobs: int = 1,
                cache: bool = True, per_trial: bool = True,
                on_violation: str = "error") -> tuple[list[EventResult], list[Path]]:
    """Run every scenario; write results.json, trials.csv and figures to `out_dir`.

    Without `per_trial`, results.json has no per-trial arrays and there is no
    trials.csv.

    The files are one output set (`incsym.atomic.OutputSet` named "compare"):
    they are published together after the last trial, so a reader of
    `out_dir` finds the previous complete set or the new one. `out_dir` is
    checked for writing before the first trial.
    """
    scenarios = [p if isinstance(p, Scenario) else load_scenario(p, trials, seed)
                 for p in paths]
    seen: dict[str, str] = {}
    for sc in scenarios:
        key = sc.name.lower()
        if key in seen:
            raise ScenarioError(Location(sc.file, 1, "name"), f'event name "{sc.name}" is '
                                f"also the name of {seen[key]} (names that differ only in "
                                "case count as one); each event needs its own name (it names "
                                "the output files)")
        seen[key] = sc.file
    written: list[Path] = []
    out = OutputSet(out_dir, "compare") if out_dir is not None else None
    try:
        events = [run_event(sc, progress, jobs=jobs, cache=cache, on_violation=on_violation)
                  for sc in scenarios]
        if out is not None:
            out.write_text("results.json", results_json(events, seed, trials, per_trial))
            if per_trial:
                out.write_text("trials.csv", trials_csv(events))
            if figures:
                for e in events:
                    for p in write_figure(e, out.run):
                        out.path(p.name)
            written = out.publish()
    finally:
        if out is not None and not out.published:
            out.discard()
    return events, written
