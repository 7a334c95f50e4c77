"""incsym's own GR(1) solver and strategy on the symbolic core (the ``native`` engine).

The iteration is that of omega.games.gr1 (``solve_streett_game``,
``make_streett_transducer``), step for step, so the winning set, the iterates
and the strategy relation are the same BDDs as omega's; the difference is
that every operation goes to CUDD directly (precomputed bit lists and
renamings, relational products) instead of through omega's name-level layer
and its parser.

- `cpre(T)`: the controllable predecessor. Mealy: ``\\A x': \\E y'`` of
  ``env_action => (sys_action /\\ T')`` (``plus_one=False``) or
  ``sys_action /\\ (env_action => T')`` (``plus_one=True``); Moore swaps the
  quantifiers.
- `solve`: ``Z = nu Z. /\\_j mu Y. \\/_i nu X. (J_j /\\ cpre(Z)) \\/ cpre(Y)
  \\/ (~E_i /\\ cpre(X))`` with the recurrence goals ``J_j`` (sys_prog) and
  the persistence holds ``~E_i`` (negated env_prog), then the initial
  condition by ``qinit``.
- `strategy`: the relation ``rho_1 \\/ rho_2 \\/ rho_3`` over the goal counter
  ``_goal`` (switch goals; descend the basins of the attractor; stay in a
  hold) and the initial relation.

References: Bloem, Jobstmann, Piterman, Pnueli, Sa'ar, "Synthesis of
Reactive(1) Designs", JCSS 78(3), 2012, Sec. 4-5; omega.games.gr1.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from incsym.synth.game import GOAL, Game, Solution


class _Ops:
    """The game's quantifier prefixes and actions, computed once."""

    def __init__(self, game: Game) -> None:
        sp = game.space
        aut = game.aut
        self.sp = sp
        self.env = list(game.gr1.env_vars)
        self.sys = list(game.gr1.sys_vars)
        self.names = [*self.env, *self.sys]
        self.env_p = [f"{v}'" for v in self.env]
        self.sys_p = [f"{v}'" for v in self.sys]
        self.env_action = aut.action["env"]
        self.sys_action = aut.action["sys"]
        self.not_env = ~self.env_action
        self.moore = bool(aut.moore)
        self.plus_one = bool(aut.plus_one)
        # an assumption over the system's next values (a Mealy environment) needs
        # the general formula; otherwise \E y' can be pushed past env_action
        env_sup = sp.support(self.env_action)
        self.env_sees_sys_p = bool(env_sup & set(sp.bits(self.sys_p)))
        self.some_sys = sp.exist(self.sys_p, self.sys_action)

    def step(self, target: Any) -> Any:
        """``env_action => (sys_action /\\ target')`` (or its plus_one form)."""
        u = self.sp.prime(target, self.names)
        if self.plus_one:
            return (u | self.not_env) & self.sys_action
        return (u & self.sys_action) | self.not_env

    def cpre(self, target: Any) -> Any:
        sp = self.sp
        if self.moore or self.env_sees_sys_p:
            u = self.step(target)
            if self.moore:
                return sp.exist(self.sys_p, sp.forall(self.env_p, u))
            return sp.forall(self.env_p, sp.exist(self.sys_p, u))
        a = sp.and_exist(self.sys_action, sp.prime(target, self.names), self.sys_p)
        if self.plus_one:
            # \E y': sys /\ (~env \/ T') = (~env /\ \E y': sys) \/ \E y': sys /\ T'
            # (env does not depend on y'), then \A x'
            return sp.forall(self.env_p, (self.not_env & self.some_sys) | a)
        # \E y': (T' /\ sys) \/ ~env = a \/ ~env; \A x' of it is ~\E x': env /\ ~a
        return ~sp.and_exist(self.env_action, ~a, self.env_p)

    def controllable(self, target: Any) -> Any:
        """omega's ``_controllable_action``: the steps that keep `target` next."""
        u = self.step(target)
        if self.moore:
            u = self.sp.forall(self.env_p, u)
        return u


def _trap(ops: _Ops, safe: Any, unless: Any) -> Any:
    sp = ops.sp
    q = sp.true
    while True:
        qold = q
        q = (safe & ops.cpre(q)) | unless
        if q == qold:
            return q


