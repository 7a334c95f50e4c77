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

import re
import time
from dataclasses import dataclass, field
from typing import Any

from incsym.symbolic.core import Space
from incsym.translate.formula import Bit, BVar, fold, to_bdd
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
    # each part's conjuncts compiled for full assignments (`_evaluators`)
    _compiled: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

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
        fast = self._evaluators(part)
        if fast is not None:  # the conjuncts compiled: one walk each, no CUDD call
            names, limits, evals = fast
            try:
                row = [int(vals[n]) for n in names]
            except KeyError:  # an assignment that leaves the part open: the BDD path
                row = None
            if row is not None and all(0 <= x <= m for x, m in zip(row, limits, strict=True)):
                return [t for t, f in evals if not f(row)]
        sp = self.space
        whole = self._parts.get(part)
        if whole is None:  # one test of the whole part first: most assignments break nothing
            whole = self._parts[part] = sp.conj([u for _, u in self.of_part(part)])
        if sp.let(vals, whole) != sp.false:  # then no conjunct is false at `vals` either
            return []
        return [t for t, u in self.of_part(part) if sp.let(vals, u) == sp.false]

    def _evaluators(self, part: str
                    ) -> tuple[list[str], list[int], list[tuple[Tagged, Any]]] | None:
        """The `part` conjuncts compiled over the variables they read (built on first use):
        the variables, each one's largest value in its bits, and (conjunct, evaluator);
        None when the manager's order does not allow compiling."""
        if part in self._compiled:
            return self._compiled[part]  # type: ignore[no-any-return]
        from incsym.symbolic.compiled import Compiled

        sp = self.space
        conj = self.of_part(part)
        bits = set().union(*(sp.support(u) for _, u in conj)) if conj else set()
        names = []
        for v in sp.vars.values():
            for name, vb in ((v.name, v.bits), (f"{v.name}'", v.pbits)):
                if bits & set(vb):
                    names.append(name)
        try:
            out: Any = (names, [(1 << len(sp.bits_of(n))) - 1 for n in names],
                        [(t, Compiled(sp, u, names)) for t, u in conj])
        except ValueError:
            out = None
        self._compiled[part] = out
        return out  # type: ignore[no-any-return]


def goal_count(gr1: GR1Spec) -> int:
    """Values of the goal counter: one per sys_prog conjunct (one if there is none)."""
    return max(1, len(gr1.part("sys_prog")))


def level_order(gr1: GR1Spec) -> list[str | tuple[str, ...]]:
    """The variables in BDD level order: each object slot's cell before its
    knowledge, then the other environment variables, the system variables and
    the goal counter.

    The cell comes first because the relations are decided mostly by where an
    object is: a set of states a few cells wide then restricts a relation
    near its top (measured: the vacuity checks on the H128 L5 b3 family ran
    about 8x faster than with the knowledge first).

    The bit vectors of an imported spec that its formulas relate
    (`bit_groups`) are interleaved by significance, at the place of the
    group's first member: integers as one tuple entry (`Space.declare`), a
    slugsin file's bit Booleans ordered by bit index. One vector after the
    other, ``z' = x + y`` over 16 bits built a 1.4 million node strategy in
    about 40 s; interleaved, 146 nodes in 0.02 s.
    """
    env = list(gr1.env_vars)
    first: list[str] = []
    for slot in gr1.slots:
        for name in (f"{slot}_cell", slot, f"{slot}_dwell"):
            if name in gr1.variables and name not in first:
                first.append(name)
    rest = [v for v in env if v not in first]
    plain: list[str | tuple[str, ...]] = [*first, *rest, *gr1.sys_vars, GOAL]
    groups = bit_groups(gr1)
    if not groups:
        return plain
    at = {v: k for k, group in enumerate(groups) for v in group}
    out: list[str | tuple[str, ...]] = []
    for item in plain:
        assert isinstance(item, str)
        v = item
        if v not in at:
            out.append(v)
        elif groups[at[v]]:  # the group's first member places the whole group
            group = groups[at[v]]
            ints = tuple(u for u in plain if u in group and gr1.variables[u].kind == "int")
            if ints:
                out.append(ints)
            out += sorted((u for u in group if gr1.variables[u].kind == "bool"),
                          key=lambda u: (group[u][1], group[u][0]))
            groups[at[v]] = {}
    return out


_SLUGS_BIT = re.compile(r"(?P<base>.+)@(?P<index>\d+)(?:\.-?\d+\.-?\d+)?")


def bit_groups(gr1: GR1Spec) -> list[dict[str, tuple[int, int]]]:
    """The bit vectors that the formulas of an imported spec relate bit by bit.

    A bit vector is an integer read through its bits (`Bit` leaves: slugs'
    structured arithmetic) or the Booleans of a slugsin file named as slugs
    names an integer's bits (``x@0.lo.hi``, ``x@1``, ...). Vectors that occur
    in one formula are joined; each group of two or more vectors maps its
    variables to (vector rank, bit index), so `level_order` can interleave
    them by significance. Translated YAML specs have none.
    """
    if gr1.spec is not None:
        return []
    vector: dict[str, tuple[str, int]] = {}  # variable -> (vector, bit index)
    for v, info in gr1.variables.items():
        m = _SLUGS_BIT.fullmatch(info.shown) if info.kind == "bool" else None
        if m is not None:
            vector[v] = (f"@{m['base']}", int(m["index"]))
    Keys = frozenset[str]

    def leaf(f: Any) -> Keys:
        if isinstance(f, Bit):
            vector.setdefault(f.name, (f.name, 0))
            return Keys((f.name,))
        if isinstance(f, BVar) and f.name in vector:
            return Keys((vector[f.name][0],))
        return Keys()

    def node(_: Any, kids: list[Keys]) -> Keys:
        return Keys().union(*kids)

    parent: dict[str, str] = {}

    def find(a: str) -> str:
        while parent.setdefault(a, a) != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    memo: dict[int, Any] = {}
    for t in gr1.formulas:
        first, *others = sorted(fold(t.formula, leaf, node, memo)) or [""]
        for o in others:
            parent[find(o)] = find(first)
    rank = {key: k for k, key in enumerate(dict.fromkeys(key for key, _ in vector.values()))}
    members: dict[str, dict[str, tuple[int, int]]] = {}
    for v, (key, index) in vector.items():
        if key in parent:
            members.setdefault(find(key), {})[v] = (rank[key], index)
    return [m for m in members.values()
            if len({key for key, _ in map(vector.__getitem__, m)}) > 1]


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
