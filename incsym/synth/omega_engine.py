"""Solve the GR(1) game with omega (dd.cudd backend) and build a symbolic controller.

References: Bloem et al., "Synthesis of Reactive(1) Designs", JCSS 2012;
omega.games.gr1 (solve_streett_game, make_streett_transducer).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from incsym.quiet import silenced
from incsym.translate.formula import to_bdd
from incsym.translate.gr1 import GR1Spec, Tagged

GOAL = "_goal"

# dd.cudd asserts, in the BDD manager's destructor, that no node is still
# referenced. When Python's cycle collector frees a manager together with the
# Functions that point at it, the order is arbitrary and the assertion fires
# ("Still N nodes referenced upon shutdown"). Managers are therefore kept alive
# for the life of the process; a CLI run builds only a few.
_KEEP_ALIVE: list[Any] = []


@dataclass
class Game:
    """An omega automaton for a GR1Spec plus one BDD per tagged conjunct."""

    gr1: GR1Spec
    aut: Any
    conjuncts: list[tuple[Tagged, Any]] = field(default_factory=list)
    build_seconds: float = 0.0

    def of_part(self, part: str) -> list[tuple[Tagged, Any]]:
        return [(t, u) for t, u in self.conjuncts if t.part == part]

    def broken(self, part: str, now: dict[str, Any],
               nxt: dict[str, Any] | None = None) -> list[str]:
        """Origins of the `part` conjuncts that `now` (and primed `nxt`) falsify.

        Controller memory (names starting with "_") is ignored.
        """
        vals = {k: v for k, v in now.items() if not k.startswith("_")}
        if nxt is not None:
            vals.update({f"{k}'": v for k, v in nxt.items() if not k.startswith("_")})
        aut = self.aut
        return [str(t.origin) for t, u in self.of_part(part) if aut.let(vals, u) == aut.false]


def build_game(gr1: GR1Spec) -> Game:
    """Declare variables and build init/action/win BDDs, one BDD per conjunct."""
    t0 = time.perf_counter()
    with silenced():
        from omega.symbolic import temporal as trl

        aut = trl.Automaton()
    _KEEP_ALIVE.append(aut)
    decl: dict[str, Any] = {}
    for name, info in gr1.variables.items():
        decl[name] = "bool" if info.kind == "bool" else (info.lo, info.hi)
    aut.declare_variables(**decl)
    aut.varlist["env"] = gr1.env_vars
    aut.varlist["sys"] = gr1.sys_vars
    cache: dict[Any, Any] = {}
    conjuncts: list[tuple[Tagged, Any]] = []
    for t in gr1.formulas:
        conjuncts.append((t, to_bdd(t.formula, aut, cache)))

    def conj_of(part: str) -> Any:
        items = [u for t, u in conjuncts if t.part == part]
        out = aut.true
        for u in items:
            out &= u
        return out

    aut.init["env"] = conj_of("env_init")
    aut.init["sys"] = conj_of("sys_init")
    aut.action["env"] = conj_of("env_safety")
    aut.action["sys"] = conj_of("sys_safety")
    env_prog = [u for t, u in conjuncts if t.part == "env_prog"]
    sys_prog = [u for t, u in conjuncts if t.part == "sys_prog"]
    aut.win["<>[]"] = [~u for u in env_prog] if env_prog else [aut.false]
    aut.win["[]<>"] = sys_prog if sys_prog else [aut.true]
    aut.moore = gr1.settings.moore
    aut.plus_one = gr1.settings.plus_one
    aut.qinit = gr1.settings.qinit
    with silenced():
        aut.build()
    return Game(gr1, aut, conjuncts, time.perf_counter() - t0)


@dataclass
class Solution:
    """Outcome of solving: realizability, winning set and timings."""

    realizable: bool
    win: Any
    iterates: tuple[Any, Any] | None
    solve_seconds: float


def solve(game: Game) -> Solution:
    """Compute the winning set and decide realizability (initial condition included)."""
    from omega.games import gr1 as ogr1

    from incsym.synth import initial

    aut = game.aut
    t0 = time.perf_counter()
    with silenced():
        z, yij, xijk = ogr1.solve_streett_game(aut)
    ok = initial.realizable(game.gr1, aut, z)  # the spec's initial-condition rule
    return Solution(ok, z, (yij, xijk), time.perf_counter() - t0)


def make_transducer(game: Game, sol: Solution) -> float:
    """Add omega's strategy (`action['impl']`, `init['impl']`) to the automaton."""
    from omega.games import gr1 as ogr1

    assert sol.realizable and sol.iterates is not None
    t0 = time.perf_counter()
    from incsym.synth import initial

    yij, xijk = sol.iterates
    if initial.starts(game.gr1, game.aut, sol.win) == game.aut.false:
        initial.empty_transducer(game.aut, GOAL)  # realizable without any initial state
        return time.perf_counter() - t0
    with silenced(), initial.omega_transducer(game.gr1, game.aut, sol.win, GOAL):
        ogr1.make_streett_transducer(sol.win, yij, xijk, game.aut)
    return time.perf_counter() - t0


def is_realizable(gr1: GR1Spec) -> bool:
    """Decide realizability with incsym's own omega automaton."""
    return solve(build_game(gr1)).realizable
