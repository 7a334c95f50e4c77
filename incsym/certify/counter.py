"""An environment counter-strategy for an unrealizable spec, kept symbolic.

The system loses from every state outside its winning region W (the native engine's
solution). There the environment wins the dual game

    (∧_i GF Je_i) ∧ (∨_j FG ¬Js_j)   or the system breaks θs / ρs,

and this module builds a strategy for it from the dual fixpoint (the
counter-strategy of slugs' ``--counterStrategy`` and of Könighofer, Hofferek
and Bloem, computed state-based):

    Z_0 = ∅,   Z_k = ∨_j Y_kj,   Y_kj = νY. ∧_i μX. B_k ∨ (¬Js_j ∧ ((Je_i ∧ EPre Y) ∨ EPre X))
    B_k = Z_(k-1) ∨ EPre Z_(k-1),   EPre T = ∃x'. ρe ∧ ∀y'. (ρs → T')

up to the first K with Z_K = Z_(K-1); Z_K is the complement of W. The
strategy's memory is a mode (k, j, i): play inside Y_kj keeping the system
goal Js_j false while reaching the environment goals Je_i in turn, or drop
to Z_(k-1). In mode (k, j, i) at a state s (memory ``_ck``, ``_cj``, ``_ci``):

- if s is in Z_(k-1) (reached a lower rank), the mode becomes (r, j', i),
  r the least rank with s in Z_r and j' the first goal with s in Y_rj';
- in EPre Z_(k-1): move into Z_(k-1) (or to a step the system cannot answer);
- where Je_i holds and EPre Y_kj: move into Y_kj and pursue goal i+1;
- in layer t of μX: move into layer t-1.

The environment only ever picks perceptions its safety assumption allows.
Every play then either ends in a system violation or stays in one mode for
ever, where Js_j is false at every step and each Je_i holds infinitely often.
`incsym.verify.counter` checks exactly this, independently of this module.

References: Bloem et al., JCSS 2012 (GR(1)); Könighofer, Hofferek, Bloem,
"Debugging formal specifications", STTT 2013 (counterstrategies); slugs'
``extensionCounterstrategy.hpp``; Maoz, Ringert, "Spectra", STTT 2021.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from incsym.errors import IncsymError
from incsym.synth.fixpoints import solve
from incsym.synth.game import Game, build_game
from incsym.translate.gr1 import GR1Spec

MEMORY = ("_ck", "_cj", "_ci")  # rank, avoided system goal, pursued environment goal


class CertificateUnavailable(IncsymError):
    """The spec's semantics have no counter-strategy of this kind (exit 2)."""


@dataclass
class CounterStrategy:
    """A symbolic environment strategy: initial choices, moves and memory updates.

    - `init`: over x and the memory (for ALL_INIT over x, y and the memory):
      the environment's initial choices;
    - `move`: over x, y, memory and x': the perceptions it may pick next;
    - `update`: over x, y, memory and memory' (it may also read x', y'):
      the memory after the step;
    - `empty_init`: gr1c's ALL_INIT with no initial state at all, which is
      unrealizable by itself (then `init` is false).
    """

    game: Game
    init: Any
    move: Any
    update: Any
    memory: dict[str, tuple[int, int]]
    empty_init: bool = False
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def gr1(self) -> GR1Spec:
        return self.game.gr1


def supported(gr1: GR1Spec) -> str:
    """Why `gr1` has no counter-strategy of this kind, or "" if it has one."""
    s = gr1.settings
    if s.moore or s.plus_one:
        return ("counter-strategies are computed for the Mealy game in which the system wins "
                f"once the environment breaks its safety (moore=False, plus_one=False); this "
                f"spec has moore={s.moore}, plus_one={s.plus_one}")
    if gr1.init_rule == "qinit" and s.qinit != "\\A \\E":
        return f"counter-strategies are computed for qinit '\\A \\E'; this spec has '{s.qinit}'"
    return ""


def _fresh(aut: Any, name: str) -> str:
    """`name`, or `name_<n>` if the spec already has a variable of that name."""
    out, n = name, 0
    while out in aut.vars:
        n += 1
        out = f"{name}_{n}"
    return out


def declare_memory(aut: Any, memory: dict[str, tuple[int, int]]) -> None:
    """Declare the counter-strategy's memory variables (and their primes) in `aut`."""
    missing = {v: r for v, r in memory.items() if v not in aut.vars}
    if missing:
        aut.declare_variables(**missing)


