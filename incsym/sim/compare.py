"""`incsym compare`: the paired baseline-versus-incremental experiment and its files.

Reproduces case study II of Kamale, Haesaert, Vasile (ICRA 2023, Sec. V-B,
Table I, Fig. 5) for any scenario.
"""

from __future__ import annotations

import csv
import io
import json
import statistics
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from incsym import __version__
from incsym.atomic import OutputSet, atomic_path
from incsym.errors import Location, ScenarioError
from incsym.scenario.loader import Scenario, load_scenario
from incsym.sim.simulate import Simulator, TrialResult, World, draw_worlds
from incsym.sim.stats import ci95, summary
from incsym.synth.controller import Controller
from incsym.synth.run import checked_controller
from incsym.translate.gr1 import Variant, translate

SYSTEMS: tuple[Variant, ...] = ("baseline", "incremental")


@dataclass
class EventResult:
    """Both systems' trials on one scenario."""

    scenario: Scenario
    worlds: list[World]
    trials: dict[Variant, list[TrialResult]]

    @property
    def name(self) -> str:
        return self.scenario.name


def controller_for(sc: Scenario, variant: Variant) -> Controller:
    """Synthesize (and vacuity-check) the controller of one system."""
    return checked_controller(translate(sc.spec, variant), sc.spec.file)


def run_event(sc: Scenario, progress: Callable[[int], None] | None = None,
              keep_steps: bool = False) -> EventResult:
    """Run every paired trial of `sc` (same worlds for both systems)."""
    worlds = draw_worlds(sc)
    sims = {v: Simulator(sc, controller_for(sc, v)) for v in SYSTEMS}
    out: dict[Variant, list[TrialResult]] = {v: [] for v in SYSTEMS}
    for i, w in enumerate(worlds):
        for v in SYSTEMS:
            out[v].append(sims[v].run(i, w, keep_steps))
        if progress is not None:
            progress(1)
    return EventResult(sc, worlds, out)


def system_json(trials: list[TrialResult], actions: list[str]) -> dict[str, Any]:
    s = [t.s for t in trials]
    assert all(x is not None for x in s)
    xs = [float(x) for x in s if x is not None]
    counts = Counter(t.chosen for t in trials)
    out: dict[str, Any] = {
        "actions": {a: counts.get(a, 0) for a in actions if counts.get(a, 0)} |
        {a: c for a, c in sorted(counts.items()) if a not in actions},
        "s": xs,
        "chosen": [t.chosen for t in trials],
    }
    out.update(summary(xs))
    return out


