"""Check an environment counter-strategy against its spec, independently of the solver.

The certificate says that the spec is unrealizable: from its initial
choices, against every system response, the environment (following the
strategy, and never breaking its own assumptions) forces a violation of the
system's initial or safety guarantees, or a play in which every environment
goal holds infinitely often and some system goal eventually never again.

Nothing here uses omega's game solver or incsym's certificate construction:
only the spec's own BDDs (θe, θs, ρe, ρs, Je, Js from `build_game`), the
certificate's three relations, and image computations on the closed loop of
the strategy and every legal system response:

    T(s, m, s', m') = move(s, m, x') ∧ ρs(s, x', y') ∧ update(s, m, s', m')

- ``support``: each relation reads only what the environment may know when
  it chooses: ``init`` the initial perception x and the memory (for ALL_INIT,
  where the environment picks the whole initial state, also y), ``move`` the
  state (x, y), the memory and its own next perception x' (never the
  system's answer y' or the next memory), ``update`` the step (x, y, x', y')
  and the memory before and after it. A relation that reads more would let
  the "strategy" see the system's answer before moving, which no
  environment can;
- ``init``: the initial choices satisfy θe (and, for gr1c, admit a θs
  state; for ALL_INIT, the chosen states satisfy θe ∧ θs) and there is one;
  for ALL_INIT with no state in θe ∧ θs at all, nothing else is needed;
- ``env_safety``: every move of a reachable state keeps ρe;
- ``env_moves``: every reachable state has a move;
- ``memory``: every reachable step has a memory update;
- ``env_goals``: no reachable play keeps an environment goal false for ever
  (``νZ. Reach ∧ ¬Je ∧ EX Z`` is empty, per goal);
- ``sys_goals``: no reachable play meets every system goal infinitely often
  (the Emerson-Lei fair states ``νZ. ∧_j Reach ∧ EX E[Reach U (Z ∧ Js_j)]``
  are empty).

A play that stops is one in which the system has no legal answer: it broke
its safety. Together the checks say that no system strategy wins: its play
against the certificate is a path of the closed loop (its answer y' is one of
the legal answers, and the environment's move did not read it), so it breaks
``sys_init`` or ``sys_safety``, or meets every environment goal infinitely
often and misses a system goal for ever.

References: Emerson and Lei, LICS 1986; Bloem et al., JCSS 2012.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from incsym.synth.game import Game
from incsym.translate.gr1 import GR1Spec, Tagged

CHECKS = ("support", "init", "env_safety", "env_moves", "memory", "env_goals", "sys_goals")


@dataclass
class CounterFailure:
    """Why a counter-strategy fails, with a play that shows it."""

    check: str
    message: str
    trace: list[dict[str, Any]] = field(default_factory=list)
    loop_start: int | None = None


@dataclass
class CounterReport:
    """Outcome of `check_counter`."""

    ok: bool
    checks: dict[str, bool]
    failure: CounterFailure | None
    reachable_states: int
    seconds: float
    note: str = ""


class _Loop:
    def __init__(self, game: Game, move: Any, update: Any, memory: list[str]) -> None:
        gr1 = game.gr1
        self.aut = aut = game.aut
        self.space = game.space
        self.gr1 = gr1
        self.env = list(gr1.env_vars)
        self.sys = list(gr1.sys_vars)
        self.mem = list(memory)
        self.names = [*self.env, *self.sys, *self.mem]
        self.primed = [f"{v}'" for v in self.names]
        self.trans = move & aut.action["sys"] & update

    # images over the closed loop, this module's own, on the core's bits
    def post(self, s: Any) -> Any:
        sp = self.space
        return sp.unprime(sp.and_exist(s, self.trans, self.names), self.names)

    def pre(self, s: Any) -> Any:
        sp = self.space
        return sp.and_exist(self.trans, sp.prime(s, self.names), self.primed)

    def pick(self, u: Any) -> dict[str, Any]:
        d = self.space.pick(u, self.names)  # omega's canonical order (incsym.symbolic)
        assert d is not None
        return d

    def cube(self, st: dict[str, Any]) -> Any:
        return self.space.cube(st)

    def layers(self, start: Any) -> list[Any]:
        out = [start]
        seen = start
        while True:
            nxt = self.post(out[-1]) & ~seen
            if nxt == self.aut.false:
                return out
            out.append(nxt)
            seen |= nxt

    def trace_to(self, layers: list[Any], target: Any) -> list[dict[str, Any]]:
        for k, layer in enumerate(layers):
            hit = layer & target
            if hit != self.aut.false:
                cur = self.pick(hit)
                out = [cur]
                for prev in reversed(layers[:k]):
                    cur = self.pick(prev & self.pre(self.cube(cur)))
                    out.append(cur)
                return out[::-1]
        raise AssertionError("target not reachable")

    def path(self, src: Any, target: Any, within: Any) -> list[dict[str, Any]] | None:
        """A shortest path of at least one step from `src` into `target`, inside `within`."""
        aut = self.aut
        layers = [src]
        seen = aut.false
        while True:
            nxt = self.post(layers[-1]) & within & ~seen
            if nxt == aut.false:
                return None
            layers.append(nxt)
            seen |= nxt
            hit = nxt & target
            if hit != aut.false:
                break
        cur = self.pick(hit)
        out = [cur]
        for layer in reversed(layers[:-1]):
            cur = self.pick(layer & self.pre(self.cube(cur)))
            out.append(cur)
        return out[::-1]

    def eu(self, within: Any, target: Any) -> Any:
        """E[within U target]."""
        y = target
        while True:
            y_new = y | (within & self.pre(y))
            if y_new == y:
                return y
            y = y_new


def check_counter(game: Game, init: Any, move: Any, update: Any, memory: list[str],
                  empty_init: bool = False) -> CounterReport:
    """Check a counter-strategy (its BDDs in `game.aut`, memory declared) against the spec."""
    t0 = time.perf_counter()
    gr1: GR1Spec = game.gr1
    aut = game.aut
    sp = game.space
    lp = _Loop(game, move, update, memory)
    checks: dict[str, bool] = {}
    theta_e, theta_s = aut.init["env"], aut.init["sys"]
    rho_e = aut.action["env"]
    sys_vars = lp.sys

    def done(fail: CounterFailure | None, reach: Any = None, note: str = "") -> CounterReport:
        count = 0
        if reach is not None:
            count = sp.count(reach, lp.names)
        return CounterReport(fail is None, checks, fail, count, time.perf_counter() - t0, note)

    all_init = gr1.init_rule == "gr1c_all_init"
    # --- what each relation reads ---------------------------------------------
    bad_read = _overreach(lp, {"init": init, "move": move, "update": update}, all_init)
    checks["support"] = bad_read is None
    if bad_read is not None:
        return done(CounterFailure("support", bad_read))
    # --- init ----------------------------------------------------------------
    if all_init and empty_init:
        checks["init"] = theta_e & theta_s == aut.false
        if not checks["init"]:
            return done(CounterFailure("init", "the certificate claims that no state satisfies "
                                       "both initial conditions, but one does"))
        return done(None, aut.false, "no state satisfies both initial conditions (gr1c's "
                    "ALL_INIT then fails)")
    allowed = theta_e & theta_s if all_init else theta_e
    if gr1.init_rule == "gr1c":
        allowed &= sp.exist(sys_vars, theta_s)
    checks["init"] = init != aut.false and init & ~allowed == aut.false
    if not checks["init"]:
        why = ("the environment has no initial choice" if init == aut.false
               else "an initial choice breaks the environment's initial condition")
        trace = [] if init == aut.false else [lp.pick(init & ~allowed) if
                                              init & ~allowed != aut.false else lp.pick(init)]
        return done(CounterFailure("init", why, trace))
    start = init if all_init else init & theta_s
    layers = lp.layers(start)
    reach = aut.false
    for layer in layers:
        reach |= layer
    # --- the environment's own safety, and totality ---------------------------
    bad = reach & move & ~rho_e
    checks["env_safety"] = bad == aut.false
    if not checks["env_safety"]:
        trace = lp.trace_to(layers, sp.exist([f"{v}'" for v in lp.env], bad))
        return done(CounterFailure("env_safety", f"after step {len(trace) - 1} the strategy "
                                   "picks a perception that breaks the environment's safety "
                                   "assumption", trace), reach)
    stuck = reach & ~sp.exist([f"{v}'" for v in lp.env], move)
    checks["env_moves"] = stuck == aut.false
    if not checks["env_moves"]:
        trace = lp.trace_to(layers, stuck)
        return done(CounterFailure("env_moves", f"after step {len(trace) - 1} the strategy has "
                                   "no move", trace), reach)
    answered = move & aut.action["sys"]
    no_mem = reach & sp.exist([f"{v}'" for v in [*lp.env, *lp.sys]],
                               answered & ~sp.exist([f"{v}'" for v in lp.mem], update))
    checks["memory"] = no_mem == aut.false
    if not checks["memory"]:
        trace = lp.trace_to(layers, no_mem)
        return done(CounterFailure("memory", f"after step {len(trace) - 1} a system answer "
                                   "leaves the strategy without a memory update", trace), reach)
    # --- liveness ------------------------------------------------------------
    je: list[tuple[Tagged | None, Any]] = [*game.of_part("env_prog")] or [(None, aut.true)]
    js: list[tuple[Tagged | None, Any]] = [*game.of_part("sys_prog")] or [(None, aut.true)]
    checks["env_goals"] = True
    for tagged, goal in je:
        z = reach & ~goal
        while True:
            z_new = z & lp.pre(z)
            if z_new == z:
                break
            z = z_new
        if z != aut.false:
            checks["env_goals"] = False
            trace, loop = _lasso(lp, layers, z, [aut.true])
            what = str(tagged.origin) if tagged is not None else "true"
            return done(CounterFailure("env_goals", f"the system keeps the environment goal "
                                       f"{what} false for ever", trace, loop), reach)
    fair = reach
    while True:
        old = fair
        for _, goal in js:
            fair &= lp.pre(lp.eu(reach, fair & goal)) & reach
        if fair == old:
            break
    checks["sys_goals"] = fair == aut.false
    if not checks["sys_goals"]:
        trace, loop = _lasso(lp, layers, fair, [u for _, u in js])
        return done(CounterFailure("sys_goals", "the system meets every system goal infinitely "
                                   "often against the strategy", trace, loop), reach)
    return done(None, reach)


def _overreach(lp: _Loop, relations: dict[str, Any], all_init: bool) -> str | None:
    """Why a relation reads a variable it may not read, or None (the ``support`` check)."""
    gr1 = lp.gr1
    state = [*lp.env, *lp.sys]
    env_p = [f"{v}'" for v in lp.env]
    may: dict[str, tuple[list[str], str]] = {
        "init": ([*lp.env, *(lp.sys if all_init else []), *lp.mem],
                 "the initial state (ALL_INIT: the environment picks it) and the memory"
                 if all_init else "the initial perception and the memory"),
        "move": ([*state, *lp.mem, *env_p],
                 "the current state, the memory and its next perception"),
        "update": ([*state, *lp.mem, *lp.primed],
                   "the current state, the memory, the step's next values and the next "
                   "memory"),
    }
    for name, u in relations.items():
        allowed, what = may[name]
        extra = sorted(_read_vars(lp.space, u) - set(allowed))
        if extra:
            shown = ", ".join(_shown(gr1, v) for v in extra)
            return (f"the relation {name} reads {shown}, which the environment cannot know "
                    f"when it chooses; {name} may read only {what} "
                    f"({', '.join(_shown(gr1, v) for v in allowed)})")
    return None


def _read_vars(sp: Any, u: Any) -> set[str]:
    """The variables (``x`` or ``x'``) whose bits `u` depends on."""
    sp.sync()
    owner = {b: n for v in sp.vars.values()
             for bits, n in ((v.bits, v.name), (v.pbits, f"{v.name}'")) for b in bits}
    return {owner[b] for b in sp.support(u)}


def _shown(gr1: GR1Spec, var: str) -> str:
    base, primed = (var[:-1], "'") if var.endswith("'") else (var, "")
    return gr1.label(base) + primed


def _lasso(lp: _Loop, layers: list[Any], within: Any,
           goals: list[Any]) -> tuple[list[dict[str, Any]], int]:
    """A prefix into `within` and a cycle inside it through every goal."""
    prefix = lp.trace_to(layers, within)
    start = prefix[-1]
    for _ in range(64):
        cycle = [start]
        cur = start
        for g in goals:
            seg = lp.path(lp.cube(cur), within & g, within)
            assert seg is not None
            cycle += seg[1:]
            cur = cycle[-1]
        back = lp.path(lp.cube(cur), lp.cube(start), within)
        if back is not None:
            cycle += back[1:-1]
            return prefix[:-1] + cycle, len(prefix) - 1
        prefix = prefix + cycle[1:]
        start = cur
    raise AssertionError("no cycle found")  # pragma: no cover


def format_failure(gr1: GR1Spec, fail: CounterFailure) -> str:
    """The failure as a step table in the spec's terms (a lasso's loop start marked *)."""
    from incsym.columns import columns
    from incsym.synth.controller import step_header, step_row

    lines = [f"{fail.check}: {fail.message}"]
    if fail.trace:
        rows = [step_header(gr1)]
        for i, st in enumerate(fail.trace):
            mark = "*" if fail.loop_start is not None and i == fail.loop_start else ""
            rows.append(step_row(gr1, f"{i}{mark}", st))
        lines += columns(rows)
    if fail.loop_start is not None:
        lines.append(f"(steps {fail.loop_start}* .. {len(fail.trace) - 1} repeat forever: back "
                     f"to step {fail.loop_start})")
    return "\n".join(lines) + "\n"
