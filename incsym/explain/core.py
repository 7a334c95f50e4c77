"""Explain unrealizability in the spec's own terms.

- A minimal unrealizable core: the guarantees (named rules, action
  exclusivity and constraints) are deleted one at a time, in spec order; one
  whose deletion keeps the spec unrealizable is dropped for good. Since
  dropping guarantees only helps the system, every member of the result is
  necessary: removing any one makes the core realizable (the whole spec
  minus that one may still be unrealizable through another core).
- A counter-play: the environment's winning strategy for "force the system
  into a step it cannot take legally" (an attractor over
  EPre(T) = \\E x': env_action /\\ \\A y': sys_action => T'), played against
  the controller of the spec weakened by one core member. The play ends in the
  step where that controller breaks the original guarantee.

References: Könighofer, Hofferek, Bloem, "Debugging formal specifications:
a practical approach using model-based diagnosis and counterstrategies",
STTT 2013; Maoz, Ringert, Shalom, "Symbolic repairs for GR(1)
specifications", ICSE 2018 (cores by deletion).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from incsym.columns import columns
from incsym.errors import Location
from incsym.quiet import silenced
from incsym.synth.controller import (
    Controller,
    State,
    show_slot,
    step_header,
    step_row,
    synthesize,
)
from incsym.synth.omega_engine import Game, build_game
from incsym.translate.gr1 import GR1Spec, Tagged

Key = tuple[str, str]
GUARANTEE_PARTS = ("sys_init", "sys_safety", "sys_prog")


@dataclass
class Guarantee:
    """One deletable guarantee: a named rule, or an actions entry."""

    key: Key
    label: str
    loc: Location | None
    text: str

    def __str__(self) -> str:
        where = f"{self.loc.file}:{self.loc.line}: " if self.loc else ""
        return f"{where}{self.label}: {self.text}"


@dataclass
class CounterPlay:
    """Perceptions chosen by the environment, and the weakened controller's answers."""

    weakened_by: Guarantee
    steps: list[State]
    violated: list[str]
    loop_start: int | None = None  # a lasso: steps[loop_start:] repeat for ever

    def perceptions(self, gr1: GR1Spec) -> list[dict[str, int]]:
        return [{v: st[v] for v in gr1.env_vars} for st in self.steps]


@dataclass
class Explanation:
    """Core, counter-play and the number of realizability checks it took."""

    core: list[Guarantee]
    counter_play: CounterPlay | None
    checks: int
    note: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


def guarantees(gr1: GR1Spec) -> list[Guarantee]:
    """Deletable guarantees in spec order (domain bounds are never deleted)."""
    out: dict[Key, Guarantee] = {}
    for t in gr1.formulas:
        if t.part not in GUARANTEE_PARTS or t.origin.kind == "domain":
            continue
        key = (t.origin.kind, t.origin.name)
        if key not in out:
            if t.origin.kind == "rule":
                label = f"{t.part}.{t.origin.name}"
            elif t.origin.detail.startswith("exclusivity"):
                label = "actions.exclusive"
            else:
                label = f"actions.constraints.{t.origin.name}"
            out[key] = Guarantee(key, label, t.origin.loc, t.origin.detail)
    return list(out.values())


def _key(t: Tagged) -> Key:
    return (t.origin.kind, t.origin.name)


def _realizable_with(game: Game, keep: set[Key]) -> bool:
    """Solve `game` with only the guarantees in `keep` (assumptions unchanged)."""
    from omega.games import gr1 as ogr1

    aut = game.aut
    saved = (aut.init["sys"], aut.action["sys"], aut.win["[]<>"])
    try:
        init, act, goals = aut.true, aut.true, []
        for t, u in game.conjuncts:
            if t.part not in GUARANTEE_PARTS:
                continue
            if t.origin.kind != "domain" and _key(t) not in keep:
                continue
            if t.part == "sys_init":
                init &= u
            elif t.part == "sys_safety":
                act &= u
            else:
                goals.append(u)
        aut.init["sys"], aut.action["sys"] = init, act
        aut.win["[]<>"] = goals or [aut.true]
        with silenced():
            z, _, _ = ogr1.solve_streett_game(aut)
            return bool(ogr1.is_realizable(z, aut))
    finally:
        aut.init["sys"], aut.action["sys"], aut.win["[]<>"] = saved


def minimal_core(gr1: GR1Spec) -> tuple[list[Guarantee], int]:
    """A minimal unrealizable subset of the guarantees, and the solver calls used."""
    game = build_game(gr1)
    gs = guarantees(gr1)
    keep = {g.key for g in gs}
    calls = 0
    for g in gs:
        calls += 1
        if not _realizable_with(game, keep - {g.key}):
            keep.discard(g.key)
    return [g for g in gs if g.key in keep], calls


