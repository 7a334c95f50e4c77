"""Parse rule expressions into the `ast` dataclasses.

The grammar is the lark LALR grammar `grammar.lark`. Well-formed expressions
are read by `_quick`, a recursive-descent reader of the same grammar and
tokens (no lark import: lark is about a quarter of a small `incsym synth`
run's imports, and the reader is faster per rule); an expression it does
not accept goes to lark, whose answer (the AST or the syntax error) is the
reference. A property test compares the two on generated expressions.
"""

from __future__ import annotations

import hashlib
import re
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING

from incsym.cache import entry, publishing
from incsym.expr.ast import And, Atom, Const, Expr, Iff, Implies, Next, Not, Or

if TYPE_CHECKING:
    import lark


class ExprSyntaxError(ValueError):
    """A malformed expression; `column` is 1-based."""

    def __init__(self, message: str, column: int) -> None:
        super().__init__(message)
        self.column = column


@cache
def _parser() -> lark.Lark:
    """The LALR parser, from incsym's cache when built before (see incsym.cache)."""
    import lark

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


# grammar.lark's terminals in the order lark's lexer tries them (priority, then
# width): NEXT (3); TRUE, FALSE, FUNC (2); NAME and NUMBER; the literals. The
# whitespace is common.WS. A token the grammar does not expect where it stands
# sends the expression to lark, so lark's contextual lexer is never second-guessed.
_TOKEN = re.compile(r"""
    (?P<ws>[ \t\f\r\n]+)
  | (?P<NEXT>X(?![A-Za-z0-9_]))
  | (?P<TRUE>(?:true|TRUE)(?![A-Za-z0-9_]))
  | (?P<FALSE>(?:false|FALSE)(?![A-Za-z0-9_]))
  | (?P<FUNC>exactly(?=\s*\())
  | (?P<NAME>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<NUMBER>[0-9]+(?:\.[0-9]+)?)
  | (?P<op><->|->|\.\.|[|&!()@])
""", re.VERBOSE)
_NAMELIKE = ("NEXT", "TRUE", "FALSE", "FUNC")  # tokens that are also NAMEs
_QUICK_DEPTH = 60  # deeper nesting goes to lark (and its depth checks)


class _Unread(Exception):
    """`_quick` does not accept the expression (lark decides)."""


def _tokens(text: str) -> list[tuple[str, str, int]]:
    """(kind, text, column) of each token, then ("$END", "", 0)."""
    out: list[tuple[str, str, int]] = []
    pos, line_start, n = 0, 0, len(text)
    while pos < n:
        m = _TOKEN.match(text, pos)
        if m is None:
            raise _Unread
        kind = m.lastgroup
        assert kind is not None
        if kind == "ws":
            nl = m.group().rfind("\n")
            if nl >= 0:
                line_start = pos + nl + 1
        else:
            out.append((m.group() if kind == "op" else kind, m.group(), pos - line_start + 1))
        pos = m.end()
    out.append(("$END", "", 0))
    return out


class _Reader:
    """Recursive descent over grammar.lark, building what lark's `_Build` builds."""

    def __init__(self, toks: list[tuple[str, str, int]]) -> None:
        self.toks = toks
        self.i = 0
        self.depth = 0

    def peek(self) -> str:
        return self.toks[self.i][0]

    def take(self, kind: str) -> tuple[str, str, int]:
        tok = self.toks[self.i]
        if tok[0] != kind:
            raise _Unread
        self.i += 1
        return tok

    def iff(self) -> Expr:  # imp ("<->" imp)*, folded to the left
        self.depth += 1
        if self.depth > _QUICK_DEPTH:
            raise _Unread
        out = self.imp()
        while self.peek() == "<->":
            self.i += 1
            out = Iff(out, self.imp())
        self.depth -= 1
        return out

    def imp(self) -> Expr:  # or_ ("->" imp)?
        left = self.or_()
        if self.peek() != "->":
            return left
        self.i += 1
        self.depth += 1
        if self.depth > _QUICK_DEPTH:
            raise _Unread
        right = self.imp()
        self.depth -= 1
        return Implies(left, right)

    def or_(self) -> Expr:
        kids = [self.and_()]
        while self.peek() == "|":
            self.i += 1
            kids.append(self.and_())
        return kids[0] if len(kids) == 1 else Or(tuple(kids))

    def and_(self) -> Expr:
        kids = [self.unary()]
        while self.peek() == "&":
            self.i += 1
            kids.append(self.unary())
        return kids[0] if len(kids) == 1 else And(tuple(kids))

    def unary(self) -> Expr:
        kind = self.peek()
        if kind not in ("!", "NEXT"):
            return self.primary()
        self.i += 1
        self.depth += 1
        if self.depth > _QUICK_DEPTH:
            raise _Unread
        arg = self.unary()
        self.depth -= 1
        return Not(arg) if kind == "!" else Next(arg)

    def primary(self) -> Expr:
        kind, _, _ = self.toks[self.i]
        if kind == "(":
            self.i += 1
            inner = self.iff()
            self.take(")")
            return inner
        if kind in ("TRUE", "FALSE"):
            self.i += 1
            return Const(kind == "TRUE")
        exact = kind == "FUNC"
        if exact:
            self.i += 1
            self.take("(")
            # only a NAME can follow here, so lark's contextual lexer reads `X`,
            # `true`, ... as names
            if self.peek() in _NAMELIKE:
                self.toks[self.i] = ("NAME", *self.toks[self.i][1:])
        _, name, column = self.take("NAME")
        if exact:
            self.take(")")
        lo = hi = None
        if self.peek() == "@":
            self.i += 1
            lo = hi = float(self.take("NUMBER")[1])
            if self.peek() == "..":
                self.i += 1
                hi = float(self.take("NUMBER")[1])
        return Atom(name, lo, hi, exact, column)


def _quick(text: str) -> Expr | None:
    """The AST of a well-formed `text` as lark builds it, or None (then lark decides)."""
    try:
        reader = _Reader(_tokens(text))
        out = reader.iff()
        reader.take("$END")
    except _Unread:
        return None
    return out


@cache
def _builder() -> lark.Transformer[lark.Token, Expr]:
    """lark's tree -> the AST (a `lark.Transformer`, defined on first use)."""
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

    return _Build()


def parse(text: str) -> Expr:
    """Return the AST of `text`, or raise `ExprSyntaxError` naming the column."""
    if not isinstance(text, str) or not text.strip():
        raise ExprSyntaxError("empty expression", 1)
    quick = _quick(text)
    if quick is not None and _depth(quick) <= MAX_DEPTH:
        return quick
    return parse_with_lark(text)


def parse_with_lark(text: str) -> Expr:
    """`parse` by lark alone (the reference `_quick` is tested against)."""
    import lark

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
        result = _builder().transform(tree)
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
