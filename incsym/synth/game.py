"""The GR(1) game of a `GR1Spec`: its variables in the symbolic core, one BDD per conjunct.

`build_game` declares the spec's variables and the goal counter ``_goal`` in a
`Space` (incsym.symbolic), builds one BDD per tagged conjunct, conjoins them
into the automaton's ``init``/``action`` for env and sys and sets its ``win``
lists and settings. The automaton is an omega ``Automaton`` so that omega's
own solver (the ``omega`` engine) and dd's dump and load work on it unchanged;
nothing here uses omega's parser.

References: Bloem et al., "Synthesis of Reactive(1) Designs", JCSS 78(3), 2012.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from incsym.symbolic.core import Space
from incsym.translate.formula import to_bdd
from incsym.translate.gr1 import GR1Spec, Tagged

GOAL = "_goal"

# dd.cudd asserts, in the BDD manager's destructor, that no node is still
# referenced. When Python's cycle collector (or the interpreter's shutdown)
# frees a manager before the Functions that point at it, the assertion fires
# ("Still N nodes referenced upon shutdown"). Managers are therefore kept alive
# for the life of the process: listed here, and given one reference that is
# never returned, so that not even the teardown of this module's globals at
# exit frees them (the operating system reclaims the memory). A CLI run
# builds only a few.
_KEEP_ALIVE: list[Any] = []


def keep_alive(aut: Any) -> None:
    """Never free `aut` (and its BDD manager) before the process ends."""
    import ctypes

    _KEEP_ALIVE.append(aut)
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(aut))


@dataclass
class Game:
    """An automaton for a GR1Spec plus one BDD per tagged conjunct."""

    gr1: GR1Spec
    aut: Any
    conjuncts: list[tuple[Tagged, Any]] = field(default_factory=list)
    build_seconds: float = 0.0
    space: Space = field(default=None)  # type: ignore[assignment]
    # results one check leaves for a later one (vacuity: the arena's reachable
    # states and the environment's winning states there)
    facts: dict[str, Any] = field(default_factory=dict, compare=False)
    # each part's conjunction, for `broken` (built on first use)
    _parts: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.space is None:
            self.space = Space(self.aut)

    def of_part(self, part: str) -> list[tuple[Tagged, Any]]:
        return [(t, u) for t, u in self.conjuncts if t.part == part]

    @property
    def env_vars(self) -> list[str]:
        return self.gr1.env_vars

    @property
    def sys_vars(self) -> list[str]:
        return self.gr1.sys_vars

    def broken(self, part: str, now: dict[str, Any],
               nxt: dict[str, Any] | None = None) -> list[str]:
        """Origins of the `part` conjuncts that `now` (and primed `nxt`) falsify.

        Controller memory (names starting with "_" that are not the spec's own
        variables, such as the goal counter) is ignored.
        """
        return [str(t.origin) for t in self.broken_conjuncts(part, now, nxt)]

    def broken_conjuncts(self, part: str, now: dict[str, Any],
                         nxt: dict[str, Any] | None = None) -> list[Tagged]:
        """The `part` conjuncts that `now` (and primed `nxt`) falsify (`broken`'s)."""
        own = self.gr1.variables  # a glitch counter is a variable of its spec
        vals = {k: v for k, v in now.items() if not k.startswith("_") or k in own}
        if nxt is not None:
            vals.update({f"{k}'": v for k, v in nxt.items()
                         if not k.startswith("_") or k in own})
        sp = self.space
        whole = self._parts.get(part)
        if whole is None:  # one test of the whole part first: most assignments break nothing
            whole = self._parts[part] = sp.conj([u for _, u in self.of_part(part)])
        if sp.let(vals, whole) != sp.false:  # then no conjunct is false at `vals` either
            return []
        return [t for t, u in self.of_part(part) if sp.let(vals, u) == sp.false]


def goal_count(gr1: GR1Spec) -> int:
    """Values of the goal counter: one per sys_prog conjunct (one if there is none)."""
    return max(1, len(gr1.part("sys_prog")))


def level_order(gr1: GR1Spec) -> list[str]:
    """The variables in BDD level order: each object slot's cell before its
    knowledge, then the other environment variables, the system variables and
    the goal counter.

    The cell comes first because the relations are decided mostly by where an
    object is: a set of states a few cells wide then restricts a relation
    near its top (measured: the vacuity checks on the H128 L5 b3 family ran
    about 8x faster than with the knowledge first).
    """
    env = list(gr1.env_vars)
    first: list[str] = []
    for slot in gr1.slots:
        for v in (f"{slot}_cell", slot):
            if v in gr1.variables and v not in first:
                first.append(v)
    rest = [v for v in env if v not in first]
    return [*first, *rest, *gr1.sys_vars, GOAL]


def build_game(gr1: GR1Spec) -> Game:
    """Declare variables and build init/action/win BDDs, one BDD per conjunct."""
    t0 = time.perf_counter()
    decl = [(name, info.kind, info.lo, info.hi, info.owner == "env")
            for name, info in gr1.variables.items()]
    decl.append((GOAL, "int", 0, goal_count(gr1) - 1, False))
    space = Space.declare(decl, level_order(gr1))
    aut = space.aut
    keep_alive(aut)
    aut.varlist["env"] = gr1.env_vars
    aut.varlist["sys"] = gr1.sys_vars
    cache: dict[Any, Any] = {}
    conjuncts: list[tuple[Tagged, Any]] = [(t, to_bdd(t.formula, space, cache))
                                           for t in gr1.formulas]

    def conj_of(part: str) -> Any:
        return space.conj([u for t, u in conjuncts if t.part == part])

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
    aut.build()  # omega: the primed variable lists env' and sys'
    return Game(gr1, aut, conjuncts, time.perf_counter() - t0, space)


@dataclass
class Solution:
    """Outcome of solving: realizability, winning set, iterates and timings."""

    realizable: bool
    win: Any
    iterates: tuple[Any, Any] | None
    solve_seconds: float
