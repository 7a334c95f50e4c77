"""Check a saved controller against the spec, independently of the solver.

Nothing here uses a game solver's fixpoints (neither incsym.synth.fixpoints
nor omega.symbolic.fixpoint or omega.games.gr1) or incsym's solver
(`synth.initial` included: the initial-condition rules are stated again in
`_unanswered`): the closed loop of the environment assumptions and the
controller relation is built from the spec's own BDDs, and checked with this
module's own image computations and fixpoints. From the symbolic core
(incsym.symbolic) it takes only the encoding: cubes, picks, counts,
quantification and renaming of bits.

- init: every initial perception admitted by env_init has an initial answer,
  and every initial answer satisfies sys_init;
- safety: every reachable step on which the environment keeps its safety
  assumption satisfies the system safety guarantees (with plus_one=True, also
  steps on which it does not);
- no dead end: from every reachable state, every admissible perception has
  an answer;
- liveness: no reachable fair cycle (every env_prog infinitely often) avoids
  a sys_prog goal forever (Emerson-Lei fair-state fixpoint per goal).

A failure comes with a concrete trace (or a lasso for liveness) in the spec's
terms.

References: Emerson and Lei, "Efficient model checking in fragments of the
propositional mu-calculus", LICS 1986; Bloem et al., JCSS 2012.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from incsym.synth.controller import Controller, State
from incsym.synth.game import GOAL


@dataclass
class Counterexample:
    """A trace from an initial state; `cycle_start` marks a lasso's loop."""

    kind: str  # init | safety | dead_end | liveness
    message: str
    trace: list[State] = field(default_factory=list)
    cycle_start: int | None = None
    violated: list[str] = field(default_factory=list)
    next_env: dict[str, int] | None = None  # the perception that is not answered / violates
    glitch_steps: list[int] = field(default_factory=list)  # steps whose perception broke ρe


@dataclass
class VerifyReport:
    """Outcome of `verify`."""

    ok: bool
    checks: dict[str, bool]
    counterexample: Counterexample | None
    reachable_states: int
    seconds: float
    resilience: int = 0  # the glitches the environment had (`verify.resilience`)


class _Loop:
    """The closed loop over env vars, sys vars and the controller's goal counter."""

    def __init__(self, ctrl: Controller, impl: Any, init: Any) -> None:
        self.ctrl = ctrl
        self.aut = ctrl.aut
        self.sp = ctrl.game.space
        self.impl = impl
        self.init_c = init
        gr1 = ctrl.gr1
        self.env = list(gr1.env_vars)
        self.sys = list(gr1.sys_vars)
        self.mem = [*self.sys, GOAL]
        self.names = [*self.env, *self.mem]
        self.primed = [f"{v}'" for v in self.names]
        self.env_p = [f"{v}'" for v in self.env]
        self.mem_p = [f"{v}'" for v in self.mem]
        aut = self.aut
        self.false = self.sp.false
        self.env_init = aut.init["env"]
        self.sys_init = aut.init["sys"]
        self.env_act = aut.action["env"]
        self.sys_act = aut.action["sys"]
        self.trans = self.env_act & impl

    # image and preimage over the closed loop
    def post(self, s: Any) -> Any:
        sp = self.sp
        return sp.unprime(sp.and_exist(s, self.trans, self.names), self.names)

    def pre(self, s: Any) -> Any:
        sp = self.sp
        return sp.and_exist(self.trans, sp.prime(s, self.names), self.primed)

    def pick(self, u: Any) -> State:
        d = self.sp.pick(u, self.names)
        assert d is not None
        return d

    def cube(self, st: State) -> Any:
        return self.sp.cube(st)

    def reachable_layers(self, start: Any, within: Any | None = None) -> list[Any]:
        layers = [start]
        seen = start
        while True:
            nxt = self.post(layers[-1]) & ~seen
            if within is not None:
                nxt &= within
            if nxt == self.false:
                return layers
            layers.append(nxt)
            seen |= nxt

    def path(self, src: Any, target: Any, within: Any, min_steps: int = 0) -> list[State] | None:
        """A shortest concrete path from state set `src` into `target`, inside `within`."""
        false = self.false
        layers = [src]
        seen = src
        k = 0
        while True:
            hit = layers[-1] & target
            if k >= min_steps and hit != false:
                break
            nxt = self.post(layers[-1]) & within
            nxt = nxt & ~seen if k >= min_steps else nxt
            if nxt == false:
                return None
            layers.append(nxt)
            seen |= nxt
            k += 1
        cur = self.pick(hit)
        out = [cur]
        for layer in reversed(layers[:-1]):
            cand = layer & self.pre(self.cube(cur))
            cur = self.pick(cand)
            out.append(cur)
        out.reverse()
        return out


