"""The ``omega`` engine: omega.games.gr1's solver and strategy on incsym's game.

This is the reference implementation of the fixpoints that the default
``native`` engine (`incsym.synth.fixpoints`) repeats step for step; both work
on the same `Game` (`incsym.synth.game`), so their winning sets and strategy
relations are the same BDDs. omega's strategy construction parses a few
formulas about the goal counter, so the first call in a process pays for
omega's parser tables.

`Game`, `build_game`, `Solution` and `GOAL` are re-exported from
`incsym.synth.game`, where they live.

References: Bloem et al., "Synthesis of Reactive(1) Designs", JCSS 2012;
omega.games.gr1 (solve_streett_game, make_streett_transducer).
"""

from __future__ import annotations

import time
from typing import Any

from incsym.quiet import silenced
from incsym.synth.game import _KEEP_ALIVE, GOAL, Game, Solution, build_game
from incsym.translate.gr1 import GR1Spec

__all__ = ["GOAL", "_KEEP_ALIVE", "Game", "Solution", "build_game", "is_realizable",
           "make_transducer", "solve", "strategy"]


def _gr1() -> Any:
    """omega.games.gr1, imported quietly (omega's parser warns at import)."""
    with silenced():
        from omega.games import gr1 as ogr1
    return ogr1


def solve(game: Game) -> Solution:
    """Compute the winning set and decide realizability (initial condition included)."""
    from incsym.synth import initial

    ogr1 = _gr1()
    aut = game.aut
    t0 = time.perf_counter()
    with silenced():
        z, yij, xijk = ogr1.solve_streett_game(aut)
    ok = initial.realizable(game.gr1, aut, z)  # the spec's initial-condition rule
    return Solution(ok, z, (yij, xijk), time.perf_counter() - t0)


def make_transducer(game: Game, sol: Solution) -> float:
    """Add omega's strategy (`action['impl']`, `init['impl']`) to the automaton."""
    ogr1 = _gr1()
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


def strategy(game: Game, sol: Solution) -> tuple[Any, Any]:
    """omega's strategy relation and initial relation."""
    make_transducer(game, sol)
    return game.aut.action["impl"], game.aut.init["impl"]


def is_realizable(gr1: GR1Spec) -> bool:
    """Decide realizability with omega's solver on incsym's game."""
    return solve(build_game(gr1)).realizable
