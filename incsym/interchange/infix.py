"""The infix formulas of `.structuredslugs` (slugs' grammar.wi), parsed by recursive descent."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Protocol

from incsym.interchange.errors import InterchangeError
from incsym.model.spec import Part
from incsym.translate.formula import (
    FALSE,
    TRUE,
    F,
    FIff,
    conj,
    disj,
    imp,
    neg,
)

MAX_NESTING = 150  # unary operators and parentheses
_WORD = re.compile(r"[a-zA-Z_.'@]+[a-zA-Z0-9_.'@]*")
_NUM = re.compile(r"[0-9]+")
KEYWORDS = {"X", "F", "G", "U", "W", "FALSE", "TRUE", "next", "LEASTSIGNIFICANTBITOVERWRITES"}


class Reader(Protocol):
    """What the infix parser asks of the file being read (`structured._Structured`)."""

    file: str
    bool_aps: set[str]

    def bool_atom(self, t: Tok, primed: bool, p: Infix) -> F: ...

    def int_term(self, t: Tok, primed: bool, p: Infix) -> Sum: ...

    def compare(self, left: Sum, op: str, right: Sum) -> F: ...


@dataclass(frozen=True)
class Tok:
    kind: str  # word | boolID | numID | numeral | char | end
    text: str
    col: int


@dataclass
class Sum:
    """A sum of integer variables (by name and primed) and a constant."""

    terms: dict[tuple[str, bool], int]
    const: int


class Infix:
    """Recursive descent over grammar.wi for one line."""

    def __init__(self, line: str, lineno: int, col0: int, spec: Reader,
                 part: Part) -> None:
        self.spec = spec
        self.lineno = lineno
        self.part = part
        self.toks = self._tokenize(line, col0)
        self.i = 0
        self.depth = 0

    def _tokenize(self, line: str, col0: int) -> list[Tok]:
        out: list[Tok] = []
        pos = 0
        while pos < len(line):
            if line[pos].isspace():
                pos += 1
                continue
            m = _WORD.match(line, pos)
            if m:
                w = m.group(0)
                kind = ("word" if w in KEYWORDS else "boolID" if w in self.spec.bool_aps
                        else "numID")
                out.append(Tok(kind, w, col0 + pos))
                pos = m.end()
                continue
            m = _NUM.match(line, pos)
            if m:
                out.append(Tok("numeral", m.group(0), col0 + pos))
                pos = m.end()
                continue
            out.append(Tok("char", line[pos], col0 + pos))
            pos += 1
        out.append(Tok("end", "", col0 + len(line)))
        return out

    # --- helpers ------------------------------------------------------
    @property
    def tok(self) -> Tok:
        return self.toks[self.i]

    def at(self, *chars: str) -> bool:
        """Whether the next tokens are the single characters `chars`."""
        for k, c in enumerate(chars):
            t = self.toks[min(self.i + k, len(self.toks) - 1)]
            if t.kind != "char" or t.text != c:
                return False
        return True

    def error(self, t: Tok, msg: str) -> InterchangeError:
        return InterchangeError(self.spec.file, self.lineno, t.col, msg)

    def what(self, t: Tok) -> str:
        return "the end of the line" if t.kind == "end" else f'"{t.text}"'

    # --- formulas -----------------------------------------------------
    def parse(self) -> F:
        f = self.biimplication(False)
        if self.tok.kind != "end":
            raise self.error(self.tok, f"unexpected {self.what(self.tok)} after a complete "
                             "formula")
        return f

    def biimplication(self, primed: bool) -> F:
        f = self.implication(primed)
        while True:
            if self.at("<", "-", "-", ">"):
                self.i += 4
            elif self.at("<", "-", ">"):
                self.i += 3
            else:
                return f
            f = FIff(f, self.implication(primed))

    def implication(self, primed: bool) -> F:
        f = self.xor(primed)
        while True:
            if self.at("-", "-", ">"):
                self.i += 3
            elif self.at("-", ">"):
                self.i += 2
            else:
                return f
            f = imp(f, self.xor(primed))

    def xor(self, primed: bool) -> F:
        f = self.disjunction(primed)
        if self.at("^"):  # grammar.wi parses it, but compiler.py has no case for Xor
            raise self.error(self.tok, "slugs' compiler does not translate an infix \"^\" (its "
                             "parseSimpleFormula has no case for it); write the line in "
                             "slugsin prefix notation, e.g. \"^ a b\"")
        return f

    def disjunction(self, primed: bool) -> F:
        f = self.conjunction(primed)
        while True:
            if self.at("\\", "/") or self.at("|", "|"):
                self.i += 2
            elif self.at("|"):
                self.i += 1
            else:
                return f
            f = disj([f, self.conjunction(primed)])

    def conjunction(self, primed: bool) -> F:
        f = self.temporal(primed)
        while True:
            if self.at("/", "\\") or self.at("&", "&"):
                self.i += 2
            elif self.at("&"):
                self.i += 1
            else:
                return f
            f = conj([f, self.temporal(primed)])

    def temporal(self, primed: bool) -> F:
        f = self.unary(primed)
        if self.tok.kind == "word" and self.tok.text in ("U", "W"):
            raise self.error(self.tok, f'the temporal operator "{self.tok.text}" is not GR(1); '
                             "slugs' compiler refuses it")
        return f

    def unary(self, primed: bool) -> F:
        t = self.tok
        self.depth += 1
        try:
            if self.depth > MAX_NESTING:
                raise self.error(t, f"formula nested deeper than {MAX_NESTING} levels")
            return self._unary(primed)
        finally:
            self.depth -= 1

    def _unary(self, primed: bool) -> F:
        t = self.tok
        if self.at("!") or self.at("~"):
            self.i += 1
            return neg(self.unary(primed))
        if (t.kind == "word" and t.text in ("X", "next")) or self.at("(", ")"):
            self.i += 1 if t.kind == "word" else 2
            if primed:
                raise self.error(t, "a next operator inside another one (slugs allows one step)")
            return self.unary(True)
        if (t.kind == "word" and t.text in ("F", "G")) or self.at("<", ">") or \
                self.at("[", "]"):
            raise self.error(t, "temporal operators (F, G, <>, []) are not GR(1) parts; slugs' "
                             "compiler refuses them: write each part in its section")
        return self.atomic(primed)

    def atomic(self, primed: bool) -> F:
        t = self.tok
        if t.kind == "word" and t.text in ("TRUE", "FALSE"):
            self.i += 1
            return TRUE if t.text == "TRUE" else FALSE
        if t.kind == "boolID":
            self.i += 1
            if self.at("+") or self.at("*") or self.at("=") or self.at(">") or \
                    self.at("!", "=") or (self.at("<") and not self.at("<", "-")):
                raise self.error(t, f'"{t.text}" is Boolean; only integer variables and numbers '
                                 "take part in arithmetic")
            return self.spec.bool_atom(t, primed, self)
        if self.at("("):
            start = self.i
            try:  # a comparison that starts with a parenthesized number expression
                return self.calculation(primed)
            except InterchangeError:
                self.i = start
            self.i += 1
            f = self.biimplication(primed)
            self.expect(")", t)
            return f
        if self.at("["):
            self.i += 1
            f = self.biimplication(primed)
            self.expect("]", t)
            return f
        if t.kind in ("numID", "numeral"):
            return self.calculation(primed)
        raise self.error(t, f"expected a formula; got {self.what(t)}")

    def expect(self, c: str, opener: Tok) -> None:
        if not self.at(c):
            raise self.error(self.tok, f'expected "{c}" closing "{opener.text}" at column '
                             f"{opener.col}; got {self.what(self.tok)}")
        self.i += 1

    # --- comparisons ------------------------------------------------------
    def calculation(self, primed: bool) -> F:
        left = self.number(primed)
        t = self.tok
        op = None
        for chars, name in ((("!", "="), "!="), (("<", "="), "<="), ((">", "="), ">="),
                            (("=",), "="), (("<",), "<"), ((">",), ">")):
            if self.at(*chars) and not (name == "<" and self.at("<", "-")):
                op = name
                self.i += len(chars)
                break
        if op is None:
            raise self.error(t, f"expected a comparison (=, !=, <, <=, >, >=) after a number "
                             f"expression; got {self.what(t)}")
        right = self.number(primed)
        return self.spec.compare(left, op, right)

    def number(self, primed: bool) -> Sum:
        s = self.multiplicative(primed)
        while True:
            if self.at("+"):
                self.i += 1
                r = self.multiplicative(primed)
                for k, c in r.terms.items():
                    s.terms[k] = s.terms.get(k, 0) + c
                s.const += r.const
            elif self.at("-") and not self.at("-", ">") and not self.at("-", "-", ">"):
                raise self.error(self.tok, "subtraction is not supported by slugs' compiler "
                                 "(it refuses it for its semantic difficulties); move the term "
                                 "to the other side")
            else:
                return s

    def multiplicative(self, primed: bool) -> Sum:
        s = self.atomic_number(primed)
        if self.at("*"):
            raise self.error(self.tok, "multiplication is not supported by slugs' compiler")
        if self.tok.kind == "word" and self.tok.text == "LEASTSIGNIFICANTBITOVERWRITES":
            raise self.error(self.tok, "LEASTSIGNIFICANTBITOVERWRITES is not supported by incsym "
                             "(its meaning depends on slugs' bit widths)")
        return s

    def atomic_number(self, primed: bool) -> Sum:
        t = self.tok
        if t.kind == "numeral":
            self.i += 1
            return Sum({}, int(t.text))
        if t.kind == "numID":
            self.i += 1
            return self.spec.int_term(t, primed, self)
        if self.at("("):
            self.i += 1
            self.depth += 1
            try:  # the depth is restored on every exit (a speculative parse may fail)
                if self.depth > MAX_NESTING:
                    raise self.error(t, f"formula nested deeper than {MAX_NESTING} levels")
                s = self.number(primed)
            finally:
                self.depth -= 1
            self.expect(")", t)
            return s
        if t.kind == "boolID":
            raise self.error(t, f'"{t.text}" is Boolean; only integer variables and numbers '
                             "take part in arithmetic")
        raise self.error(t, f"expected a number, an integer variable or a parenthesis; got "
                         f"{self.what(t)}")