def verify(ctrl: Controller, resilience: int | None = None) -> VerifyReport:
    """Verify `ctrl` (its strategy relation and initial relation) against its spec.

    With `resilience` K (default: the controller's own), the environment may
    break its safety assumption K times (`incsym.verify.resilience`).
    """
    k = ctrl.gr1.resilience if resilience is None else resilience
    if k or ctrl.gr1.resilience:
        return verify_glitches(ctrl, k)
    t0 = time.perf_counter()
    lp = _Loop(ctrl, ctrl.impl, ctrl.init)
    sp = lp.sp
    checks: dict[str, bool] = {}

    def done(cex: Counterexample | None, reach: Any = None) -> VerifyReport:
        return VerifyReport(cex is None, checks, cex, _count(lp, reach),
                            time.perf_counter() - t0)

    # --- init ------------------------------------------------------------
    no_answer = sp.exist(lp.mem, _unanswered(lp))
    checks["init_answer"] = no_answer == sp.false
    if checks["init_answer"] and ctrl.gr1.settings.qinit == "\\E \\A":
        # one initial answer must serve every admissible initial perception
        common = sp.exist(lp.mem, sp.forall(lp.env, ~lp.env_init | lp.init_c))
        checks["init_answer"] = common != sp.false
        if not checks["init_answer"]:
            return done(Counterexample("init", "qinit '\\E \\A' asks for one initial answer "
                                       "for every initial perception, and the controller has "
                                       "none", [], None, [], None))
    if not checks["init_answer"]:
        env = {k: v for k, v in lp.pick(no_answer).items() if k in lp.env}
        return done(Counterexample("init", f"no initial answer to the admissible initial "
                                   f"perception {ctrl.show(env)}", [], None, [], env))
    init = lp.env_init & lp.init_c
    bad_init = init & ~lp.sys_init
    checks["init_guarantee"] = bad_init == sp.false
    if not checks["init_guarantee"]:
        st = lp.pick(bad_init)
        return done(Counterexample("init", f"initial state {ctrl.show(st)} violates sys_init",
                                   [st], None, ctrl.game.broken("sys_init", st)))
    layers = lp.reachable_layers(init)
    reach = sp.false
    for layer in layers:
        reach |= layer
    # --- safety ------------------------------------------------------------
    if ctrl.gr1.settings.plus_one:
        bad_step = reach & lp.impl & ~lp.sys_act
    else:
        bad_step = reach & lp.env_act & lp.impl & ~lp.sys_act
    checks["safety"] = bad_step == sp.false
    if not checks["safety"]:
        src = sp.exist(lp.primed, bad_step)
        trace = _trace_to(lp, layers, src)
        last = trace[-1]
        step = bad_step & lp.cube(last)
        d = sp.pick(step, lp.primed)
        assert d is not None
        nxt = {k[:-1]: v for k, v in d.items() if k.endswith("'")}
        trace.append(_typed(lp, nxt))
        viol = ctrl.game.broken("sys_safety", last, trace[-1])
        return done(Counterexample("safety", f"the controller breaks the guarantee "
                                   f"{viol[0] if viol else 'sys_safety'} at step "
                                   f"{len(trace) - 1}", trace, None, viol), reach)
    # --- dead ends --------------------------------------------------------
    answered = sp.exist(lp.mem_p, lp.impl)
    dead = reach & sp.exist(lp.env_p, lp.env_act & ~answered)
    checks["no_dead_end"] = dead == sp.false
    if not checks["no_dead_end"]:
        trace = _trace_to(lp, layers, dead)
        last = trace[-1]
        u = lp.cube(last) & lp.env_act & ~answered
        d = sp.pick(u, lp.env_p)
        assert d is not None
        env = {k[:-1]: int(v) for k, v in d.items() if k.endswith("'")}
        return done(Counterexample("dead_end", f"after step {len(trace) - 1} the controller "
                                   f"has no answer to the admissible perception "
                                   f"{ctrl.show(env)}", trace, None, [], env), reach)
    # --- liveness ---------------------------------------------------------
    env_goals = [u for _, u in ctrl.game.of_part("env_prog")] or [sp.true]
    sys_goals = [(t, u) for t, u in ctrl.game.of_part("sys_prog")]
    checks["liveness"] = True
    for tagged, goal in sys_goals:
        avoid = reach & ~goal
        fair = _fair_states(lp, avoid, env_goals)
        if fair != sp.false:
            checks["liveness"] = False
            trace, start = _lasso(lp, layers, fair, env_goals)
            return done(Counterexample(
                "liveness", f"a play that satisfies every environment liveness assumption "
                f"but never again meets the guarantee {tagged.origin}", trace, start,
                [str(tagged.origin)]), reach)
    return done(None, reach)


