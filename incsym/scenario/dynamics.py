"""The ground truth of a changing world: a phase program or a Markov chain per dynamic tree.

A scenario's ``dynamics:`` key gives, for a tree whose spec declares a dynamic
level (docs/semantics.md, 3.1), how the true member changes step by step::

    dynamics:
      light:
        phases:                  # a fixed program, repeated; durations in steps
          - red_light: 9
          - green_light: 8
          - yellow_light: 1
      crossing:
        markov:                  # per step: P(next | now); each row sums to 1
          person_on_crosswalk: {person_on_crosswalk: 0.7, zebra_clear: 0.3}
          zebra_clear: {zebra_clear: 0.9, person_on_crosswalk: 0.1}

Both are simulation only, like every probability of a scenario; the
loader checks them against the spec (every change they make is one the spec
allows, phases hold at least the spec's `dwell`). `Trajectory` is what the
simulator reads: the object's true leaf at each step.
"""

from __future__ import annotations

import math
import random
from collections.abc import Hashable
from dataclasses import dataclass, field
from typing import Protocol

from incsym.errors import Location, ScenarioError
from incsym.model.dynamic import NONE
from incsym.model.spec import Dynamic, Spec, Tree
from incsym.model.yamlsrc import Node

ABSENT = "absent"  # the object is not there (scenario.loader.ABSENT)
MODELS = ("phases", "markov")
#: Steps a Markov chain may keep a car waiting beyond the approach before a trial fails.
MARKOV_STEPS = 10_000


class Trajectory(Protocol):
    """The world's true state of one object over time (not what the car perceives)."""

    def at(self, t: int) -> str:
        """The object's true leaf at step `t` (0: the trial's first step), or ``absent``."""
        ...

    def key(self) -> Hashable | None:
        """What the trajectory is a function of (a memo key), or None if that is not small."""
        ...


@dataclass(frozen=True)
class Phases:
    """A fixed program of (member, steps), repeated for ever."""

    program: tuple[tuple[str, int], ...]
    loc: Location = field(compare=False)

    @property
    def cycle(self) -> int:
        return sum(n for _, n in self.program)

    def member(self, step: int) -> str:
        """The member shown at step `step` of the cycle (any integer, taken mod the cycle)."""
        step %= self.cycle
        for m, n in self.program:
            if step < n:
                return m
            step -= n
        raise AssertionError(step)

    def offsets(self, member: str) -> list[int]:
        """The steps of the cycle at which the program shows `member`."""
        out: list[int] = []
        at = 0
        for m, n in self.program:
            if m == member:
                out += range(at, at + n)
            at += n
        return out

    def steps_allowed(self) -> int:
        return 2 * self.cycle

    def trajectory(self, leaf: str, u: float) -> Trajectory:
        """The object's trajectory: the program from an offset drawn with uniform `u`.

        The offset is uniform among the steps that show the member drawn from
        the ground truth (`leaf`), so the ground truth still says what the
        first step shows; an object not at the dynamic level does not change.
        """
        shows = self.offsets(leaf)
        if not shows:
            return Constant(leaf)
        return PhaseTrajectory(self, shows[min(len(shows) - 1, int(u * len(shows)))])


@dataclass(frozen=True)
class Markov:
    """Per step, the next member (or ``none``: the object leaves) given the current one."""

    rows: dict[str, tuple[tuple[str | None, float], ...]]
    dwell: int  # the spec's: a change only after the state held this many steps
    loc: Location = field(compare=False)

    def steps_allowed(self) -> int:
        return MARKOV_STEPS

    def trajectory(self, leaf: str, u: float) -> Trajectory:
        """The chain from `leaf`, driven by its own generator seeded from `u`."""
        if leaf not in self.rows and not any(leaf == b for r in self.rows.values()
                                             for b, _ in r):
            return Constant(leaf)
        return MarkovTrajectory(self, leaf, int(u * 2**53))


Model = Phases | Markov


@dataclass(frozen=True)
class Constant:
    """An object whose state never changes (not at the dynamic level)."""

    leaf: str

    def at(self, t: int) -> str:
        return self.leaf

    def key(self) -> Hashable | None:
        return ("constant", self.leaf)