def weakened(gr1: GR1Spec, drop: Key) -> GR1Spec:
    """`gr1` without the guarantee `drop`."""
    return dataclasses.replace(gr1, formulas=[t for t in gr1.formulas
                                              if not (t.part in GUARANTEE_PARTS and
                                                      _key(t) == drop)])


def _env_attractor(game: Game) -> list[Any]:
    """Layers of states from which the environment forces an illegal system step."""
    aut = game.aut
    gr1 = game.gr1
    env_p = [f"{v}'" for v in gr1.env_vars]
    sys_p = [f"{v}'" for v in gr1.sys_vars]
    names = [*gr1.env_vars, *gr1.sys_vars]

    def epre(target: Any) -> Any:
        t = aut.replace(target, {v: f"{v}'" for v in names})
        return aut.exist(env_p, aut.action["env"] & aut.forall(sys_p, ~aut.action["sys"] | t))

    dead = aut.exist(env_p, aut.action["env"] & ~aut.exist(sys_p, aut.action["sys"]))
    layers = [dead]
    reach = dead
    while True:
        nxt = epre(reach) & ~reach
        if nxt == aut.false:
            return layers
        layers.append(nxt)
        reach |= nxt


def _pick(aut: Any, u: Any, care: list[str]) -> dict[str, Any] | None:
    with silenced():
        d = aut.pick(u, care_vars=care)
    if d is None:
        return None
    return {k: (bool(v) if aut.vars[k.rstrip("'")]["type"] == "bool" else int(v))
            for k, v in d.items() if k in care}


def counter_play(gr1: GR1Spec, core: list[Guarantee]) -> tuple[CounterPlay | None, str]:
    """Play the environment's winning strategy against a weakened spec's controller.

    The environment keeps the play outside the system's winning region Z (it
    can: Z contains every state from which the system can force its way into
    Z); inside the attractor of illegal system steps it walks the attractor
    down, elsewhere it prefers perceptions that meet its own liveness goals in
    turn. The play ends when the weakened controller breaks an original
    guarantee, or closes a cycle that meets every environment goal and misses
    a system goal for ever.
    """
    from omega.games import gr1 as ogr1

    game = build_game(gr1)
    aut = game.aut
    with silenced():
        z, _, _ = ogr1.solve_streett_game(aut)
    layers = _env_attractor(game)
    sys = list(gr1.sys_vars)
    x0 = aut.exist(sys, aut.init["env"] & aut.forall(sys, ~aut.init["sys"] | ~z))
    if x0 == aut.false:
        return None, "no initial perception is losing for the system"
    order = sorted(core, key=lambda g: (g.key[0] != "rule", g.label.startswith("sys_prog")))
    for g in order:
        ctrl = synthesize(weakened(gr1, g.key)).controller
        if ctrl is None:
            continue
        play = _play(game, z, layers, ctrl, x0)
        if play is not None:
            steps, violated, loop = play
            return CounterPlay(g, steps, violated, loop), ""
    return None, ("no weakened spec's controller could be driven to a violation by the "
                  "environment's strategy within the step limit")


def _rank(layers: list[Any], aut: Any, st: dict[str, Any]) -> int:
    for i, layer in enumerate(layers):
        if aut.let(st, layer) == aut.true:
            return i
    return len(layers)


