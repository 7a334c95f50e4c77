"""`Tables`: a controller as fixed-size decision tables, the input of every code target.

The exported code keeps a small explicit state (the last perception, the last
actions and the goal counter) and answers a perception with one walk through a
*decision diagram*: a node reads one *digit* of one value (at most
`DIGIT_BITS` bits of a variable, most significant digit first) and jumps to the
child that digit selects, until it reaches a leaf. The diagrams are built here
from the controller's BDDs:

- the *strategy* diagram has one root for the first step (the strategy's
  initial relation with ``env_init``) and one for every later step (the
  strategy with ``env_safety``). Its leaves are *answers*: leaf 0 is "no
  answer", leaf ``k > 0`` is ``answers[k - 1]``, the system values and the
  next goal counter. Every digit the diagrams read is known when stepping (the
  state and the new perception); the leaf is the least choice of the free
  bits, picked once here with `Space.pick` (omega's canonical order), so the
  code makes exactly the choice `Controller.step` makes;
- the *monitor* diagram has one root per environment assumption (each
  ``env_init`` and ``env_safety`` conjunct, in the spec's order, with its
  origin); its leaves are 0 (broken) and 1 (holds). The code walks them only
  when the strategy has no answer, to say which assumptions the perception
  broke, as `Controller.step` does (`synth.game.Game.broken_conjuncts`).

A step is thus at most one node per digit of the state and the perception: a
fixed bound, whatever the spec.

The value vector every diagram reads has four parts: the current perception
(environment variables), the current memory (system variables, then the goal
counter), the next perception and the next memory (written, never read). The
first step reads the perception from the *next* part, so one vector layout
serves both.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from incsym import __version__
from incsym.errors import IncsymError
from incsym.quiet import silenced
from incsym.synth import bddio
from incsym.synth.controller import Controller
from incsym.synth.game import GOAL

DIGIT_BITS = 6
"""Most bits a diagram node reads at once (so at most 64 children per node)."""

MAX_STATE_BITS = 64
"""Most state bits an exported controller may have (perception, actions and goal
counter): the state and a perception fit a few machine words, and a step reads
at most about twice this many bits."""

MAX_VAR_BITS = 32
"""Most bits of one variable (the code stores each value in 32 bits)."""

MAX_NODES = 1_000_000
"""Most diagram nodes or children of an exported controller (the C tables use
32-bit indices; past this the generated source is tens of megabytes)."""

FORMAT = "incsym-code/1"


class ExportError(IncsymError):
    """A controller that cannot be exported (too large, or of an unsupported kind)."""


@dataclass(frozen=True)
class Var:
    """One variable of the exported state."""

    name: str  # the GR(1) name (`sign`, `sign_cell`, `move`, `_goal`)
    shown: str  # the user's name
    owner: str  # env | sys | goal
    kind: str  # bool | int
    lo: int
    hi: int
    width: int  # bits
    values: tuple[str, ...] = ()  # display names of lo..hi (an enumeration), or ()
    enum: str = ""  # the enumeration: "cell", "tree:<name>" (knowledge), or "" for none
    aux: bool = False  # an auxiliary monitor variable of an imported spec (not an action)


@dataclass(frozen=True)
class Assumption:
    """One environment assumption the monitor checks."""

    part: str  # env_init | env_safety
    origin: str  # `str(Origin)`: kind, name, detail and YAML location


@dataclass
class Diagram:
    """Decision diagrams over the digits of the value vector, sharing their nodes.

    A reference ``r < n_leaves`` is leaf ``r``; ``r >= n_leaves`` is node
    ``r - n_leaves``, ``nodes[k] = (slot, shift, mask, base)``: it goes on to
    ``children[base + ((values[slot] >> shift) & mask)]``.
    """

    n_leaves: int
    nodes: list[tuple[int, int, int, int]] = field(default_factory=list)
    children: list[int] = field(default_factory=list)
    _unique: dict[tuple[int, ...], int] = field(default_factory=dict, repr=False)

    def node(self, slot: int, shift: int, mask: int, kids: Sequence[int]) -> int:
        """The reference of the node reading (slot, shift, mask) with children `kids`."""
        if all(k == kids[0] for k in kids):
            return kids[0]
        key = (slot, shift, mask, *kids)
        ref = self._unique.get(key)
        if ref is None:
            ref = self.n_leaves + len(self.nodes)
            self.nodes.append((slot, shift, mask, len(self.children)))
            self.children.extend(kids)
            self._unique[key] = ref
            if len(self.nodes) > MAX_NODES or len(self.children) > MAX_NODES:
                raise ExportError(f"the controller needs more than {MAX_NODES} table nodes; "
                                  "too large to export as fixed-size tables")
        return ref

    def depth(self, ref: int) -> int:
        """The most nodes a walk from `ref` visits."""
        memo: dict[int, int] = {}
        order = [ref]
        while order:
            r = order[-1]
            if r < self.n_leaves or r in memo:
                order.pop()
                continue
            _, _, mask, base = self.nodes[r - self.n_leaves]
            kids = self.children[base:base + mask + 1]
            todo = [k for k in kids if k >= self.n_leaves and k not in memo]
            if todo:
                order.extend(todo)
                continue
            order.pop()
            memo[r] = 1 + max(memo.get(k, 0) for k in kids)
        return memo.get(ref, 0)


@dataclass
class Tables:
    """Everything a code target writes: variables, diagrams, answers, identity."""

    name: str  # the spec's name
    variant: str
    env: list[Var]
    mem: list[Var]  # the system variables, then the goal counter
    strategy: Diagram
    answers: list[tuple[int, ...]]  # leaf k > 0 of `strategy`: the next memory values
    init_root: int
    step_root: int
    monitor: Diagram
    assumptions: list[Assumption]
    assumption_roots: list[int]
    identity: dict[str, Any]
    slots: dict[str, tuple[str, str]]  # object slot -> (knowledge variable, cell variable)

    @property
    def n_env(self) -> int:
        return len(self.env)

    @property
    def n_mem(self) -> int:
        return len(self.mem)

    @property
    def n_values(self) -> int:
        """Length of the value vector (current and next perception and memory)."""
        return 2 * (self.n_env + self.n_mem)

    def slot_of(self, part: str, i: int) -> int:
        """Index in the value vector of variable `i` of `part` (env, mem, env', mem')."""
        ne, nm = self.n_env, self.n_mem
        return {"env": 0, "mem": ne, "env'": ne + nm, "mem'": 2 * ne + nm}[part] + i

    def state_bits(self) -> int:
        return sum(v.width for v in [*self.env, *self.mem])


def _width(kind: str, hi: int) -> int:
    return 1 if kind == "bool" else max(1, int(hi).bit_length())  # omega's unsigned encoding


def check_size(gr1: Any) -> None:
    """Refuse (`ExportError`) a spec whose controller would have more than
    `MAX_STATE_BITS` state bits, before anything is synthesized."""
    from incsym.synth.game import goal_count

    env = sum(_width(gr1.variables[v].kind, gr1.variables[v].hi) for v in gr1.env_vars)
    mem = sum(_width(gr1.variables[v].kind, gr1.variables[v].hi) for v in gr1.sys_vars)
    mem += _width("int", goal_count(gr1) - 1)
    if env + mem > MAX_STATE_BITS:
        raise ExportError(_too_many(gr1, env, mem))


def _too_many(gr1: Any, env: int, mem: int) -> str:
    return (f"{gr1.file or gr1.name} ({gr1.variant}): {env + mem} state bits, more than the "
            f"{MAX_STATE_BITS} an exported controller may have (perception {env}, actions and "
            f"goal counter {mem}); the code's tables are fixed-size")


def controller_sha256(ctrl: Controller) -> str:
    """SHA-256 of the controller's node table, as `Controller.save` writes it
    (the `bdd_sha256` of its header)."""
    with silenced():
        table = bddio.dump({"impl": ctrl.impl, "init": ctrl.init})
    text = json.dumps(table, separators=(",", ":")) + "\n"
    return hashlib.sha256(text.encode()).hexdigest()


def identity(ctrl: Controller, target: str) -> dict[str, Any]:
    """What the exported code says it came from (embedded in it, printed on request)."""
    gr1 = ctrl.gr1
    return {"format": FORMAT, "target": target, "spec": gr1.name, "variant": gr1.variant,
            "spec_file": gr1.file, "spec_sha256": gr1.source_sha256,
            "gr1_sha256": gr1.digest(), "controller_sha256": controller_sha256(ctrl),
            "incsym_version": __version__}


def build_tables(ctrl: Controller, target: str) -> Tables:
    """The fixed-size tables of `ctrl` (see the module docstring).

    Raises `ExportError` for a controller over `MAX_STATE_BITS` state bits, a
    variable over `MAX_VAR_BITS` bits or tables over `MAX_NODES`.
    """
    gr1 = ctrl.gr1
    game = ctrl.game
    sp = game.space
    aut = game.aut
    env_names = list(gr1.env_vars)
    mem_names = [*gr1.sys_vars, GOAL]
    env = [_var(ctrl, n) for n in env_names]
    mem = [_var(ctrl, n) for n in mem_names]
    bits = sum(v.width for v in [*env, *mem])
    if bits > MAX_STATE_BITS:
        raise ExportError(_too_many(gr1, sum(v.width for v in env), sum(v.width for v in mem)))
    wide = [v for v in [*env, *mem] if v.width > MAX_VAR_BITS]
    if wide:
        raise ExportError(f"{wide[0].shown} has {wide[0].width} bits, more than the "
                          f"{MAX_VAR_BITS} an exported variable may have")
    ne, nm = len(env), len(mem)
    slot: dict[str, int] = {}
    for i, n in enumerate(env_names):
        slot[n] = i
        slot[f"{n}'"] = ne + nm + i
    for j, n in enumerate(mem_names):
        slot[n] = ne + j
        slot[f"{n}'"] = 2 * ne + nm + j
    # the variables in level order; each variable's next value after it
    levels = sorted(env_names, key=lambda n: sp.bdd.level_of_var(sp.bits_of(n)[-1]))
    step_digits = _digits(sp, [x for n in levels for x in (n, f"{n}'")] + mem_names, slot)
    # the first step reads the perception from the next part of the vector
    first = {n: slot[f"{n}'"] for n in env_names}
    init_digits = _digits(sp, levels, first)

    env_init, env_act = aut.init["env"], aut.action["env"]
    env_bits = set(sp.bits(env_names))
    step_known = env_bits | set(sp.bits(mem_names)) | set(sp.bits([f"{n}'" for n in env_names]))
    if not sp.support(env_init) <= env_bits or not sp.support(env_act) <= step_known:
        raise ExportError(f"{gr1.file or gr1.name}: the environment assumptions read the "
                          "system's next values; such a monitor cannot run before the answer")
    answers: list[tuple[int, ...]] = []
    answer_index: dict[tuple[int, ...], int] = {}
    strategy = Diagram(n_leaves=1)  # leaf 0: no answer; the answers are added below

    def answer_leaf(names: list[str]) -> Callable[[Any], int]:
        def leaf(u: Any) -> int:
            if u == sp.false:
                return 0
            with silenced():
                pick = sp.pick(u, names)
            assert pick is not None
            vals = tuple(int(pick[n]) for n in names)
            k = answer_index.get(vals)
            if k is None:
                answers.append(vals)
                k = answer_index[vals] = len(answers)
            return k
        return leaf

    # the leaves are numbered before the nodes: build with placeholders, then shift
    init_ref = _build(sp, ctrl.init & env_init, init_digits, answer_leaf(mem_names), strategy)
    step_ref = _build(sp, ctrl.impl & env_act, step_digits,
                      answer_leaf([f"{n}'" for n in mem_names]), strategy)
    n_leaves = 1 + len(answers)
    init_root, step_root = _renumber(strategy, n_leaves, [init_ref, step_ref])

    monitor = Diagram(n_leaves=2)

    def truth(u: Any) -> int:
        return 1 if u == sp.true else 0

    assumptions: list[Assumption] = []
    roots: list[int] = []
    for part, digits in (("env_init", init_digits), ("env_safety", step_digits)):
        for tagged, u in game.of_part(part):
            assumptions.append(Assumption(part, str(tagged.origin)))
            roots.append(_build(sp, u, digits, truth, monitor))
    roots = _renumber(monitor, 2, roots)
    slots = {s: (s, f"{s}_cell") for s in gr1.slots}
    return Tables(gr1.name, gr1.variant, env, mem, strategy, answers, init_root, step_root,
                  monitor, assumptions, roots, identity(ctrl, target), slots)


def _var(ctrl: Controller, name: str) -> Var:
    sp = ctrl.game.space
    width = len(sp.bits_of(name))
    if name == GOAL:
        lo, hi = (int(x) for x in ctrl.aut.vars[GOAL]["dom"])
        return Var(GOAL, "goal", "goal", "int", lo, hi, width)
    gr1 = ctrl.gr1
    info = gr1.variables[name]
    enum = ""
    if any(name == f"{s}_cell" for s in gr1.slots):
        enum = "cell"  # every slot's cells are the same horizon cells
    elif info.values:  # a tree's knowledge, shared by its slots (a tree may be named "cell")
        enum = f"tree:{info.slot_of or name}"
    return Var(name, info.shown, info.owner, info.kind, info.lo, info.hi, width,
               tuple(info.values), enum, info.aux)


Digit = tuple[int, int, int, tuple[str, ...]]  # slot, shift, width, bits (least first)


def _digits(sp: Any, names: list[str], slot: dict[str, int]) -> list[Digit]:
    """The digits of `names` in that order, each variable's most significant first."""
    out: list[Digit] = []
    for n in names:
        bits = sp.bits_of(n)
        shifts = list(range(0, len(bits), DIGIT_BITS))
        for s in reversed(shifts):
            part = tuple(bits[s:s + DIGIT_BITS])
            out.append((slot[n], s, len(part), part))
    return out


