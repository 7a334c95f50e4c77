"""Low-level GR(1) formulas over finite-domain variables, and their printers.

The translator lowers rule expressions and generated assumptions to this AST;
`to_text` prints TuLiP syntax (``X`` for next), `to_bdd` builds one BDD per node
in the symbolic core (balanced, so long conjunctions never recurse deeply).

A formula may be a DAG: an imported slugs file's memory buffers and the
adders of its integer arithmetic share subformulas. Every walk goes through
`fold` (or `map_leaves`), which visits each distinct node once, by identity,
without recursion, so a shared formula costs its number of nodes, however
large the tree it stands for.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar


@dataclass(frozen=True)
class Lit:
    value: bool


@dataclass(frozen=True)
class BVar:
    name: str
    primed: bool = False


@dataclass(frozen=True)
class Cmp:
    """`name op value` with op one of =, <=, >=."""

    name: str
    op: str
    value: int
    primed: bool = False


@dataclass(frozen=True)
class Same:
    """`name` keeps its value: name' = name."""

    name: str


@dataclass(frozen=True)
class Bit:
    """Bit `index` (0 = least significant) of ``name - lo``, `lo` the declared lower
    bound of the integer variable `name`: slugs' bit ``name@index``."""

    name: str
    index: int
    primed: bool = False


@dataclass(frozen=True)
class FNot:
    arg: F


@dataclass(frozen=True)
class FAnd:
    args: tuple[F, ...]


@dataclass(frozen=True)
class FOr:
    args: tuple[F, ...]


@dataclass(frozen=True)
class FImp:
    left: F
    right: F


@dataclass(frozen=True)
class FIff:
    left: F
    right: F


F = Lit | BVar | Cmp | Same | Bit | FNot | FAnd | FOr | FImp | FIff
TRUE = Lit(True)
FALSE = Lit(False)
_COMPOSITE = (FNot, FAnd, FOr, FImp, FIff)
T = TypeVar("T")
TEXT_NODES = 100_000  # formulas whose tree is larger print with named shared parts


def conj(args: Sequence[F]) -> F:
    """Conjunction with constant folding."""
    out: list[F] = []
    for a in args:
        if a == FALSE:
            return FALSE
        if a == TRUE:
            continue
        out.extend(a.args if isinstance(a, FAnd) else (a,))
    if not out:
        return TRUE
    return out[0] if len(out) == 1 else FAnd(tuple(out))


def disj(args: Sequence[F]) -> F:
    """Disjunction with constant folding."""
    out: list[F] = []
    for a in args:
        if a == TRUE:
            return TRUE
        if a == FALSE:
            continue
        out.extend(a.args if isinstance(a, FOr) else (a,))
    if not out:
        return FALSE
    return out[0] if len(out) == 1 else FOr(tuple(out))


def neg(a: F) -> F:
    if isinstance(a, Lit):
        return Lit(not a.value)
    if isinstance(a, FNot):
        return a.arg
    return FNot(a)


def imp(a: F, b: F) -> F:
    if a == FALSE or b == TRUE:
        return TRUE
    if a == TRUE:
        return b
    return FImp(a, b)


def eq(name: str, value: int, primed: bool = False) -> F:
    return Cmp(name, "=", value, primed)


def in_set(name: str, values: Sequence[int], primed: bool = False) -> F:
    """`name` takes one of `values`, as a disjunction of maximal intervals."""
    vs = sorted(set(values))
    if not vs:
        return FALSE
    runs: list[tuple[int, int]] = []
    lo = hi = vs[0]
    for v in vs[1:]:
        if v == hi + 1:
            hi = v
        else:
            runs.append((lo, hi))
            lo = hi = v
    runs.append((lo, hi))
    parts: list[F] = []
    for a, b in runs:
        if a == b:
            parts.append(Cmp(name, "=", a, primed))
        else:
            parts.append(conj([Cmp(name, ">=", a, primed), Cmp(name, "<=", b, primed)]))
    return disj(parts)


def children(f: F) -> tuple[F, ...]:
    """The direct subformulas of `f` (none for a leaf)."""
    match f:
        case FNot(arg):
            return (arg,)
        case FAnd(args) | FOr(args):
            return args
        case FImp(left, right) | FIff(left, right):
            return (left, right)
    return ()


def fold(f: F, leaf: Callable[[F], T], node: Callable[[F, list[T]], T],
         memo: dict[int, tuple[T, F]] | None = None) -> T:
    """The value of `f` built bottom-up: `leaf` at each leaf, `node` at each composite
    node given its children's values.

    Each distinct node (by identity) is visited once and no recursion is used, so a
    DAG costs its number of nodes and any depth is fine. `memo` (node id -> value
    and node, which keeps the node alive) may be shared between calls.
    """
    memo = {} if memo is None else memo
    stack: list[tuple[F, bool]] = [(f, False)]
    while stack:
        g, ready = stack.pop()
        key = id(g)
        if key in memo:
            continue
        if not isinstance(g, _COMPOSITE):
            memo[key] = (leaf(g), g)
        elif ready:
            memo[key] = (node(g, [memo[id(c)][0] for c in children(g)]), g)
        else:
            stack.append((g, True))
            stack.extend((c, False) for c in reversed(children(g)) if id(c) not in memo)
    return memo[id(f)][0]