def _attractor(ops: _Ops, goal: Any, holds: list[Any]) -> tuple[Any, list[Any], list[list[Any]]]:
    sp = ops.sp
    y = sp.false
    yj: list[Any] = []
    xjk: list[list[Any]] = []
    while True:
        yold = y
        unless = ops.cpre(y) | goal
        xk = []
        for safe in holds:
            x = _trap(ops, safe, unless)
            xk.append(x)
            y |= x
        yj.append(y)
        xjk.append(xk)
        if y == yold:
            return y, yj, xjk


def solve(game: Game) -> Solution:
    """The winning set and realizability (initial condition included)."""
    t0 = time.perf_counter()
    z, iterates = _solve(game, _Ops(game))
    ok = realizable_from(game, z)
    return Solution(ok, z, iterates, time.perf_counter() - t0)


def _solve(game: Game, ops: _Ops) -> tuple[Any, tuple[Any, Any]]:
    """The GR(1) fixpoint: the winning set and the iterates (`strategy` reads them)."""
    aut = game.aut
    sp = game.space
    goals = list(aut.win["[]<>"])
    holds = list(aut.win["<>[]"])
    z = sp.true
    yij: list[list[Any]] = []
    xijk: list[list[list[Any]]] = []
    while True:
        zold = z
        cox_z = ops.cpre(z)
        yij, xijk = [], []
        for goal in goals:
            y, yj, xjk = _attractor(ops, goal & cox_z, holds)
            z &= y
            yij.append(yj)
            xijk.append(xjk)
        if z == zold:
            break
    return z, (yij, xijk)


def _init_form(game: Game, win: Any) -> Any:
    aut = game.aut
    sys_init, env_init = aut.init["sys"], aut.init["env"]
    if aut.plus_one:
        return sys_init & (win | ~env_init)
    return (sys_init & win) | ~env_init


def realizable_from(game: Game, win: Any) -> bool:
    """Whether the initial condition holds for the winning set `win`: by qinit
    (omega's rule), or by the spec's gr1c rule (`incsym.synth.initial`)."""
    if game.gr1.init_rule != "qinit":
        from incsym.synth import initial

        return initial.realizable(game.gr1, game.aut, win)
    aut = game.aut
    sp = game.space
    env, sys = list(game.gr1.env_vars), list(game.gr1.sys_vars)
    init = _init_form(game, win)
    q = aut.qinit
    if q == "\\A \\A":
        return bool((win | ~aut.init["env"]) == sp.true)
    if q == "\\E \\E":
        return bool(sp.exist([*env, *sys], win & aut.init["sys"]) == sp.true)
    if q == "\\A \\E":
        return bool(sp.forall(env, sp.exist(sys, init)) == sp.true)
    if q == "\\E \\A":
        return bool(sp.exist(sys, sp.forall(env, init)) == sp.true)
    raise ValueError(f'unknown qinit "{q}"')