def _play(game: Game, z: Any, layers: list[Any], ctrl: Controller,
          x0: Any) -> tuple[list[State], list[str], int | None] | None:
    aut = game.aut
    gr1 = game.gr1
    env, sys = list(gr1.env_vars), list(gr1.sys_vars)
    env_p = [f"{v}'" for v in env]
    sys_p = [f"{v}'" for v in sys]
    names = [*env, *sys]
    ren = {v: f"{v}'" for v in names}
    env_goals = [u for _, u in game.of_part("env_prog")] or [aut.true]
    sys_goals = [(t, u) for t, u in game.of_part("sys_prog")]
    losing_p = aut.replace(~z, ren)
    attr = aut.false
    for layer in layers:
        attr |= layer
    # cooperative layers towards the attractor, inside the losing region
    arena = aut.action["env"] & aut.action["sys"]
    coop = [attr]
    seen_c = attr
    while True:
        pre = aut.exist([*env_p, *sys_p], arena & aut.replace(coop[-1], ren)) & ~z & ~seen_c
        if pre == aut.false:
            break
        coop.append(pre)
        seen_c |= pre
    first = _pick(aut, x0, env)
    assert first is not None
    state = ctrl.initial(first)
    steps = [state]
    seen = {_freeze(state): 0}
    bad = game.broken("sys_init", {k: state[k] for k in names})
    if bad:
        return steps, bad, None
    turn = 0
    for _ in range(200):
        cur = {k: state[k] for k in names}
        here = aut.let(cur, aut.action["env"])
        sys_here = aut.let(cur, aut.action["sys"])
        r = _rank(layers, aut, cur)
        if r == 0:
            choice = here & ~aut.exist(sys_p, sys_here)
        elif r < len(layers):
            target = aut.false
            for lower in layers[:r]:
                target |= aut.replace(lower, ren)
            choice = here & aut.forall(sys_p, ~sys_here | target)
        else:
            choice = here & aut.forall(sys_p, ~sys_here | losing_p)
            toward = None
            for layer in coop:
                # a perception after which some legal answer is closer to the attractor
                near = choice & aut.exist(sys_p, sys_here & aut.replace(layer, ren))
                if aut.exist(sys_p, near) != aut.false:
                    toward = near
                    break
            preferred = choice & aut.replace(env_goals[turn % len(env_goals)], ren)
            if toward is not None:
                choice = toward
            elif aut.exist(sys_p, preferred) != aut.false:
                choice = preferred
        xp = _pick(aut, aut.exist(sys_p, choice), env_p)
        if xp is None:
            return None
        state = ctrl.step(state, {k[:-1]: v for k, v in xp.items()})
        steps.append(state)
        nxt = {k: state[k] for k in names}
        bad = game.broken("sys_safety", cur, nxt)
        if bad:
            return steps, bad, None
        if aut.let(nxt, env_goals[turn % len(env_goals)]) == aut.true:
            turn += 1
        key = _freeze(state)
        if key in seen:
            start = seen[key]
            cycle = steps[start:-1]
            met_env = all(any(aut.let({k: s[k] for k in names}, g) == aut.true for s in cycle)
                          for g in env_goals)
            missed = [str(t.origin) for t, u in sys_goals
                      if not any(aut.let({k: s[k] for k in names}, u) == aut.true
                                 for s in cycle)]
            if met_env and missed:
                return steps[:-1], missed, start
            return None
        seen[key] = len(steps) - 1
    return None


def _freeze(state: State) -> tuple[tuple[str, Any], ...]:
    return tuple(sorted(state.items()))


def explain(gr1: GR1Spec) -> Explanation:
    """Minimal core and counter-play for an unrealizable `gr1`."""
    core, calls = minimal_core(gr1)
    play, note = counter_play(gr1, core)
    return Explanation(core, play, calls, note)


def format_explanation(gr1: GR1Spec, ex: Explanation) -> str:
    """The explanation as the CLI prints it."""
    lines = [f"minimal unrealizable core ({len(ex.core)} of {len(guarantees(gr1))} guarantees, "
             f"{ex.checks} realizability checks); removing any one makes the core "
             "realizable:"]
    lines += [f"  {g}" for g in ex.core]
    lines.append("  (with every environment assumption kept: trees, perception, layout and env "
                 "rules; dropping an assumption only makes a spec harder)")
    cp = ex.counter_play
    if cp is None:
        lines.append(f"counter-play: {ex.note}")
        return "\n".join(lines) + "\n"
    lines.append(f"counter-play: the environment's winning strategy, answering the controller "
                 f"of the spec without {cp.weakened_by.label}:")
    rows = [step_header(gr1), *(step_row(gr1, str(i), st) for i, st in enumerate(cp.steps))]
    lines += columns(rows, indent="  ")
    if cp.loop_start is None:
        lines += [f"  broken at step {len(cp.steps) - 1}: {v}" for v in cp.violated]
    else:
        lines.append(f"  steps {cp.loop_start} .. {len(cp.steps) - 1} repeat for ever: every "
                     "environment liveness assumption holds, yet never again:")
        lines += [f"    {v}" for v in cp.violated]
    return "\n".join(lines) + "\n"


def trace_yaml(gr1: GR1Spec, cp: CounterPlay) -> str:
    """The counter-play's perceptions as an `incsym play` trace file."""
    import yaml

    what = cp.violated[0] if cp.violated else "a guarantee"
    doc = {
        "description": (f"Counter-play written by incsym explain for {gr1.name} "
                        f"({gr1.variant}): the perceptions the environment's winning strategy "
                        f"chose against the controller of the spec without "
                        f"{cp.weakened_by.label}, which then breaks {what}. Replay them "
                        "against that controller with incsym play."),
        "steps": [{s: show_slot(gr1, s, st) for s in gr1.slots} for st in cp.steps],
    }
    return yaml.safe_dump(doc, sort_keys=False, width=100)