def rebuild(f: F, args: Sequence[F]) -> F:
    """A composite node like `f` with the children `args` (`f` itself if they are its own)."""
    old = children(f)
    if len(old) == len(args) and all(a is b for a, b in zip(old, args, strict=True)):
        return f
    match f:
        case FNot():
            return FNot(args[0])
        case FAnd():
            return FAnd(tuple(args))
        case FOr():
            return FOr(tuple(args))
        case FImp():
            return FImp(args[0], args[1])
        case FIff():
            return FIff(args[0], args[1])
    raise AssertionError(f)


def map_leaves(f: F, fn: Callable[[F], F]) -> F:
    """`f` with every leaf replaced by `fn(leaf)`; shared subformulas stay shared."""
    return fold(f, fn, rebuild)


def _prime_leaf(f: F) -> F:
    match f:
        case BVar(name):
            return BVar(name, True)
        case Cmp(name, op, value):
            return Cmp(name, op, value, True)
        case Bit(name, index):
            return Bit(name, index, True)
        case Same():
            raise ValueError("cannot prime x' = x")
    return f


def prime(f: F) -> F:
    """`f` with every variable primed (the X operator pushed to the leaves)."""
    return map_leaves(f, _prime_leaf)


def expand_same(f: F, ranges: dict[str, tuple[int, int]]) -> F:
    """Replace x' = x by a disjunction over x's domain (for tools without it, e.g. gr1py)."""
    def leaf(g: F) -> F:
        if isinstance(g, Same):
            lo, hi = ranges[g.name]
            return disj([conj([eq(g.name, v), eq(g.name, v, True)]) for v in range(lo, hi + 1)])
        return g

    return map_leaves(f, leaf)


def expand_bits(f: F, ranges: dict[str, tuple[int, int]]) -> F:
    """Replace each bit of an integer (`Bit`) by the values of the integer that have it.

    For tools that compare integers only with numbers (TuLiP's text, gr1c); the result
    grows with the integer's range (bit 0 of a 16-bit integer is 32 768 intervals).
    """
    def leaf(g: F) -> F:
        if isinstance(g, Bit):
            lo, hi = ranges[g.name]
            return in_set(g.name, [v for v in range(lo, hi + 1) if ((v - lo) >> g.index) & 1],
                          g.primed)
        return g

    return map_leaves(f, leaf)


def variables(f: F) -> set[tuple[str, bool]]:
    """(name, primed) pairs that occur in `f`."""
    Names = frozenset[tuple[str, bool]]

    def leaf(g: F) -> Names:
        match g:
            case BVar(name, primed) | Cmp(name, _, _, primed) | Bit(name, _, primed):
                return Names({(name, primed)})
            case Same(name):
                return Names({(name, False), (name, True)})
        return Names()

    def node(_: F, kids: list[Names]) -> Names:
        return Names().union(*kids)

    out: Names = fold(f, leaf, node)
    return set(out)


def dag_size(f: F) -> int:
    """Number of distinct nodes of `f` (shared subformulas counted once)."""
    count = 0

    def leaf(_: F) -> None:
        nonlocal count
        count += 1

    def node(_: F, __: list[None]) -> None:
        nonlocal count
        count += 1

    fold(f, leaf, node)
    return count


def tree_size(f: F) -> int:
    """Number of nodes of `f` written out as a tree (each use of a shared part counted)."""
    return fold(f, lambda _: 1, lambda _, kids: 1 + sum(kids))


def shared(f: F) -> set[int]:
    """Ids of the composite nodes of `f` that are children of more than one node (or twice)."""
    uses: dict[int, int] = {}

    def node(g: F, _: list[None]) -> None:
        for c in children(g):
            if isinstance(c, _COMPOSITE):
                uses[id(c)] = uses.get(id(c), 0) + 1

    fold(f, lambda _: None, node)
    return {k for k, n in uses.items() if n > 1}


# --- printing ---------------------------------------------------------------
def _leaf_text(name: str, primed: bool, body: str) -> str:
    return f"(X ({body}))" if primed else f"({body})" if " " in body else body