def results_json(events: list[EventResult], seed: int | None, trials: int | None) -> str:
    """The results.json contract (see docs)."""
    evs = []
    for e in events:
        actions = list(e.scenario.spec.actions.names)
        systems = {v: system_json(e.trials[v], actions) for v in SYSTEMS}
        inc, base = systems["incremental"]["s"], systems["baseline"]["s"]
        diff = [a - b for a, b in zip(inc, base, strict=True)]
        lo, hi = ci95(diff)
        bad = list(e.scenario.bad_actions)
        evs.append({
            "name": e.name,
            "spec": e.scenario.spec.file,
            "scenario": e.scenario.file,
            "seed": e.scenario.seed,
            "trials": e.scenario.trials,
            "systems": systems,
            "paired_difference": {"mean": round(statistics.fmean(diff), 6),
                                  "ci95": [round(lo, 6), round(hi, 6)]},
            "bad_actions": bad,
            "bad_counts": {v: sum(1 for t in e.trials[v] if t.chosen in bad) for v in SYSTEMS},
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
    return json.dumps(payload, indent=2) + "\n"


def trials_csv(events: list[EventResult]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["event", "trial", "system", "ground_truth", "first_cell", "s", "chosen"])
    for e in events:
        for i in range(len(e.worlds)):
            for v in SYSTEMS:
                t = e.trials[v][i]
                gt = ";".join(f"{k}={val}" for k, val in t.truth.items())
                w.writerow([e.name, t.trial, v, gt, t.first_cell, f"{t.s:g}", t.chosen])
    return buf.getvalue()


def action_order(e: EventResult) -> list[tuple[str, float]]:
    """Chosen actions with their mean s, ordered by s (the x-axis of Fig. 5)."""
    by: dict[str, list[float]] = {}
    for v in SYSTEMS:
        for t in e.trials[v]:
            assert t.s is not None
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
        for v in SYSTEMS:
            xs = [float(t.s) for t in e.trials[v] if t.s is not None]
            lo, hi = ci95(xs)
            lines.append(f"{v:<12} mean s {statistics.fmean(xs):.2f}  median "
                         f"{statistics.median(xs):g}  95% CI [{lo:.2f}, {hi:.2f}]")
        diff = [float(a.s) - float(b.s) for a, b in  # type: ignore[arg-type]
                zip(e.trials["incremental"], e.trials["baseline"], strict=True)]
        lo, hi = ci95(diff)
        lines.append("paired difference (incremental - baseline): mean "
                     f"{statistics.fmean(diff):.2f}  95% CI [{lo:.2f}, {hi:.2f}]; "
                     "incremental ahead in "
                     f"{sum(1 for d in diff if d > 0)}, equal in "
                     f"{sum(1 for d in diff if d == 0)}, behind in "
                     f"{sum(1 for d in diff if d < 0)} trials")
        bad = sc.bad_actions
        if bad:
            nbad = {v: sum(1 for t in e.trials[v] if t.chosen in bad) for v in SYSTEMS}
            lines.append(f"{' / '.join(bad)}: baseline {nbad['baseline']}, incremental "
                         f"{nbad['incremental']}")
        lines.append("")
    return "\n".join(lines)


def write_figure(e: EventResult, out_dir: Path) -> list[Path]:
    """Fig. 5 style bars: actions ordered by s; incremental blue, baseline hatched grey."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams["svg.hashsalt"] = "incsym"
    order = action_order(e)
    labels = [a for a, _ in order]
    xs = list(range(len(order)))
    w = 0.38
    inc = [sum(1 for t in e.trials["incremental"] if t.chosen == a) for a, _ in order]
    base = [sum(1 for t in e.trials["baseline"] if t.chosen == a) for a, _ in order]
    fig, ax = plt.subplots(figsize=(max(4.5, 1.25 * len(order) + 1.5), 3.4))
    ax.bar([x - w / 2 for x in xs], inc, w, color="#1f77b4", label="incremental (ours)")
    ax.bar([x + w / 2 for x in xs], base, w, color="white", edgecolor="0.45", hatch="///",
           label="baseline")
    ax.set_xticks(xs, labels, fontsize=8)
    ax.set_ylabel("frequency")
    ax.set_xlabel("chosen action (performance s increases to the right)")
    ax.set_title(f"{e.name}: {e.scenario.trials} trials", fontsize=10)
    ax.legend(fontsize=8, frameon=False)
    for side, vals, system in ((-w / 2, inc, "incremental"), (w / 2, base, "baseline")):
        for x, v, (a, _) in zip(xs, vals, order, strict=True):
            m = mean_s(e, system, a)  # type: ignore[arg-type]
            if v and m is not None:
                ax.text(x + side, v, f"{v}\ns={_num(m)}", ha="center", va="bottom",
                        fontsize=7)
    ax.set_ylim(0, max([*inc, *base, 1]) * 1.2)
    ax.spines[["top", "right"]].set_visible(False)
    fig.tight_layout()
    paths = []
    out_dir.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "svg"):
        final = out_dir / f"{e.name}.{ext}"
        meta = {"Date": None} if ext == "svg" else {"Software": None}
        with atomic_path(final, suffix=f".{ext}") as tmp:
            fig.savefig(tmp, format=ext, dpi=150, metadata=meta)
        paths.append(final)
    plt.close(fig)
    return paths


def _num(x: float) -> str:
    return f"{x:.2f}".rstrip("0").rstrip(".")


def run_compare(paths: list[Path] | list[Scenario], trials: int | None = None,
                seed: int | None = None, out_dir: Path | None = None, figures: bool = True,
                progress: Callable[[int], None] | None = None) -> tuple[list[EventResult],
                                                                           list[Path]]:
    """Run every scenario; write results.json, trials.csv and figures to `out_dir`.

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
        events = [run_event(sc, progress) for sc in scenarios]
        if out is not None:
            out.write_text("results.json", results_json(events, seed, trials))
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