def strategy(game: Game, sol: Solution) -> tuple[Any, Any]:
    """The strategy relation over x, y, _goal and primes, and the initial relation."""
    from incsym.synth import initial

    assert sol.realizable and sol.iterates is not None
    ops = _Ops(game)
    aut = game.aut
    sp = game.space
    first = initial.starts(game.gr1, aut, sol.win)
    if first == sp.false:  # realizable without any initial state: an empty controller
        initial.empty_transducer(aut, GOAL)
        return aut.action["impl"], aut.init["impl"]
    yij, xijk = sol.iterates
    z = sol.win
    goals = list(aut.win["[]<>"])
    holds = list(aut.win["<>[]"])
    n = len(goals)

    def count(i: int, j: int) -> Any:
        return sp.cmp(GOAL, "=", i) & sp.cmp(GOAL, "=", j, True)

    rho_1 = sp.false
    for i, goal in enumerate(goals):
        rho_1 |= count(i, (i + 1) % n) & goal
    rho_1 &= ops.controllable(z)
    rho_2 = sp.false
    for i, yj in enumerate(yij):
        rho_2j = sp.false
        basin = yj[0]
        for y in yj[1:]:
            rho_2j |= (y & ~basin) & ops.controllable(basin)
            basin |= y
        rho_2 |= rho_2j & count(i, i)
    rho_3 = sp.false
    for i, xjk in enumerate(xijk):
        rho_3j = sp.false
        used = sp.false
        for xk in xjk:
            for x, hold in zip(xk, holds, strict=True):
                stay = x & ~used
                used |= x
                rho_3j |= (stay & ops.controllable(x)) & hold
        rho_3 |= rho_3j & count(i, i)
    u = (rho_1 | rho_2) | rho_3
    u &= sp.cmp(GOAL, ">=", 0) & sp.cmp(GOAL, "<=", n - 1)
    if not aut.plus_one:
        u |= ~aut.action["env"]
        if aut.moore:
            u = sp.forall(ops.env_p, u)
    assert u != sp.false
    form = _init_form(game, z)
    q = aut.qinit
    if game.gr1.init_rule != "qinit":  # gr1c's rules: start anywhere `starts` allows
        init = first
    elif q == "\\A \\A":
        init = sp.true
    elif q == "\\E \\E":
        init = z & aut.init["sys"]
    elif q == "\\A \\E":
        init = form
    elif q == "\\E \\A":
        init = sp.forall(list(game.gr1.env_vars), form)
    else:
        raise ValueError(f'unknown qinit "{q}"')
    assert init != sp.false
    init &= sp.cmp(GOAL, "=", 0)
    aut.action["impl"] = u
    aut.init["impl"] = init
    aut.varlist["impl"] = [*game.gr1.sys_vars, GOAL]
    aut.prime_varlists()
    return u, init


# --- the K-resilient game, layer by layer (docs/semantics.md, section 14) ---------
class _LayerOps(_Ops):
    """`_Ops` of one layer: every next state must also lie in `safe`."""

    def __init__(self, game: Game, safe: Any) -> None:
        super().__init__(game)
        sp = self.sp
        self.sys_action = self.sys_action & sp.prime(safe, self.names)
        self.some_sys = sp.exist(self.sys_p, self.sys_action)


@dataclass
class GlitchLayer:
    """The winning set of the spec's states with `left` glitches still to come."""

    left: int
    win: Any
    realizable: bool
    seconds: float


def glitch_layers(game: Game, most: int, kinds: tuple[str, ...] = ()) -> list[GlitchLayer]:
    """The winning sets V_0 ⊇ V_1 ⊇ ... of the resilient game, by glitches left.

    `game` is the spec without a glitch counter, `kinds` the `GLITCH_KINDS` a
    glitch may break (empty: every kind). V_0 is its GR(1) winning set;
    V_r is that of the same game in which every state the play visits must
    also answer each glitch (a perception keeping the essential env_safety
    conjuncts and breaking another) legally into V_(r-1):

        Safe_r = ∀x'. ∃y'. (ρess ∧ ¬ρsoft) → (ρs ∧ V_(r-1)'),
        V_r = Safe_r ∧ (the GR(1) fixpoint with ρs ∧ Safe_r' for ρs).

    The spec is K-resilient iff its initial condition holds for V_K. The list
    stops at `most`, at the first unrealizable layer, or at the first layer
    equal to the one before (then every later one equals it too: the spec is
    K-resilient for every K).
    """
    from incsym.translate.resilience import essential

    assert not game.aut.moore, "the resilient game is a Mealy game"
    sp = game.space
    ops = _Ops(game)
    soft = sp.conj([u for t, u in game.of_part("env_safety") if not essential(t, kinds)])
    ess = sp.conj([u for t, u in game.of_part("env_safety") if essential(t, kinds)])
    glitch = ess & ~soft
    t0 = time.perf_counter()
    win, _ = _solve(game, ops)
    out = [GlitchLayer(0, win, realizable_from(game, win), time.perf_counter() - t0)]
    while out[-1].realizable and out[-1].left < most:
        t0 = time.perf_counter()
        prev = out[-1].win
        answer = ops.sys_action & sp.prime(prev, ops.names)
        safe = sp.forall(ops.env_p, sp.exist(ops.sys_p, ~glitch | answer))
        z, _ = _solve(game, _LayerOps(game, safe))
        win = z & safe
        out.append(GlitchLayer(out[-1].left + 1, win, realizable_from(game, win),
                               time.perf_counter() - t0))
        if win == prev:
            break
    return out