def verify_glitches(ctrl: Controller, k: int) -> VerifyReport:
    """Verify `ctrl` against its spec when the environment may glitch `k` times:
    its relations copied into the checker game of `incsym.verify.resilience`
    (the checker's own glitch counter), then `verify` there."""
    from incsym.synth import bddio
    from incsym.synth.game import build_game
    from incsym.translate.resilience import GLITCH
    from incsym.verify.resilience import COUNTER, checker_spec

    mem = {GLITCH: (0, ctrl.resilience)} if ctrl.resilience else {}
    game = build_game(checker_spec(ctrl.gr1, k, mem))
    lo, hi = ctrl.aut.vars[GOAL]["dom"]
    if tuple(game.aut.vars[GOAL]["dom"]) != (lo, hi):
        raise AssertionError("the controller's goal counter differs from its spec's")
    table = bddio.dump({"impl": ctrl.impl, "init": ctrl.init})
    roots = bddio.load(table, game.aut.bdd)
    game.aut.varlist["impl"] = [*game.gr1.sys_vars, GOAL]
    game.aut.prime_varlists()
    copy = Controller(game, roots["impl"], roots["init"], ctrl.source)
    report = verify(copy, resilience=0)
    cex = report.counterexample
    if cex is not None:
        cex.glitch_steps = [i for i in range(1, len(cex.trace))
                            if cex.trace[i].get(COUNTER, 0) > cex.trace[i - 1].get(COUNTER, 0)]
        for st in cex.trace:
            st.pop(COUNTER, None)
        if cex.next_env is not None:
            cex.next_env.pop(COUNTER, None)
    report.resilience = k
    return report


def _unanswered(lp: _Loop) -> Any:
    """Initial situations the controller's initial relation does not answer.

    The spec's initial-condition rule, stated here apart from the solver's
    `incsym.synth.initial` (this check shares no solver code): for ``qinit``
    and gr1c's default, every perception x with θe (gr1c: that admits a θs
    state) needs an initial answer; under gr1c's ALL_INIT every state of
    θe ∧ θs must be a start (the environment picks it whole).
    """
    gr1, sp = lp.ctrl.gr1, lp.sp
    if gr1.init_rule == "gr1c_all_init":  # auxiliary variables are memory, not state
        state = [v for v in lp.sys if not gr1.variables[v].aux]
        extra = [v for v in lp.mem if v not in state]
        return lp.env_init & lp.sys_init & ~sp.exist(extra, lp.init_c)
    must = lp.env_init
    if gr1.init_rule == "gr1c":
        must = sp.exist(lp.sys, lp.env_init & lp.sys_init)
    return must & ~sp.exist(lp.mem, lp.init_c)


