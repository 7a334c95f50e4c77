"""A direct parser of the rule language for well-formed expressions (issue 23, row 5).

lark's LALR parser takes about 80 us a token here: one formula of 200,000
conjuncts (1.2 million tokens, 3.2 MB, under the 8 MiB input limit) took over
60 s. `parse_fast` reads the same grammar (`grammar.lark`) with one regular
expression for the tokens and precedence climbing, about 20 times faster.

It returns the AST lark's parser and `parser._Build` give, or raises `Fallback`
for anything it does not accept: every malformed expression, and well-formed
ones nested deeper than `MAX_NESTING` (parentheses and prefix operators). The
caller then runs lark's parser, whose error messages (columns, the expected
tokens) stay the only ones. tests/test_expr.py compares the two parsers on
generated expressions, also malformed ones.

Token rules mirrored from grammar.lark and lark's contextual lexer:

* whitespace is ``[ \\t\\f\\r\\n]`` (lark's ``common.WS``); any other character
  outside a token makes lark fail;
* ``X`` is NEXT, ``true``/``TRUE`` and ``false``/``FALSE`` are constants and
  ``exactly`` before ``(`` is the function, where a primary may start; inside
  ``exactly( )`` only a NAME fits, so there lark's contextual lexer reads
  ``X``, ``true`` and ``exactly`` as names too;
* NUMBER is ``[0-9]+(\\.[0-9]+)?``; a column is 1-based within its line.
"""

from __future__ import annotations

import re

from incsym.expr.ast import And, Atom, Const, Expr, Iff, Implies, Next, Not, Or

#: Parentheses and prefix operators nested deeper than this are left to lark.
MAX_NESTING = 60

_TOKEN = re.compile(r"(?P<ws>[ \t\f\r\n]+)|(?P<op><->|->|\.\.|[|&!()@])"
                    r"|(?P<num>[0-9]+(?:\.[0-9]+)?)|(?P<name>[A-Za-z_][A-Za-z0-9_]*)")
_FUNC_AFTER = re.compile(r"[ \t\f\r\n]*\(")


class Fallback(Exception):
    """Not accepted here: lark decides (and words any error)."""


def _tokens(text: str) -> tuple[list[str], list[str], list[int]]:
    """Kinds (an operator itself, "num", "name", "X", "true", "false", "func", "$END"),
    texts and 1-based columns of `text`'s tokens."""
    kinds: list[str] = []
    texts: list[str] = []
    cols: list[int] = []
    pos, end = 0, len(text)
    line_start = 0
    match = _TOKEN.match
    while pos < end:
        m = match(text, pos)
        if m is None:
            raise Fallback
        kind = m.lastgroup
        tok = m.group()
        if kind == "ws":
            nl = tok.rfind("\n")
            if nl >= 0:
                line_start = pos + nl + 1
        else:
            if kind == "op":
                kind = tok
            elif kind == "name":
                if tok == "X":
                    kind = "X"
                elif tok in ("true", "TRUE"):
                    kind = "true"
                elif tok in ("false", "FALSE"):
                    kind = "false"
                elif tok == "exactly" and _FUNC_AFTER.match(text, m.end()):
                    kind = "func"
            kinds.append(kind)  # type: ignore[arg-type]
            texts.append(tok)
            cols.append(pos - line_start + 1)
        pos = m.end()
    kinds.append("$END")
    texts.append("")
    cols.append(0)
    return kinds, texts, cols


#: What a name-like token is inside ``exactly( )``, where only NAME fits.
_NAMELIKE = ("name", "X", "true", "false", "func")


class _Parser:
    def __init__(self, text: str) -> None:
        self.kinds, self.texts, self.cols = _tokens(text)
        self.i = 0
        self.nesting = 0

    def expect(self, kind: str) -> None:
        if self.kinds[self.i] != kind:
            raise Fallback
        self.i += 1

    def iff(self) -> Expr:
        out = self.imp()
        while self.kinds[self.i] == "<->":
            self.i += 1
            out = Iff(out, self.imp())
        return out

    def imp(self) -> Expr:
        left = self.or_()
        if self.kinds[self.i] != "->":
            return left
        self.i += 1
        self._deeper()
        right = self.imp()
        self.nesting -= 1
        return Implies(left, right)

    def or_(self) -> Expr:
        first = self.and_()
        if self.kinds[self.i] != "|":
            return first
        args = [first]
        while self.kinds[self.i] == "|":
            self.i += 1
            args.append(self.and_())
        return Or(tuple(args))

    def and_(self) -> Expr:
        first = self.unary()
        if self.kinds[self.i] != "&":
            return first
        args = [first]
        while self.kinds[self.i] == "&":
            self.i += 1
            args.append(self.unary())
        return And(tuple(args))

    def _deeper(self) -> None:
        self.nesting += 1
        if self.nesting > MAX_NESTING:
            raise Fallback

    def unary(self) -> Expr:
        kind = self.kinds[self.i]
        if kind == "!" or kind == "X":
            self.i += 1
            self._deeper()
            arg = self.unary()
            self.nesting -= 1
            return Not(arg) if kind == "!" else Next(arg)
        return self.primary()

    def primary(self) -> Expr:
        kind = self.kinds[self.i]
        if kind == "(":
            self.i += 1
            self._deeper()
            inner = self.iff()
            self.nesting -= 1
            self.expect(")")
            return inner
        if kind == "true" or kind == "false":
            self.i += 1
            return Const(kind == "true")
        if kind == "func":
            self.i += 1
            self.expect("(")
            if self.kinds[self.i] not in _NAMELIKE:
                raise Fallback
            name, col = self.texts[self.i], self.cols[self.i]
            self.i += 1
            self.expect(")")
            lo, hi = self.at()
            return Atom(name, lo, hi, True, col)
        if kind == "name":
            name, col = self.texts[self.i], self.cols[self.i]
            self.i += 1
            lo, hi = self.at()
            return Atom(name, lo, hi, False, col)
        raise Fallback

    def at(self) -> tuple[float | None, float | None]:
        if self.kinds[self.i] != "@":
            return None, None
        self.i += 1
        if self.kinds[self.i] != "num":
            raise Fallback
        lo = float(self.texts[self.i])
        self.i += 1
        if self.kinds[self.i] != "..":
            return lo, lo
        self.i += 1
        if self.kinds[self.i] != "num":
            raise Fallback
        hi = float(self.texts[self.i])
        self.i += 1
        return lo, hi


def parse_fast(text: str) -> Expr:
    """The AST of the well-formed expression `text`, else `Fallback` (see the module)."""
    p = _Parser(text)
    out = p.iff()
    if p.kinds[p.i] != "$END":
        raise Fallback
    return out