def to_text(f: F, chunk: int = 16, names: Mapping[str, str] | None = None) -> str:
    """TuLiP formula text; long and/or chains are nested in balanced groups.

    `names` renames variables for display (an imported file's own names). A formula
    whose tree has more than `TEXT_NODES` nodes (a DAG with many shared parts) is
    written with its shared parts named: ``let $0 = ...; $1 = ... in ...``, which is
    linear in its size but not TuLiP syntax.
    """
    def n(name: str) -> str:
        return names.get(name, name) if names else name

    def leaf(g: F) -> str:
        match g:
            case Lit(value):
                return "True" if value else "False"
            case BVar(name, primed):
                return f"(X {n(name)})" if primed else n(name)
            case Cmp(name, op, value, primed):
                return _leaf_text(n(name), primed, f"{n(name)} {op} {value}")
            case Same(name):
                return f"((X {n(name)}) = {n(name)})"
            case Bit(name, index, primed):
                return f"(X {n(name)}@{index})" if primed else f"{n(name)}@{index}"
        raise AssertionError(g)

    def text(g: F, kids: list[str]) -> str:
        match g:
            case FNot():
                return f"!{_wrap(kids[0])}"
            case FAnd():
                return _chain(" & ", kids, chunk)
            case FOr():
                return _chain(" | ", kids, chunk)
            case FImp():
                return f"{_wrap(kids[0])} -> {_wrap(kids[1])}"
            case FIff():
                return f"{_wrap(kids[0])} <-> {_wrap(kids[1])}"
        raise AssertionError(g)

    if tree_size(f) <= TEXT_NODES:
        return fold(f, leaf, text)
    named = shared(f)
    defs: list[str] = []

    def text_or_name(g: F, kids: list[str]) -> str:
        body = text(g, kids)
        if id(g) not in named:
            return body
        defs.append(f"${len(defs)} = {body}")
        return f"${len(defs) - 1}"

    root = fold(f, leaf, text_or_name)
    return f"let {'; '.join(defs)} in {root}"


def _wrap(s: str) -> str:
    if s.startswith("(") and _balanced_outer(s):
        return s
    if " " not in s or s.startswith("!"):
        return s if " " not in s else f"({s})"
    return f"({s})"


def _balanced_outer(s: str) -> bool:
    depth = 0
    for i, ch in enumerate(s):
        depth += ch == "("
        depth -= ch == ")"
        if depth == 0 and i < len(s) - 1:
            return False
    return True


def _chain(op: str, parts: list[str], chunk: int) -> str:
    parts = [_wrap(p) for p in parts]
    while len(parts) > chunk:
        parts = [f"({op.join(parts[i:i + chunk])})" for i in range(0, len(parts), chunk)]
    return op.join(parts)


# --- BDDs -------------------------------------------------------------------
def to_bdd(f: F, space: Any, cache: dict[Any, Any] | None = None) -> Any:
    """Build the BDD of `f` in `space` (an `incsym.symbolic.Space`, or an omega
    automaton, which is then viewed as one), leaves from the bits directly."""
    from incsym.symbolic.core import Space

    if not isinstance(space, Space):
        space = Space(space)
    cache = {} if cache is None else cache
    return _bdd(f, space, cache)


def _leaf_bdd(f: F, sp: Any, cache: dict[Any, Any]) -> Any:
    # leaves by value, so equal comparisons are built once
    if f in cache:
        return cache[f]
    match f:
        case Lit(value):
            u = sp.true if value else sp.false
        case BVar(name, primed):
            u = sp.boolean(name, primed)
        case Cmp(name, op, value, primed):
            u = sp.cmp(name, op, value, primed)
        case Same(name):
            u = sp.same(name)
        case Bit(name, index, primed):
            bits = _offset_bits(sp, f"{name}'" if primed else name, cache)
            u = bits[index] if index < len(bits) else sp.false
        case _:
            raise AssertionError(f)
    cache[f] = u
    return u


def _offset_bits(sp: Any, var: str, cache: dict[Any, Any]) -> list[Any]:
    """The bits of ``var - lo`` (least significant first) from the bits of `var`.

    The core stores a nonnegative integer's own value; slugs the offset from the
    declared lower bound. ``x - lo`` is a ripple-borrow subtraction of a constant.
    """
    key = ("offset bits", var)
    if key not in cache:
        v = sp.var(var)
        assert v.kind == "int", var
        lo = v.lo
        out, borrow = [], sp.false
        for j, b in enumerate(sp.bits_of(var)):
            x = sp.lit(b)
            if (lo >> j) & 1:
                out.append(x.equiv(borrow))  # x - 1 - borrow, bit j
                borrow = ~x | borrow
            else:
                out.append(~x.equiv(borrow))
                borrow = ~x & borrow
        cache[key] = out
    bits: list[Any] = cache[key]
    return bits


_BY_ID = object()  # key of the per-node memo inside a `to_bdd` cache


def _bdd(f: F, sp: Any, cache: dict[Any, Any]) -> Any:
    # composite nodes by identity (a frozen dataclass hashes its whole subtree on
    # every lookup), through `fold`: no recursion, each shared node once
    memo: dict[int, tuple[Any, F]] = cache.setdefault(_BY_ID, {})

    def node(g: F, us: list[Any]) -> Any:
        match g:
            case FNot():
                return ~us[0]
            case FAnd():
                return sp.conj(us)
            case FOr():
                return sp.disj(us)
            case FImp():
                return ~us[0] | us[1]
            case FIff():
                return us[0].equiv(us[1])
        raise AssertionError(g)

    return fold(f, lambda g: _leaf_bdd(g, sp, cache), node, memo)