@dataclass(frozen=True)
class PhaseTrajectory:
    """The phase program from `offset`: step t shows ``member(offset + t)``."""

    phases: Phases
    offset: int

    def at(self, t: int) -> str:
        return self.phases.member(self.offset + t)

    def key(self) -> Hashable | None:
        return ("phases", self.offset)


class MarkovTrajectory:
    """A Markov chain's path, drawn step by step (and kept) from its own generator."""

    def __init__(self, chain: Markov, start: str, seed: int) -> None:
        self.chain = chain
        self.states: list[str] = [start]
        self.held = 1  # steps the last state has held (the start counts as held long)
        self._rng = random.Random(seed)
        self.seed = seed

    def at(self, t: int) -> str:
        while len(self.states) <= t:
            self.states.append(self._step(self.states[-1]))
        return self.states[t]

    def _step(self, now: str) -> str:
        if now == ABSENT:
            return now
        r = self._rng.random()  # drawn every step, so the stream does not depend on dwell
        row = self.chain.rows.get(now)
        if row is None or (len(self.states) > 1 and self.held < self.chain.dwell):
            self.held += 1
            return now
        acc = 0.0
        choice: str | None = now
        for b, p in row:
            acc += p
            choice = b
            if r < acc:
                break
        nxt = ABSENT if choice is None else choice
        self.held = self.held + 1 if nxt == now else 1
        return nxt

    def key(self) -> Hashable | None:
        return None


# --- loading ---------------------------------------------------------------------------
def _err(loc: Location, msg: str) -> ScenarioError:
    return ScenarioError(loc, msg)


def probability(node: Node) -> float:
    """A probability in [0, 1] (every probability of a scenario is read by this)."""
    v = node.value if node.kind == "scalar" else None
    if isinstance(v, bool) or not isinstance(v, int | float) or not (0.0 <= v <= 1.0) or \
            math.isnan(v):
        raise _err(node.loc, f"expected a probability in [0, 1]; got {node.plain()!r}")
    return float(v)


def parse_dynamics(node: Node | None, spec: Spec, event: str,
                   ground_truth: dict[str, dict[str, float]]) -> dict[str, Model]:
    """The `dynamics:` of a scenario, checked against `spec`'s dynamic levels."""
    if node is None:
        return {}
    trees = {t.name: t for t in spec.trees}
    dynamic = [t.name for t in spec.trees if t.dynamic is not None]
    if not node.is_map():
        raise _err(node.loc, "dynamics maps each tree with a dynamic level to {phases: [...]} or "
                   f"{{markov: {{...}}}}; trees with a dynamic level: {_or_none(dynamic)}")
    out: dict[str, Model] = {}
    for tname, val in node.items():
        loc = node.child_loc(tname)
        tree = trees.get(tname)
        if tree is None or tree.dynamic is None:
            what = (f'the spec has no tree "{tname}"' if tree is None else
                    f'tree "{tname}" has no dynamic level in the spec')
            raise _err(loc, f"{what} ({spec.file}); trees with a dynamic level: "
                       f"{_or_none(dynamic)}")
        if not val.is_map() or len(val.value) != 1 or next(iter(val.value)) not in MODELS:
            raise _err(val.loc if not val.is_map() else loc, "give one of phases: [{member: "
                       "steps}, ...] (a fixed program, repeated) or markov: {member: {next: "
                       "probability}} (per step)")
        kind, body = next(iter(val.items()))
        where = val.child_loc(kind)
        dyn = tree.dynamic
        if kind == "phases":
            model: Model = _phases(body, where, tree, dyn, ground_truth.get(tname, {}))
        else:
            model = _markov(body, where, tree, dyn, tname == event)
        out[tname] = model
    return out


def _or_none(names: list[str]) -> str:
    return ", ".join(names) if names else "(none)"


def _members(dyn: Dynamic) -> str:
    return ", ".join(dyn.members)


