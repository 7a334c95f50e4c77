"""Parse rule expressions with a lark LALR grammar into the `ast` dataclasses.

Well-formed expressions are read by `expr.fastparse` and never import lark
(15 to 20 ms of every process that reads a spec); lark is imported on the
first expression that needs it (a syntax error, deep nesting) or for its
tables.
"""

from __future__ import annotations

import hashlib
import json
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from incsym.expr.ast import And, Atom, Const, Expr, Iff, Implies, Next, Not, Or

if TYPE_CHECKING:
    import lark


class ExprSyntaxError(ValueError):
    """A malformed expression; `column` is 1-based."""

    def __init__(self, message: str, column: int) -> None:
        super().__init__(message)
        self.column = column


OPTIONS: dict[str, Any] = {"parser": "lalr", "propagate_positions": True}
TABLES = "tables.json"
TABLES_FORMAT = "incsym-lark-tables/1"


_HERE = Path(__file__).parent  # package data beside the module (importlib.resources: +2 ms)


def _grammar() -> str:
    return (_HERE / "grammar.lark").read_text(encoding="utf-8")


def _grammar_key(text: str) -> str:
    """What the shipped tables must have been built from: lark's version, the options and
    the grammar."""
    import lark

    return hashlib.sha256(f"{lark.__version__}\n{sorted(OPTIONS.items())}\n{text}".encode()
                          ).hexdigest()


@cache
def _parser() -> lark.Lark:
    """The LALR parser: its tables shipped with incsym (`tables_json`), or built here.

    The tables are package data (as trusted as the code) in a plain JSON
    encoding, read with lark's own deserializer, which builds only lark's
    grammar classes: nothing read can run code, and no cache is involved.
    Another lark version than the one that built them, or another grammar,
    builds the parser in this process instead (25 to 60 ms).
    """
    import lark

    text = _grammar()
    try:
        shipped = json.loads((_HERE / TABLES).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        shipped = None
    if isinstance(shipped, dict) and shipped.get("format") == TABLES_FORMAT and \
            shipped.get("key") == _grammar_key(text):
        loaded: lark.Lark = lark.Lark._load_from_dict(  # type: ignore[no-untyped-call]
            _decode(shipped["data"]), _decode(shipped["memo"]))
        return loaded
    return lark.Lark(text, **OPTIONS)


def tables_json() -> str:
    """The JSON text of the shipped tables for the installed lark and the grammar
    (written to incsym/expr/tables.json by `INCSYM_UPDATE_GOLDEN=1 pytest
    tests/test_expr.py`)."""
    import lark
    from lark.grammar import Rule
    from lark.lexer import TerminalDef

    text = _grammar()
    data, memo = lark.Lark(text, **OPTIONS).memo_serialize([TerminalDef, Rule])
    doc = {"format": TABLES_FORMAT, "lark": lark.__version__, "key": _grammar_key(text),
           "data": _encode(data), "memo": _encode(memo)}
    return json.dumps(doc, sort_keys=True, separators=(",", ":")) + "\n"


def _encode(x: Any) -> Any:
    """`x` (dicts with any keys, tuples, lists, scalars) as JSON that `_decode` restores."""
    if isinstance(x, dict):
        return {"d": [[_encode(k), _encode(v)] for k, v in x.items()]}
    if isinstance(x, tuple):
        return {"t": [_encode(v) for v in x]}
    if isinstance(x, list):
        return [_encode(v) for v in x]
    if x is None or isinstance(x, bool | int | float | str):
        return x
    raise TypeError(f"cannot encode {type(x).__name__} in the parser tables")


def _decode(x: Any) -> Any:
    if isinstance(x, dict):
        if "d" in x:
            return {_decode(k): _decode(v) for k, v in x["d"]}
        return tuple(_decode(v) for v in x["t"])
    if isinstance(x, list):
        return [_decode(v) for v in x]
    return x


@cache
def _build_class() -> Any:
    """lark's tree to the AST: a `lark.Transformer` subclass, defined on first use (so
    that importing this module imports no lark)."""
    import lark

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

    return _Build


def __getattr__(name: str) -> Any:
    """`parser._Build`, the transformer class (tests compare it with `fastparse`)."""
    if name == "_Build":
        return _build_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def parse(text: str) -> Expr:
    """Return the AST of `text`, or raise `ExprSyntaxError` naming the column."""
    if not isinstance(text, str) or not text.strip():
        raise ExprSyntaxError("empty expression", 1)
    from incsym.expr.fastparse import Fallback, parse_fast

    try:  # a well-formed expression, read directly (lark: about 80 us a token)
        result: Expr = parse_fast(text)
    except Fallback:  # malformed, or nested deeply: lark decides and words the error
        result = _parse_lark(text)
    if _depth(result) > MAX_DEPTH:
        raise ExprSyntaxError(f"the expression is nested too deeply (more than {MAX_DEPTH} "
                              "levels)", 1)
    return result


def _parse_lark(text: str) -> Expr:
    """`text` parsed by lark's LALR parser and `_Build` (raises `ExprSyntaxError`)."""
    import lark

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
        result: Expr | lark.Tree[Any] | tuple[Any, ...] = _build_class()().transform(tree)
    except RecursionError:
        raise ExprSyntaxError(f"the expression is nested too deeply (more than "
                              f"{MAX_DEPTH} levels)", 1) from None
    if isinstance(result, lark.Tree | tuple):  # pragma: no cover - grammar guarantees
        raise ExprSyntaxError("malformed expression", 1)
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