def _build(sp: Any, u: Any, digits: list[Digit], leaf: Callable[[Any], int],
           dia: Diagram) -> int:
    """The diagram of `u` over `digits` (leaves from `leaf` of what no digit decides).

    Built with temporary references: leaves ``-1 - leaf``, nodes ``>= 0``
    (`_renumber` then puts the leaves first).
    """
    bdd = sp.bdd
    digit_bits = [set(d[3]) for d in digits]
    lets = [[{b: bool((val >> i) & 1) for i, b in enumerate(d[3])}
             for val in range(1 << d[2])] for d in digits]
    memo: dict[tuple[Any, int], int] = {}
    saved = dia.n_leaves
    dia.n_leaves = 0  # temporary numbering: nodes from 0
    try:
        # iterative depth-first construction: (function, next digit)
        stack: list[tuple[Any, int]] = [(u, 0)]
        while stack:
            f, pos = stack[-1]
            if (f, pos) in memo:
                stack.pop()
                continue
            supp = bdd.support(f)
            while pos < len(digits) and not (digit_bits[pos] & supp):
                pos += 1
            if pos == len(digits):
                memo[stack.pop()] = -1 - leaf(f)
                continue
            kids_f = [bdd.let(v, f) for v in lets[pos]]
            todo = [(k, pos + 1) for k in kids_f if (k, pos + 1) not in memo]
            if todo:
                stack.extend(todo)
                continue
            slot, shift, width, _ = digits[pos]
            kids = [memo[(k, pos + 1)] for k in kids_f]
            memo[stack.pop()] = dia.node(slot, shift, (1 << width) - 1, kids)
        return memo[(u, 0)]
    finally:
        dia.n_leaves = saved


def _renumber(dia: Diagram, n_leaves: int, refs: list[int]) -> list[int]:
    """Turn `_build`'s temporary references into final ones (leaves first)."""
    def fix(r: int) -> int:
        return -1 - r if r < 0 else r + n_leaves

    dia.n_leaves = n_leaves
    dia.children = [fix(r) for r in dia.children]
    dia._unique.clear()
    return [fix(r) for r in refs]
