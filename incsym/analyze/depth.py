"""`incsym analyze`: how good must perception be for these rules?

For the whole rule set, and for the rule set without each system safety rule
in turn (an ablation: a rule whose removal relaxes the answer is one that
drives the perception requirement), search:

1. the smallest horizon h (1 .. the spec's) at which the spec stays
   realizable, with the resolution at each distance <= h unchanged (only
   what lies beyond h is no longer seen) and a straight layout of h cells
   when the spec uses the straight layout;
2. at that horizon, the coarsest per-distance resolution: from the farthest
   distance in, lower each listed depth one level at a time while the spec
   stays realizable (the table stays monotone; the guaranteed table is
   lowered with it so it never exceeds the resolvable depth).

The object's own cell (distance 0) always keeps full, guaranteed resolution:
the car does reach the object, and a spec in which it could stay unseen would
be realizable only because nothing is ever perceived. "Realizable" here also
requires no vacuity error (incsym's dead-end and liveness-blocking checks).

Every candidate tried is reported with its outcome. Both variants
(incremental, baseline) use the same search.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from incsym.expr.ast import atoms
from incsym.model.spec import Layout, Perception, Rule, Spec, straight_layout
from incsym.translate.gr1 import Variant, translate

Table = tuple[tuple[float, int], ...]


@dataclass
class Attempt:
    what: str
    outcome: str  # realizable | vacuous | unrealizable

    @property
    def realizable(self) -> bool:
        return self.outcome == "realizable"


@dataclass
class Analysis:
    """Result for one rule set."""

    subject: str
    outcome: str
    min_horizon: float | None = None
    coarsest: Table | None = None
    attempts: list[Attempt] = field(default_factory=list)

    @property
    def realizable(self) -> bool:
        return self.outcome == "realizable"


def _cut(table: Table, horizon: float) -> Table:
    """The same depth at every distance <= horizon, nothing listed beyond it."""
    near = [(d, k) for d, k in table if d < horizon - 1e-9]
    at = Perception.depth_at(table, horizon)
    return ((horizon, at), *near) if at >= 0 else tuple(near)


def _with_target(table: Table, depth: int) -> Table:
    return (*[(d, k) for d, k in table if d > 1e-9], (0.0, depth))


def _with_perception(spec: Spec, horizon: float, res: Table, gua: Table) -> Spec:
    full = max(t.height for t in spec.trees)
    per = replace(spec.perception, horizon=horizon,
                  resolution=_with_target(_cut(res, horizon), full),
                  guaranteed=_with_target(_cut(gua, horizon), full))
    # trees with tables of their own: cut them at the horizon too (never coarsened)
    trees = tuple(
        t if t.resolution is None else replace(
            t, resolution=_with_target(_cut(t.resolution, horizon), t.height),
            guaranteed=(_with_target(_cut(t.guaranteed, horizon), t.height)
                        if t.guaranteed is not None else None))
        for t in spec.trees)
    symbols = {n: t for t in trees for n in t.nodes}
    spec = replace(spec, trees=trees, symbols=symbols)
    layout = spec.layout
    if layout.straight and float(horizon).is_integer():
        layout = Layout(straight_layout(int(horizon)), "c0", True, layout.loc)
    return replace(spec, perception=per, layout=layout)


def _outcome(spec: Spec, variant: Variant) -> str:
    """realizable | vacuous | unrealizable: `assess`'s verdict (no verification, no certificate)."""
    from incsym.assess import assess

    verdict = assess(translate(spec, variant), verify=False, certify=False).verdict
    return verdict if verdict in ("vacuous", "unrealizable") else "realizable"


def _table(t: Table) -> str:
    return "{" + ", ".join(f"{d:g}: {k}" for d, k in t) + "}"


def _clip(gua: Table, res: Table) -> Table:
    """Lower guaranteed depths so they never exceed the resolvable ones."""
    return tuple((d, min(k, Perception.depth_at(res, d))) for d, k in gua)