def counter_strategy(gr1: GR1Spec) -> CounterStrategy:
    """The environment's winning strategy for an unrealizable `gr1` (see the module doc)."""
    why = supported(gr1)
    if why:
        raise CertificateUnavailable(why)
    t0 = time.perf_counter()
    game = build_game(gr1)
    sol = solve(game)
    if sol.realizable:
        raise IncsymError(f"{gr1.name}: realizable; there is no counter-strategy")
    aut = game.aut
    sp = game.space  # the symbolic core: every operation below on the bits directly
    env, sys = list(gr1.env_vars), list(gr1.sys_vars)
    names = [*env, *sys]
    env_p = [f"{v}'" for v in env]
    sys_p = [f"{v}'" for v in sys]
    rho_e, rho_s = aut.action["env"], aut.action["sys"]
    je = [u for _, u in game.of_part("env_prog")] or [aut.true]
    js = [u for _, u in game.of_part("sys_prog")] or [aut.true]
    theta_e, theta_s = aut.init["env"], aut.init["sys"]

    def force(target: Any) -> Any:  # over s, x': env moves after which every legal y' hits T
        return rho_e & sp.forall(sys_p, ~rho_s | sp.prime(target, names))

    def epre(target: Any) -> Any:
        return sp.exist(env_p, force(target))

    # --- the dual fixpoint with every layer kept ----------------------------
    zs = [aut.false]
    ys: list[list[Any]] = []  # ys[k-1][j] = Y_kj
    xs: list[list[list[list[Any]]]] = []  # xs[k-1][j][i] = layers X_0 = B_k, X_1, ...
    while True:
        z_prev = zs[-1]
        base = z_prev | epre(z_prev)
        yk, xk = [], []
        for goal in js:
            y = aut.true
            while True:
                layers_i = []
                y_new = aut.true
                for g_env in je:
                    reach_goal = ~goal & g_env & epre(y)
                    layers = [base]
                    while True:
                        nxt = base | (~goal & (reach_goal | epre(layers[-1])))
                        nxt |= layers[-1]
                        if nxt == layers[-1]:
                            break
                        layers.append(nxt)
                    layers_i.append(layers)
                    y_new &= layers[-1]
                if y_new == y:
                    break
                y = y_new
            yk.append(y)
            xk.append(layers_i)
        z = aut.false
        for y in yk:
            z |= y
        if z == z_prev:
            break
        zs.append(z)
        ys.append(yk)
        xs.append(xk)
    K = len(zs) - 1  # zs[K] = Z_K, the environment's winning region
    if zs[K] != ~sol.win:
        raise AssertionError("the dual fixpoint does not match the complement of the winning "
                             "region")
    nj, ni = len(js), len(je)
    ck, cj, ci = (_fresh(aut, name) for name in MEMORY)
    memory = {ck: (1, K + 1), cj: (0, nj - 1), ci: (0, ni - 1)}
    declare_memory(aut, memory)

    def mode(k: int, j: int, i: int, primed: bool = False) -> Any:
        return (sp.cmp(ck, "=", k, primed) & sp.cmp(cj, "=", j, primed)
                & sp.cmp(ci, "=", i, primed))

    move, update = aut.false, aut.false
    for k in range(1, K + 1):
        below = zs[k - 1]
        rank = zs[k] & ~below
        taken = aut.false
        for j in range(nj):
            y = ys[k - 1][j]
            chosen = rank & y & ~taken
            taken |= y
            escape = epre(below) & ~below
            for i in range(ni):
                layers = xs[k - 1][j][i]
                keep = mode(k, j, i) & ~below
                rechoose = sp.cmp(ck, ">=", k + 1) & sp.cmp(ci, "=", i) & chosen
                cond = keep | rechoose
                goal_reached = ~js[j] & je[i] & epre(y) & ~layers[0]
                act = escape & force(below)
                act |= goal_reached & force(y)
                for t in range(1, len(layers)):
                    region = layers[t] & ~layers[t - 1] & ~goal_reached
                    act |= region & force(layers[t - 1])
                nxt = ((goal_reached & mode(k, j, (i + 1) % ni, True)) |
                       (~goal_reached & mode(k, j, i, True)))
                move |= cond & act
                update |= cond & nxt
    start = mode(K + 1, 0, 0)
    empty = False
    if gr1.init_rule == "gr1c_all_init":
        both = theta_e & theta_s
        empty = both == aut.false
        init = both & zs[K] & start
    else:
        init = theta_e & sp.forall(sys, ~theta_s | zs[K])
        if gr1.init_rule == "gr1c":
            init &= sp.exist(sys, theta_s)
        init &= start
    stats = {"ranks": K, "modes": K * nj * ni, "seconds": time.perf_counter() - t0,
             "nodes": int((move | update | init).dag_size)}
    return CounterStrategy(game, init, move, update, memory, empty, stats)
