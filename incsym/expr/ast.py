"""AST of rule expressions: frozen dataclasses, resolved later by the translator."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Const:
    """`true` or `false`."""

    value: bool


@dataclass(frozen=True)
class Atom:
    """A name: action, tree symbol or keyword, optionally at a distance range.

    `exact` is True for ``exactly(sym)``: the knowledge is this node and no
    finer one. `lo`/`hi` bound the object's distance to the target when set.
    """

    name: str
    lo: float | None = None
    hi: float | None = None
    exact: bool = False
    column: int = 0

    def __str__(self) -> str:
        base = f"exactly({self.name})" if self.exact else self.name
        if self.lo is None:
            return base
        if self.lo == self.hi:
            return f"{base}@{_num(self.lo)}"
        return f"{base}@{_num(self.lo)}..{_num(self.hi)}"


def _num(x: float | None) -> str:
    assert x is not None
    return str(int(x)) if float(x).is_integer() else str(x)


@dataclass(frozen=True)
class Not:
    arg: Expr

    def __str__(self) -> str:
        return f"!{_paren(self.arg)}"


@dataclass(frozen=True)
class Next:
    arg: Expr

    def __str__(self) -> str:
        return f"X({self.arg})"


@dataclass(frozen=True)
class And:
    args: tuple[Expr, ...]

    def __str__(self) -> str:
        return " & ".join(_paren(a) for a in self.args)


@dataclass(frozen=True)
class Or:
    args: tuple[Expr, ...]

    def __str__(self) -> str:
        return " | ".join(_paren(a) for a in self.args)


@dataclass(frozen=True)
class Implies:
    left: Expr
    right: Expr

    def __str__(self) -> str:
        return f"{_paren(self.left)} -> {_paren(self.right)}"


@dataclass(frozen=True)
class Iff:
    left: Expr
    right: Expr

    def __str__(self) -> str:
        return f"{_paren(self.left)} <-> {_paren(self.right)}"


Expr = Const | Atom | Not | Next | And | Or | Implies | Iff


def _paren(e: Expr) -> str:
    if isinstance(e, Const | Atom | Not | Next):
        return str(e)
    return f"({e})"


def atoms(e: Expr) -> list[Atom]:
    """Every atom of `e`, left to right."""
    match e:
        case Atom():
            return [e]
        case Const():
            return []
        case Not(arg) | Next(arg):
            return atoms(arg)
        case And(args) | Or(args):
            return [a for x in args for a in atoms(x)]
        case Implies(left, right) | Iff(left, right):
            return atoms(left) + atoms(right)
    raise AssertionError(e)


def has_next(e: Expr) -> bool:
    """True if `e` contains the X operator."""
    match e:
        case Next():
            return True
        case Atom() | Const():
            return False
        case Not(arg):
            return has_next(arg)
        case And(args) | Or(args):
            return any(has_next(a) for a in args)
        case Implies(left, right) | Iff(left, right):
            return has_next(left) or has_next(right)
    raise AssertionError(e)