def analyze_rules(spec: Spec, variant: Variant, subject: str) -> Analysis:
    per = spec.perception
    an = Analysis(subject, _outcome(spec, variant))
    an.attempts.append(Attempt(f"as written: horizon {per.horizon:g}, resolution "
                               f"{_table(per.resolution)}", an.outcome))
    if not an.realizable:
        return an
    best_h = per.horizon
    # a shorter horizon must keep every distance a rule names (else the rule goes quiet)
    named = [a.lo for r in spec.rules for a in atoms(r.expr) if a.lo is not None]
    h = max(1.0, float(math.ceil(max(named, default=0.0))))
    if h > 1.0:
        an.attempts.append(Attempt(f"horizons below {h:g} skipped: rules name distance "
                                   f"{max(named):g}", "unrealizable"))
    while h < per.horizon:
        cand = _with_perception(spec, h, per.resolution, per.guaranteed)
        outcome = _safe_outcome(cand, variant)
        an.attempts.append(Attempt(f"horizon {h:g}", outcome))
        if outcome == "realizable":
            best_h = h
            break
        h += 1.0
    an.min_horizon = best_h
    base = _with_perception(spec, best_h, per.resolution, per.guaranteed)
    res = list(base.perception.resolution)
    gua = base.perception.guaranteed
    for i in range(len(res) - 1):  # the last entry is the target: never coarsened
        while res[i][1] > -1:
            trial = list(res)
            trial[i] = (res[i][0], res[i][1] - 1)
            # keep the table monotone: nearer entries may not be coarser than farther ones
            if any(trial[j][1] > trial[i][1] for j in range(i)):
                break
            t_res = tuple(trial)
            cand = replace(base, perception=replace(base.perception, resolution=t_res,
                                                    guaranteed=_clip(gua, t_res)))
            outcome = _safe_outcome(cand, variant)
            an.attempts.append(Attempt(f"horizon {best_h:g}, resolution {_table(t_res)}",
                                       outcome))
            if outcome != "realizable":
                break
            res = trial
    an.coarsest = tuple(res)
    return an


def _safe_outcome(spec: Spec, variant: Variant) -> str:
    try:
        return _outcome(spec, variant)
    except (ValueError, KeyError):  # pragma: no cover - a table the translator cannot use
        return "unrealizable"


def analyze(spec: Spec, variant: Variant = "incremental") -> list[Analysis]:
    """The whole rule set, then the rule set without each sys_safety rule."""
    out = [analyze_rules(spec, variant, "all rules")]
    for r in (r for r in spec.rules if r.part == "sys_safety"):
        others: tuple[Rule, ...] = tuple(x for x in spec.rules if x is not r)
        out.append(analyze_rules(replace(spec, rules=others), variant,
                                 f"without sys_safety.{r.name} (line {r.loc.line})"))
    return out


def drivers(results: list[Analysis]) -> list[str]:
    """Rules whose removal lowers the horizon or coarsens the resolution needed."""
    base = results[0]
    out = []
    for a in results[1:]:
        if not a.realizable or not base.realizable:
            continue
        assert a.min_horizon is not None and base.min_horizon is not None
        mine, theirs = _depths(a.coarsest), _depths(base.coarsest)
        coarser = len(mine) == len(theirs) and mine != theirs and all(
            x <= y for x, y in zip(mine, theirs, strict=True))
        if a.min_horizon < base.min_horizon or coarser:
            out.append(a.subject.removeprefix("without "))
    return out


def _depths(t: Table | None) -> tuple[int, ...]:
    return tuple(k for _, k in t) if t else ()


def format_analysis(spec: Spec, results: list[Analysis], verbose: bool) -> str:
    names = {i: lv for t in spec.trees for i, lv in enumerate(t.levels)} if len(
        spec.trees) == 1 else {}

    def show(t: Table | None) -> str:
        if t is None:
            return "-"
        return "{" + ", ".join(f"{d:g}: {names.get(k, k) if k >= 0 else 'none'}"
                               for d, k in t) + "}"

    lines = []
    for a in results:
        if a is not results[0] and a.realizable and results[0].realizable and \
                a.min_horizon == results[0].min_horizon and a.coarsest == results[0].coarsest \
                and not verbose:
            lines.append(f"{a.subject}: same")
            continue
        if not a.realizable:
            lines.append(f"{a.subject}: {a.outcome} as written")
        else:
            lines.append(f"{a.subject}: smallest horizon {a.min_horizon:g}; coarsest "
                         f"resolution {show(a.coarsest)} ({len(a.attempts)} tried)")
        if verbose:
            lines += [f"    {'ok ' if t.realizable else 'no '} {t.what}"
                      + ("" if t.outcome != "vacuous" else " (realizable only vacuously)")
                      for t in a.attempts]
    ds = drivers(results)
    lines.append("rules that drive the requirement: " + (", ".join(ds) if ds else
                 "none singly (the requirement comes from rules together, or from none)"))
    return "\n".join(lines) + "\n"
