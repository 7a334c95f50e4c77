"""Integer arithmetic on bit vectors of formulas: intervals, adders and comparators (slugs' way)."""

from __future__ import annotations

from incsym.translate.formula import (
    FALSE,
    TRUE,
    Cmp,
    F,
    FIff,
    FNot,
    conj,
    disj,
    neg,
)


def holds(a: int, op: str, b: int) -> bool:
    return {"=": a == b, "!=": a != b, "<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[op]


def interval(name: str, first: int, last: int, primed: bool) -> F:
    if first == last:
        return Cmp(name, "=", first, primed)
    return conj([Cmp(name, ">=", first, primed), Cmp(name, "<=", last, primed)])


def xor(a: F, b: F) -> F:
    for x, y in ((a, b), (b, a)):
        if x == FALSE:
            return y
        if x == TRUE:
            return neg(y)
    return FNot(FIff(a, b))


def iff(a: F, b: F) -> F:
    return neg(xor(a, b))


def add(a: list[F], b: list[F]) -> list[F]:
    """Ripple-carry sum of two little-endian bit vectors (one bit wider, constants folded)."""
    n = max(len(a), len(b))
    a = a + [FALSE] * (n - len(a))
    b = b + [FALSE] * (n - len(b))
    out: list[F] = []
    carry: F = FALSE
    for x, y in zip(a, b, strict=True):
        half = xor(x, y)
        out.append(xor(half, carry))
        carry = disj([conj([x, y]), conj([carry, half])])
    if carry != FALSE:
        out.append(carry)
    return out


def compare_bits(a: list[F], op: str, b: list[F]) -> F:
    """``a op b`` for unsigned little-endian bit vectors."""
    n = max(len(a), len(b))
    a = a + [FALSE] * (n - len(a))
    b = b + [FALSE] * (n - len(b))

    def less(x: list[F], y: list[F]) -> F:
        lt: F = FALSE  # x < y on the bits below i
        for xi, yi in zip(x, y, strict=True):
            lt = disj([conj([neg(xi), yi]), conj([iff(xi, yi), lt])])
        return lt

    if op in ("=", "!="):
        same = conj([iff(x, y) for x, y in zip(a, b, strict=True)])
        return same if op == "=" else neg(same)
    if op == "<":
        return less(a, b)
    if op == "<=":
        return neg(less(b, a))
    if op == ">":
        return less(b, a)
    return neg(less(a, b))
