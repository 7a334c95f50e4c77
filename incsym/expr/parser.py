"""Parse rule expressions with a lark LALR grammar into the `ast` dataclasses."""

from __future__ import annotations

import hashlib
from functools import cache
from importlib import resources

import lark

from incsym.cache import entry, publishing
from incsym.expr.ast import And, Atom, Const, Expr, Iff, Implies, Next, Not, Or


class ExprSyntaxError(ValueError):
    """A malformed expression; `column` is 1-based."""

    def __init__(self, message: str, column: int) -> None:
        super().__init__(message)
        self.column = column


@cache
def _parser() -> lark.Lark:
    """The LALR parser, from incsym's cache when built before (see incsym.cache)."""
    text = resources.files("incsym.expr").joinpath("grammar.lark").read_text()
    options = {"parser": "lalr", "propagate_positions": True}
    key = hashlib.sha256(f"{lark.__version__}\n{sorted(options.items())}\n{text}".encode())
    where = entry("lark", f"expr-{key.hexdigest()[:24]}")
    if where is not None:
        try:
            with open(where / "parser.pickle", "rb") as f:
                return lark.Lark.load(f)
        except Exception:  # absent, damaged or foreign: build it again
            pass
    parser = lark.Lark(text, **options)  # type: ignore[arg-type]
    if where is not None:
        try:
            with publishing(where) as tmp, open(tmp / "parser.pickle", "wb") as f:
                parser.save(f)
        except OSError:
            pass
    return parser


def _num(tok: lark.Token) -> float:
    return float(tok)


class _Build(lark.Transformer[lark.Token, Expr]):
    def true(self, _: list[object]) -> Expr:
        return Const(True)

    def false(self, _: list[object]) -> Expr:
        return Const(False)

    def not_(self, kids: list[Expr]) -> Expr:
        return Not(kids[0])

    def next_(self, kids: list[object]) -> Expr:
        arg = kids[-1]
        assert not isinstance(arg, lark.Token)
        return Next(arg)  # type: ignore[arg-type]

    def and_(self, kids: list[Expr]) -> Expr:
        return And(tuple(kids))

    def or_(self, kids: list[Expr]) -> Expr:
        return Or(tuple(kids))

    def imp(self, kids: list[Expr]) -> Expr:
        return Implies(kids[0], kids[1])

    def iff(self, kids: list[Expr]) -> Expr:
        out = kids[0]
        for k in kids[1:]:
            out = Iff(out, k)
        return out

    def at(self, kids: list[lark.Token]) -> tuple[float, float]:
        lo = _num(kids[0])
        hi = _num(kids[1]) if len(kids) > 1 else lo
        return (lo, hi)

    def atom(self, kids: list[object]) -> Expr:
        name = kids[0]
        assert isinstance(name, lark.Token)
        lo = hi = None
        if len(kids) > 1:
            lo, hi = kids[1]  # type: ignore[misc]
        return Atom(str(name), lo, hi, False, name.column or 0)

    def func(self, kids: list[object]) -> Expr:
        name = kids[1]
        assert isinstance(name, lark.Token)
        lo = hi = None
        if len(kids) > 2:
            lo, hi = kids[2]  # type: ignore[misc]
        return Atom(str(name), lo, hi, True, name.column or 0)


def parse(text: str) -> Expr:
    """Return the AST of `text`, or raise `ExprSyntaxError` naming the column."""
    if not isinstance(text, str) or not text.strip():
        raise ExprSyntaxError("empty expression", 1)
    try:
        tree = _parser().parse(text)
    except lark.exceptions.UnexpectedCharacters as exc:
        pos = exc.pos_in_stream or 0
        raise ExprSyntaxError(
            f'unexpected character "{text[pos]}" at column {exc.column}', exc.column
        ) from None
    except lark.exceptions.UnexpectedToken as exc:
        tok = exc.token
        if tok.type == "$END":
            raise ExprSyntaxError("the expression ends too early", len(text) + 1) from None
        expected = sorted(_pretty(t) for t in exc.expected)
        raise ExprSyntaxError(
            f'unexpected "{tok}" at column {tok.column}; expected one of: {", ".join(expected)}',
            tok.column or 0,
        ) from None
    except lark.exceptions.UnexpectedEOF:
        raise ExprSyntaxError("the expression ends too early", len(text) + 1) from None
    try:
        result = _Build().transform(tree)
    except RecursionError:
        raise ExprSyntaxError(f"the expression is nested too deeply (more than "
                              f"{MAX_DEPTH} levels)", 1) from None
    if isinstance(result, lark.Tree | tuple):  # pragma: no cover - grammar guarantees
        raise ExprSyntaxError("malformed expression", 1)
    if _depth(result) > MAX_DEPTH:
        raise ExprSyntaxError(f"the expression is nested too deeply (more than {MAX_DEPTH} "
                              "levels)", 1)
    return result


MAX_DEPTH = 100


def _depth(e: Expr) -> int:
    """Nesting depth of an AST, computed without recursion."""
    from incsym.expr.ast import And, Iff, Implies, Next, Not, Or

    best = 0
    stack: list[tuple[Expr, int]] = [(e, 1)]
    while stack:
        node, d = stack.pop()
        best = max(best, d)
        match node:
            case Not(arg) | Next(arg):
                stack.append((arg, d + 1))
            case And(args) | Or(args):
                stack.extend((a, d + 1) for a in args)
            case Implies(left, right) | Iff(left, right):
                stack += [(left, d + 1), (right, d + 1)]
            case _:
                pass
    return best


_PRETTY = {
    "NAME": "a name",
    "NUMBER": "a number",
    "LPAR": "(",
    "RPAR": ")",
    "BANG": "!",
    "NEXT": "X",
    "TRUE": "true",
    "FALSE": "false",
    "FUNC": "exactly(...)",
    "AMPERSAND": "&",
    "VBAR": "|",
    "AT": "@",
    "__ANON_0": "<->",
    "__ANON_1": "->",
    "__ANON_2": "..",
}


def _pretty(t: str) -> str:
    return _PRETTY.get(t, t)
