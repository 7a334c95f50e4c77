"""Low-level GR(1) formulas over finite-domain variables, and their printers.

The translator lowers rule expressions and generated assumptions to this AST;
`to_text` prints TuLiP syntax (``X`` for next), `to_bdd` builds one BDD per node
in omega's automaton (balanced, so long conjunctions never recurse deeply).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any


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


F = Lit | BVar | Cmp | Same | FNot | FAnd | FOr | FImp | FIff
TRUE = Lit(True)
FALSE = Lit(False)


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


def prime(f: F) -> F:
    """`f` with every variable primed (the X operator pushed to the leaves)."""
    match f:
        case Lit():
            return f
        case BVar(name):
            return BVar(name, True)
        case Cmp(name, op, value):
            return Cmp(name, op, value, True)
        case Same():
            raise ValueError("cannot prime x' = x")
        case FNot(arg):
            return FNot(prime(arg))
        case FAnd(args):
            return FAnd(tuple(prime(a) for a in args))
        case FOr(args):
            return FOr(tuple(prime(a) for a in args))
        case FImp(left, right):
            return FImp(prime(left), prime(right))
        case FIff(left, right):
            return FIff(prime(left), prime(right))
    raise AssertionError(f)


def expand_same(f: F, ranges: dict[str, tuple[int, int]]) -> F:
    """Replace x' = x by a disjunction over x's domain (for tools without it, e.g. gr1py)."""
    match f:
        case Same(name):
            lo, hi = ranges[name]
            return disj([conj([eq(name, v), eq(name, v, True)]) for v in range(lo, hi + 1)])
        case Lit() | BVar() | Cmp():
            return f
        case FNot(arg):
            return FNot(expand_same(arg, ranges))
        case FAnd(args):
            return FAnd(tuple(expand_same(a, ranges) for a in args))
        case FOr(args):
            return FOr(tuple(expand_same(a, ranges) for a in args))
        case FImp(left, right):
            return FImp(expand_same(left, ranges), expand_same(right, ranges))
        case FIff(left, right):
            return FIff(expand_same(left, ranges), expand_same(right, ranges))
    raise AssertionError(f)


def variables(f: F) -> set[tuple[str, bool]]:
    """(name, primed) pairs that occur in `f`."""
    match f:
        case Lit():
            return set()
        case BVar(name, primed) | Cmp(name, _, _, primed):
            return {(name, primed)}
        case Same(name):
            return {(name, False), (name, True)}
        case FNot(arg):
            return variables(arg)
        case FAnd(args) | FOr(args):
            out: set[tuple[str, bool]] = set()
            for a in args:
                out |= variables(a)
            return out
        case FImp(left, right) | FIff(left, right):
            return variables(left) | variables(right)
    raise AssertionError(f)


# --- printing ---------------------------------------------------------------
def _leaf_text(name: str, primed: bool, body: str) -> str:
    return f"(X ({body}))" if primed else f"({body})" if " " in body else body


def to_text(f: F, chunk: int = 16, names: Mapping[str, str] | None = None) -> str:
    """TuLiP formula text; long and/or chains are nested in balanced groups.

    `names` renames variables for display (an imported file's own names).
    """
    def n(name: str) -> str:
        return names.get(name, name) if names else name

    match f:
        case Lit(value):
            return "True" if value else "False"
        case BVar(name, primed):
            return f"(X {n(name)})" if primed else n(name)
        case Cmp(name, op, value, primed):
            return _leaf_text(n(name), primed, f"{n(name)} {op} {value}")
        case Same(name):
            return f"((X {n(name)}) = {n(name)})"
        case FNot(arg):
            return f"!{_wrap(to_text(arg, chunk, names))}"
        case FAnd(args):
            return _chain(" & ", [to_text(a, chunk, names) for a in args], chunk)
        case FOr(args):
            return _chain(" | ", [to_text(a, chunk, names) for a in args], chunk)
        case FImp(left, right):
            return (f"{_wrap(to_text(left, chunk, names))} -> "
                    f"{_wrap(to_text(right, chunk, names))}")
        case FIff(left, right):
            return (f"{_wrap(to_text(left, chunk, names))} <-> "
                    f"{_wrap(to_text(right, chunk, names))}")
    raise AssertionError(f)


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
def to_bdd(f: F, aut: Any, cache: dict[Any, Any] | None = None) -> Any:
    """Build the BDD of `f` in omega automaton `aut`, leaves via `add_expr`."""
    cache = {} if cache is None else cache
    return _bdd(f, aut, cache)


def _balanced(items: list[Any], op: Callable[[Any, Any], Any]) -> Any:
    while len(items) > 1:
        nxt = [op(items[i], items[i + 1]) for i in range(0, len(items) - 1, 2)]
        if len(items) % 2:
            nxt.append(items[-1])
        items = nxt
    return items[0]


def _cmp_bdd(aut: Any, var: str, op: str, value: int) -> Any:
    """`var op value` built from the unsigned bits directly (omega's parser is slow)."""
    info = aut.vars.get(var, {})
    if info.get("type") != "int" or info.get("signed"):
        return aut.add_expr(f"{var} {op} {value}")
    bits = [aut.bdd.var(b) for b in info["bitnames"]]  # least significant first
    top = (1 << len(bits)) - 1
    if op == "=":
        if not 0 <= value <= top:
            return aut.false
        u = aut.true
        for i, b in enumerate(bits):
            u &= b if (value >> i) & 1 else ~b
        return u
    if op == ">=":
        return ~_cmp_bdd(aut, var, "<=", value - 1)
    assert op == "<=", op
    if value < 0:
        return aut.false
    if value >= top:
        return aut.true
    u = aut.true  # comparison of the bits below i, built from the least significant up
    for i, b in enumerate(bits):
        u = (~b | u) if (value >> i) & 1 else (~b & u)
    return u


def _bdd(f: F, aut: Any, cache: dict[Any, Any]) -> Any:
    if f in cache:
        return cache[f]
    match f:
        case Lit(value):
            u = aut.true if value else aut.false
        case BVar(name, primed):
            u = aut.add_expr(f"{name}'" if primed else name)
        case Cmp(name, op, value, primed):
            u = _cmp_bdd(aut, f"{name}'" if primed else name, op, value)
        case Same(name):
            info = aut.vars.get(name, {})
            if info.get("type") == "int" and not info.get("signed"):
                u = aut.true
                for b, bp in zip(info["bitnames"], aut.vars[f"{name}'"]["bitnames"],
                                 strict=True):
                    u &= aut.bdd.var(b).equiv(aut.bdd.var(bp))
            else:
                u = aut.add_expr(f"{name}' = {name}")
        case FNot(arg):
            u = ~_bdd(arg, aut, cache)
        case FAnd(args):
            u = _balanced([_bdd(a, aut, cache) for a in args], lambda a, b: a & b)
        case FOr(args):
            u = _balanced([_bdd(a, aut, cache) for a in args], lambda a, b: a | b)
        case FImp(left, right):
            u = ~_bdd(left, aut, cache) | _bdd(right, aut, cache)
        case FIff(left, right):
            u = _bdd(left, aut, cache).equiv(_bdd(right, aut, cache))
        case _:
            raise AssertionError(f)
    cache[f] = u
    return u