def _phases(body: Node, loc: Location, tree: Tree, dyn: Dynamic,
            truth: dict[str, float]) -> Phases:
    example = f"e.g. - {dyn.members[0]}: 3"
    if not body.is_seq() or not body.value:
        raise _err(loc, f"phases is a list of {{member: steps}}, in the order shown, {example}")
    program: list[tuple[str, int]] = []
    for item in body.value:
        if not item.is_map() or len(item.value) != 1:
            raise _err(item.loc, f"a phase is one member and its steps, {example}")
        member, steps_node = next(iter(item.items()))
        ploc = item.child_loc(member)
        if member not in dyn.members:
            raise _err(ploc, f'"{member}" is not a member of the dynamic {dyn.describe()} of '
                       f'tree "{tree.name}"; members: {_members(dyn)}')
        steps = steps_node.value
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
            raise _err(ploc, "a phase lasts a whole number of steps >= 1; got "
                       f"{steps_node.plain()!r}")
        if steps < dyn.dwell:
            raise _err(ploc, f"a phase of {steps} step{'s' if steps > 1 else ''} is shorter "
                       f"than the spec's dwell {dyn.dwell} (at most one change every "
                       f"{dyn.dwell} steps)")
        program.append((member, steps))
    if len(program) > 1:
        for i, (a, _) in enumerate(program):
            b = program[(i + 1) % len(program)][0]
            iloc = body.value[(i + 1) % len(program)].loc
            if a == b:
                raise _err(iloc, f"two phases in a row show {a}; merge them into one")
            if b not in dyn.next(a):
                raise _err(iloc, f'the program changes {a} to {b}, but the spec allows no change '
                           f'"{a} -> {b}" ({_changes(dyn, a)})')
    phases = Phases(tuple(program), loc)
    for leaf, p in truth.items():
        if p > 0 and leaf in dyn.members and not phases.offsets(leaf):
            raise _err(loc, f"ground_truth gives {leaf} probability {p:g}, but the phase program "
                       "never shows it; add a phase for it or give it 0")
    return phases


def _changes(dyn: Dynamic, a: str) -> str:
    nxt = [*dyn.next(a), *([NONE] if dyn.gone(a) else [])]
    return f"changes from {a}: {', '.join(nxt)}" if nxt else f"{a} never changes"


def _markov(body: Node, loc: Location, tree: Tree, dyn: Dynamic, event: bool) -> Markov:
    if not body.is_map() or not body.value:
        first = dyn.members[0]
        other = (dyn.next(first) or (NONE,))[0]
        raise _err(loc, f"markov maps each member to {{next member: probability}}, e.g. "
                   f"{first}: {{{first}: 0.8, {other}: 0.2}}")
    rows: dict[str, tuple[tuple[str | None, float], ...]] = {}
    for member, row in body.items():
        rloc = body.child_loc(member)
        if member not in dyn.members:
            raise _err(rloc, f'"{member}" is not a member of the dynamic {dyn.describe()} of '
                       f'tree "{tree.name}"; members: {_members(dyn)}')
        if not row.is_map() or not row.value:
            raise _err(row.loc if row.is_map() else rloc, f"a row maps the next member (or "
                       f"{NONE}) to its probability, e.g. {{{member}: 1}}")
        entries: list[tuple[str | None, float]] = []
        for target, pnode in row.items():
            tloc = row.child_loc(target)
            if target != NONE and target not in dyn.members:
                raise _err(tloc, f'"{target}" is not a member of the dynamic {dyn.describe()}; '
                           f"next states: {_members(dyn)} (or {NONE})")
            p = probability(pnode)
            b = None if target == NONE else target
            if p > 0 and target != member and not (b is None and dyn.gone(member)) and \
                    not (b is not None and b in dyn.next(member)):
                raise _err(tloc, f"the chain changes {member} to {target} with probability "
                           f'{p:g}, but the spec allows no change "{member} -> {target}" '
                           f"({_changes(dyn, member)}); give it 0 or allow the change")
            if b is None and p > 0 and event:
                raise _err(tloc, f'the event\'s object ("{tree.name}") may leave (to {NONE}) '
                           "before it is perceived, so s would be undefined; choose "
                           "another event tree or give it 0")
            if p > 0:
                entries.append((b, p))
        total = math.fsum(p for _, p in entries)
        if abs(total - 1.0) > 1e-9:
            raise _err(rloc, f"the row of {member} sums to {total:g}; each row of a Markov chain "
                       "must sum to 1")
        rows[member] = tuple(entries)
    return Markov(rows, dyn.dwell, loc)
