"""The engines behind `incsym synth --engine`: one interface, one registry.

An `Engine` decides realizability and, if it can, also solves a `Game` and
extracts a strategy (the relation a `Controller` steps):

- ``native`` (default): incsym's own GR(1) fixpoints on the symbolic core
  (`incsym.synth.fixpoints`);
- ``omega``: omega.games.gr1 on the same game (the reference the native
  engine follows step for step; same winning set, same strategy);
- ``tulip``: ``tulip.synth.is_realizable`` on the emitted GRSpec
  (realizability only, from the formula text: a separate path).

`ENGINES` maps names to engines in the order `--engine` lists them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from incsym.errors import IncsymError

if TYPE_CHECKING:  # the registry is read by the CLI at start-up: nothing heavy here
    from incsym.synth.game import Game, Solution
    from incsym.translate.gr1 import GR1Spec

DEFAULT = "native"


@dataclass(frozen=True)
class Engine:
    """A GR(1) solver: realizability always, a strategy when `controllers`."""

    name: str
    summary: str
    controllers: bool
    _solve: Callable[[Game], Solution] | None = None
    _strategy: Callable[[Game, Solution], tuple[Any, Any]] | None = None
    _realizable: Callable[[GR1Spec], bool] | None = None

    def solve(self, game: Game) -> Solution:
        """Winning set, iterates and realizability of `game`."""
        if self._solve is None:
            raise IncsymError(f"the {self.name} engine decides realizability only")
        return self._solve(game)

    def strategy(self, game: Game, sol: Solution) -> tuple[Any, Any]:
        """The strategy relation and the initial relation of a realizable `game`."""
        if self._strategy is None:
            raise IncsymError(f"the {self.name} engine builds no controller")
        return self._strategy(game, sol)

    def realizable(self, gr1: GR1Spec) -> bool:
        from incsym.synth.game import build_game

        if self._realizable is not None:
            return self._realizable(gr1)
        return self.solve(build_game(gr1)).realizable


def _native_solve(game: Game) -> Solution:
    from incsym.synth import fixpoints

    return fixpoints.solve(game)


def _native_strategy(game: Game, sol: Solution) -> tuple[Any, Any]:
    from incsym.synth import fixpoints

    return fixpoints.strategy(game, sol)


def _omega_solve(game: Game) -> Solution:
    from incsym.synth import omega_engine

    return omega_engine.solve(game)


def _omega_strategy(game: Game, sol: Solution) -> tuple[Any, Any]:
    from incsym.synth import omega_engine

    return omega_engine.strategy(game, sol)


def _tulip_realizable(gr1: GR1Spec) -> bool:
    from incsym.synth import tulip_engine

    return tulip_engine.is_realizable(gr1)[0]


ENGINES: dict[str, Engine] = {e.name: e for e in (
    Engine("native", "incsym's GR(1) fixpoints on the symbolic core (CUDD): game, "
           "controller, vacuity checks", True, _native_solve, _native_strategy),
    Engine("omega", "omega.games.gr1 on the same game (the reference; same controller, "
           "slower)", True, _omega_solve, _omega_strategy),
    Engine("tulip", "tulip.synth.is_realizable on the emitted GRSpec (realizability only)",
           False, _realizable=_tulip_realizable),
)}


def engine(name: str) -> Engine:
    """The registered engine `name`."""
    try:
        return ENGINES[name]
    except KeyError:
        raise IncsymError(f'unknown engine "{name}"; engines: {", ".join(ENGINES)}') from None


def help_text() -> str:
    """One line per engine, for `--engine`'s help."""
    return "; ".join(f"{e.name}: {e.summary}" for e in ENGINES.values())