def _count(lp: _Loop, u: Any) -> int:
    if u is None:
        return 0
    return lp.sp.count(u, lp.names)


def _typed(lp: _Loop, d: dict[str, Any]) -> State:
    return {k: (bool(v) if lp.sp.var(k).kind == "bool" else int(v)) for k, v in d.items()}


def _trace_to(lp: _Loop, layers: list[Any], target: Any) -> list[State]:
    """A concrete trace from an initial state to a state of `target`."""
    for k, layer in enumerate(layers):
        hit = layer & target
        if hit != lp.false:
            cur = lp.pick(hit)
            out = [cur]
            for prev in reversed(layers[:k]):
                cur = lp.pick(prev & lp.pre(lp.cube(cur)))
                out.append(cur)
            out.reverse()
            return out
    raise AssertionError("target not reachable")


def _fair_states(lp: _Loop, within: Any, goals: list[Any]) -> Any:
    """Emerson-Lei: states of `within` on an infinite path inside it visiting every goal."""
    z = within
    while True:
        zold = z
        for g in goals:
            # E[within U (z & g)] then one step: EX of it
            target = z & g
            y = target
            while True:
                ynew = y | (within & lp.pre(y))
                if ynew == y:
                    break
                y = ynew
            z &= lp.pre(y)
            z &= within
        if z == zold:
            return z


def _lasso(lp: _Loop, layers: list[Any], fair: Any,
           goals: list[Any]) -> tuple[list[State], int]:
    """A prefix to a fair state and a cycle inside `fair` through every goal."""
    prefix = _trace_to(lp, layers, fair)
    start = prefix[-1]
    for _ in range(64):
        cycle: list[State] = [start]
        cur = start
        for g in goals:
            seg = lp.path(lp.cube(cur), fair & g, fair, min_steps=1)
            assert seg is not None, "fair states reach every goal"
            cycle += seg[1:]
            cur = cycle[-1]
        back = lp.path(lp.cube(cur), lp.cube(start), fair, min_steps=1)
        if back is not None:
            cycle += back[1:-1]  # the loop closes back to `start`; do not repeat it
            trace = prefix[:-1] + cycle
            return trace, len(prefix) - 1
        # `start` is not on a fair cycle: continue from where we arrived
        prefix = prefix + cycle[1:]
        start = cur
    raise AssertionError("no fair cycle found")  # pragma: no cover


def format_counterexample(ctrl: Controller, cex: Counterexample) -> str:
    """The counterexample as a step table in the spec's terms."""
    from incsym.columns import columns
    from incsym.synth.controller import step_header, step_row

    gr1 = ctrl.gr1
    rows = [step_header(gr1)]
    for i, st in enumerate(cex.trace):
        mark = "*" if cex.cycle_start is not None and i == cex.cycle_start else ""
        mark += "!" if i in cex.glitch_steps else ""
        rows.append(step_row(gr1, f"{i}{mark}", st))
    if cex.next_env is not None:
        rows.append([*step_row(gr1, "next", cex.next_env)[:-1], "(no answer)"])
    lines = columns(rows)
    if cex.cycle_start is not None:
        lines.append(f"(steps {cex.cycle_start}* .. {len(cex.trace) - 1} repeat forever: "
                     f"back to step {cex.cycle_start})")
    if cex.glitch_steps:
        lines.append("(! marks a glitch: a perception that breaks env_safety, "
                     f"{len(cex.glitch_steps)} in this trace)")
    for v in cex.violated:
        lines.append(f"violated: {v}")
    return "\n".join(lines) + "\n"
