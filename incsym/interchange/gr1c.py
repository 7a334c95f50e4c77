"""gr1c's specification format `.spc`: read it exactly as gr1c does, and write one.

The reader follows gr1c's own lexer and grammar (``src/gr1c_scan.l``,
``src/gr1c_parse.y`` at 5df3509) and its checks (``check_gr1c_form`` in
``src/util.c``):

- sections ``ENV:``, ``SYS:`` (variables, Boolean or ``x [0,n]``; the lower
  bound must be 0), ``ENVINIT:``, ``SYSINIT:`` (one formula), ``ENVTRANS:``,
  ``SYSTRANS:`` (``[] f & [] g ...``), ``ENVGOAL:``, ``SYSGOAL:``
  (``[]<> f & []<> g ...``), each ended by ``;`` and starting a line; ``#``
  starts a comment; an omitted section is empty, ``SYSGOAL:;`` is
  ``[]<>True``;
- formulas: ``True``, ``False``, variables, ``x'`` (in ``*TRANS`` only),
  ``x op n`` for ``op`` in ``= != < <= > >=`` (integer variables against
  numbers), ``!``, ``&``, ``|``, ``->``, ``<->`` and parentheses. ``&``,
  ``|`` and ``!`` share the tightest precedence and group to the left, so
  ``a | b & c`` is ``(a | b) & c`` and ``!a & b`` is ``(!a) & b``; ``->`` is
  looser and ``<->`` loosest, both grouping to the left (``a -> b -> c`` is
  ``(a -> b) -> c``). ``& []`` (on one line) starts the next conjunct, so
  ``[] a & b`` is one conjunct ``a & b``;
- ``ENVTRANS`` may prime only environment variables; a second ``ENVINIT``
  (``SYSINIT``) after one with a formula is an error; under the default
  initial condition ALL_ENV_EXIST_SYS_INIT, ``ENVINIT`` mentions only
  environment and ``SYSINIT`` only system variables; "no variables
  declared" is checked first, as gr1c does;
- a number with a decimal point is refused, a deliberate difference (gr1c's
  lexer takes ``[0-9]+([.][0-9]+)?`` and ``strtol`` silently drops the
  fraction); a last line that is a comment without a newline is refused, as
  gr1c's comment rule ``"#".*"\n"`` makes it a syntax error there.

Semantics (``check_realizable`` in ``src/solve.c``): the Mealy game in
which the system wins once the environment breaks ``ENVTRANS``; declared
ranges are enforced in the owner's init and transitions. ALL_ENV_EXIST_SYS_INIT
(the default) is realizable iff every initial environment state that admits
some initial system state admits a winning one; ALL_INIT (``-n ALL_INIT``) iff
every state satisfying both ``ENVINIT`` and ``SYSINIT`` is winning and there is
one.
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from incsym.interchange.errors import ExportError, InterchangeError
from incsym.interchange.foreign import (
    ForeignFormula,
    ForeignSpec,
    ForeignVar,
    build,
    read_source,
)
from incsym.interchange.formats import GR1C_INITS
from incsym.interchange.writers import MAX_NODES, check_exportable, refuse_gr1c_default
from incsym.model.spec import PARTS, Part
from incsym.quiet import deep_recursion
from incsym.translate.formula import (
    BVar,
    Cmp,
    F,
    FAnd,
    FIff,
    FImp,
    FNot,
    FOr,
    Lit,
    conj,
    disj,
    expand_bits,
    expand_same,
    fold,
    tree_size,
    variables,
)
from incsym.translate.gr1 import GR1Spec, Tagged

MAX_NESTING = 200  # parentheses and negations; deeper formulas are refused, located
KEYWORDS = {"ENV:": "E_VARS", "SYS:": "S_VARS", "ENVINIT:": "E_INIT", "ENVTRANS:": "E_TRANS",
            "ENVGOAL:": "E_GOAL", "SYSINIT:": "S_INIT", "SYSTRANS:": "S_TRANS",
            "SYSGOAL:": "S_GOAL"}
SECTION_PART: dict[str, Part] = {"E_INIT": "env_init", "S_INIT": "sys_init",
                                 "E_TRANS": "env_safety", "S_TRANS": "sys_safety",
                                 "E_GOAL": "env_prog", "S_GOAL": "sys_prog"}
SECTION_NAME = {v: k[:-1] for k, v in KEYWORDS.items()}
# the lexer's rules, in gr1c_scan.l's order (the longest match wins, ties go to the first)
_RULES: list[tuple[str, re.Pattern[str]]] = [
    ("AND_LIVENESS", re.compile(r"&[ \t]*\[\]<>")),
    ("AND_SAFETY", re.compile(r"&[ \t]*\[\]")),
    ("LIVENESS", re.compile(r"\[\]<>")),
    ("SAFETY", re.compile(r"\[\]")),
    ("EVENTUALLY", re.compile(r"<>")),
    ("OP", re.compile(r"<=|>=|!=|<->|->")),
    ("CHAR", re.compile(r"[()&|!=';,<>]")),
    ("NEWLINE", re.compile(r"\n")),
    ("CONST", re.compile(r"True|False")),
    ("KEYWORD", re.compile(r"[ \t\r]*(ENVINIT:|ENVTRANS:|ENVGOAL:|SYSINIT:|SYSTRANS:|"
                           r"SYSGOAL:|ENV:|SYS:)")),
    ("NAME", re.compile(r"[a-zA-Z_][a-zA-Z0-9_.]*")),
    ("NUMBER", re.compile(r"[0-9]+([.][0-9]+)?")),
    ("COMMENT", re.compile(r"#[^\n]*")),
    ("SPACE", re.compile(r"[ \t\r]+")),
]
_LETTERS = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_"
# the characters each rule can start with: at a position only those rules are tried
# (trying all 14 at every character made lexing a 4.6 MB SYSTRANS take 14 s)
_FIRST = {"AND_LIVENESS": "&", "AND_SAFETY": "&", "LIVENESS": "[", "SAFETY": "[",
          "EVENTUALLY": "<", "OP": "<>!-", "CHAR": "()&|!=';,<>", "NEWLINE": "\n",
          "CONST": "TF", "KEYWORD": " \t\rES", "NAME": _LETTERS, "NUMBER": "0123456789",
          "COMMENT": "#", "SPACE": " \t\r"}
_BY_FIRST = {c: [r for r in _RULES if c in _FIRST[r[0]]] for c in set("".join(_FIRST.values()))}


@dataclass(frozen=True)
class Tok:
    kind: str  # AND_LIVENESS AND_SAFETY LIVENESS SAFETY EVENTUALLY OP CHAR CONST KEYWORD
    #            NAME NUMBER OTHER EOF
    text: str
    line: int
    col: int
    start: int  # offsets into the file text
    end: int


def _lex(text: str, file: str) -> list[Tok]:
    out: list[Tok] = []
    pos, line, line_start = 0, 1, 0
    while pos < len(text):
        best: tuple[str, int] | None = None
        for kind, rx in _BY_FIRST.get(text[pos], ()):
            if kind == "KEYWORD" and pos != line_start:
                continue
            m = rx.match(text, pos)
            if m and (best is None or m.end() > best[1]):
                best = (kind, m.end())
        col = pos - line_start + 1
        if best is None:
            out.append(Tok("OTHER", text[pos], line, col, pos, pos + 1))
            pos += 1
            continue
        kind, end = best
        lexeme = text[pos:end]
        if kind == "NEWLINE":
            line += 1
            line_start = end
        elif kind == "KEYWORD":
            word = lexeme.strip(" \t\r")
            start = end - len(word)
            out.append(Tok(KEYWORDS[word], word, line, start - line_start + 1, start, end))
        elif kind == "COMMENT" and end == len(text):
            raise InterchangeError(file, line, col, "a comment ends with a newline in gr1c (its "
                                   "lexer's rule is \"#\".*\"\\n\", so gr1c refuses a last "
                                   "line that is a comment without one); end the file with a "
                                   "newline")
        elif kind not in ("SPACE", "COMMENT"):
            out.append(Tok(kind, lexeme, line, col, pos, end))
        pos = end
    out.append(Tok("EOF", "end of file", line, pos - line_start + 1, pos, pos))
    return out


def _what(t: Tok) -> str:
    return "the end of the file" if t.kind == "EOF" else f'"{t.text}"'


class _Parser:
    def __init__(self, text: str, file: str, init: str) -> None:
        self.text = text
        self.file = file
        self.init = init
        self.toks = _lex(text, file)
        self.i = 0
        self.vars: dict[str, ForeignVar] = {}
        self.decl_tok: dict[str, Tok] = {}
        self.formulas: list[ForeignFormula] = []
        # every variable use: (formula index, name, primed, token, used as "bool" | "int")
        self.uses: list[tuple[int, str, bool, Tok, str]] = []
        self.pending: list[tuple[str, bool, Tok, str]] = []
        self.counts: dict[str, int] = {}
        self.init_seen: dict[str, Tok] = {}
        self.depth = 0

    # --- tokens -------------------------------------------------------
    @property
    def tok(self) -> Tok:
        return self.toks[self.i]

    def next(self) -> Tok:
        t = self.toks[self.i]
        self.i += 1
        return t

    def error(self, t: Tok, msg: str) -> InterchangeError:
        return InterchangeError(self.file, t.line, t.col, msg)

    def is_char(self, c: str) -> bool:
        t = self.tok
        return t.kind in ("CHAR", "OTHER") and t.text == c

    def expect_char(self, c: str, context: str) -> Tok:
        if not self.is_char(c):
            raise self.error(self.tok, f'expected "{c}" {context}; got {_what(self.tok)}')
        return self.next()

    # --- sections -----------------------------------------------------
    def parse(self) -> None:
        while self.tok.kind != "EOF":
            t = self.next()
            if t.kind in ("E_VARS", "S_VARS"):
                self.declarations("env" if t.kind == "E_VARS" else "sys")
            elif t.kind in ("E_INIT", "S_INIT"):
                self.init_section(t)
            elif t.kind in ("E_TRANS", "S_TRANS"):
                self.conjuncts(t, "SAFETY", "AND_SAFETY", "[]")
            elif t.kind in ("E_GOAL", "S_GOAL"):
                self.conjuncts(t, "LIVENESS", "AND_LIVENESS", "[]<>")
            else:
                raise self.error(t, f"expected a section (ENV:, SYS:, ENVINIT:, ENVTRANS:, "
                                 f"ENVGOAL:, SYSINIT:, SYSTRANS:, SYSGOAL:) at the start of a "
                                 f"line; got {_what(t)}")

    def declarations(self, owner: Literal["env", "sys"]) -> None:
        section = "ENV:" if owner == "env" else "SYS:"
        while not self.is_char(";"):
            t = self.next()
            if t.kind != "NAME":
                raise self.error(t, f"expected a variable name (or {section} ending with "
                                 f'";"); got {_what(t)}')
            kind: Literal["bool", "int"] = "bool"
            hi = 1
            if self.is_char("["):
                self.next()
                lo_t = self.number("the lower bound of a domain [0,n]")
                self.expect_char(",", f"in the domain of {t.text} (written [0,n])")
                hi_t = self.number("the upper bound of a domain [0,n]")
                self.expect_char("]", f"closing the domain of {t.text} (written [0,n])")
                if int(lo_t.text) != 0:
                    raise self.error(lo_t, f"domain [{lo_t.text},{hi_t.text}] of {t.text}: the "
                                     "lower bound must be 0 (gr1c's integer domains are [0,n])")
                kind, hi = "int", int(hi_t.text)
            if t.text in self.vars:
                first = self.decl_tok[t.text]
                raise self.error(t, f'variable "{t.text}" declared twice (first at line '
                                 f"{first.line}, column {first.col})")
            self.vars[t.text] = ForeignVar(t.text, owner, kind, 0, hi, t.line)
            self.decl_tok[t.text] = t
        self.next()

    def number(self, what: str) -> Tok:
        t = self.next()
        if t.kind != "NUMBER":
            raise self.error(t, f"expected a number for {what}; got {_what(t)}")
        if "." in t.text:  # gr1c's lexer takes it, and strtol stops at the "."
            raise self.error(t, f"expected a nonnegative integer for {what}; got {t.text} "
                             f"(gr1c would silently read it as {t.text.split('.')[0]}; incsym "
                             "refuses it: write the integer you mean)")
        return t

    def init_section(self, head: Tok) -> None:
        name = SECTION_NAME[head.kind]
        if self.is_char(";"):
            if head.kind in self.init_seen:
                raise self._duplicate(head, name)
            self.next()
            return
        if head.kind in self.init_seen:
            raise self._duplicate(head, name)
        start = self.tok
        f = self.formula(SECTION_PART[head.kind], primes=False)
        self.add(head, f, start)
        self.section_end(head, name)
        self.init_seen[head.kind] = head

    def _duplicate(self, head: Tok, name: str) -> InterchangeError:
        first = self.init_seen[head.kind]
        return self.error(head, f"duplicate {name} section (the first, with a formula, is at "
                          f"line {first.line})")

    def section_end(self, head: Tok, name: str) -> None:
        if not self.is_char(";"):
            t = self.tok
            hint = (f"{name} ends with \";\"" if t.kind in KEYWORDS.values() or t.kind == "EOF"
                    else "an operator or \";\"")
            raise self.error(t, f"expected {hint}; got {_what(t)}")
        self.next()

    def conjuncts(self, head: Tok, first_kind: str, and_kind: str, prefix: str) -> None:
        name = SECTION_NAME[head.kind]
        part = SECTION_PART[head.kind]
        if self.is_char(";"):
            self.next()
            if head.kind == "S_GOAL":  # SYSGOAL:; is []<>True (it replaces earlier goals)
                self.formulas = [f for f in self.formulas if f.part != "sys_prog"]
                self.counts[name] = 1
                self.formulas.append(ForeignFormula("sys_prog", Lit(True), name, 1, head.line,
                                                    "True"))
            return
        if self.tok.kind != first_kind:
            if self.tok.kind in KEYWORDS.values() or self.tok.kind == "EOF":
                raise self.error(self.tok, f'{name} is not ended by ";": expected {prefix} '
                                 f'FORMULA or ";" before {_what(self.tok)}')
            raise self.error(self.tok, f"{name} expects formulas written {prefix} FORMULA, "
                             f"joined by & {prefix}; got {_what(self.tok)}")
        while True:
            self.next()
            start = self.tok
            f = self.formula(part, primes=part in ("env_safety", "sys_safety"))
            self.add(head, f, start)
            if self.tok.kind == and_kind:
                continue
            if self.tok.kind in ("SAFETY", "LIVENESS", "AND_SAFETY", "AND_LIVENESS"):
                raise self.error(self.tok, f"{name} joins its conjuncts with & {prefix} (on one "
                                 f"line); got {_what(self.tok)}")
            self.section_end(head, name)
            return

    def add(self, head: Tok, f: F, start: Tok) -> None:
        name = SECTION_NAME[head.kind]
        self.counts[name] = self.counts.get(name, 0) + 1
        text = " ".join(self.text[start.start:self.toks[self.i - 1].end].split())
        index = len(self.formulas)
        self.uses += [(index, n, p, t, k) for n, p, t, k in self.pending]
        self.pending = []
        self.formulas.append(ForeignFormula(SECTION_PART[head.kind], f, name, self.counts[name],
                                            start.line, text))

    # --- formulas -----------------------------------------------------
    def formula(self, part: Part, primes: bool) -> F:
        return self.equiv(part, primes)

    def equiv(self, part: Part, primes: bool) -> F:
        f = self.implies(part, primes)
        while self.tok.kind == "OP" and self.tok.text == "<->":
            self.next()
            f = FIff(f, self.implies(part, primes))
        return f

    def implies(self, part: Part, primes: bool) -> F:
        f = self.andor(part, primes)
        while self.tok.kind == "OP" and self.tok.text == "->":
            self.next()
            f = FImp(f, self.andor(part, primes))
        return f

    def andor(self, part: Part, primes: bool) -> F:
        f = self.unary(part, primes)
        while self.is_char("&") or self.is_char("|"):
            op = self.next().text
            g = self.unary(part, primes)
            f = conj([f, g]) if op == "&" else disj([f, g])  # flat chains, same meaning
        return f

    def unary(self, part: Part, primes: bool) -> F:
        if self.is_char("!"):
            t = self.next()
            self.nest(t, +1)
            f = FNot(self.unary(part, primes))
            self.nest(t, -1)
            return f
        return self.primary(part, primes)

    def nest(self, t: Tok, step: int) -> None:
        self.depth += step
        if self.depth > MAX_NESTING:
            raise self.error(t, f"formula nested deeper than {MAX_NESTING} levels")

    def primary(self, part: Part, primes: bool) -> F:
        t = self.next()
        if t.kind == "CONST":
            return Lit(t.text == "True")
        if t.kind == "CHAR" and t.text == "(":
            self.nest(t, +1)
            f = self.formula(part, primes)
            self.expect_char(")", f"closing the parenthesis at line {t.line}, column {t.col}")
            self.nest(t, -1)
            return f
        if t.kind != "NAME":
            raise self.error(t, f"expected a formula (True, False, a variable, !, or a "
                             f"parenthesis); got {_what(t)}")
        primed = False
        if self.is_char("'"):
            p = self.next()
            if not primes:
                where = SECTION_NAME[{v: k for k, v in SECTION_PART.items()}[part]]
                raise self.error(p, f"{where} takes no primed variables (next values are "
                                 "for ENVTRANS and SYSTRANS)")
            primed = True
        cmp_ops = ("=", "!=", "<", "<=", ">", ">=")
        if (self.tok.kind in ("CHAR", "OP")) and self.tok.text in cmp_ops:
            op = self.next().text
            n = self.number(f"the comparison {t.text}{chr(39) if primed else ''} {op}")
            self.pending.append((t.text, primed, t, "int"))
            v = int(n.text)
            base: F
            if op == "=":
                base = Cmp(t.text, "=", v, primed)
            elif op == "!=":
                base = FNot(Cmp(t.text, "=", v, primed))
            elif op == "<":
                base = Cmp(t.text, "<=", v - 1, primed)
            elif op == "<=":
                base = Cmp(t.text, "<=", v, primed)
            elif op == ">":
                base = Cmp(t.text, ">=", v + 1, primed)
            else:
                base = Cmp(t.text, ">=", v, primed)
            return base
        self.pending.append((t.text, primed, t, "bool"))
        return BVar(t.text, primed)

    # --- gr1c's checks (check_gr1c_form), in its order ------------------
    def check(self) -> None:
        """`check_gr1c_form`'s checks in gr1c's order, then incsym's type checks.

        gr1c first asks for some variable, then (under ALL_ENV_EXIST_SYS_INIT)
        checks the inits' owners, then every section's variables and primes in
        the order ENVINIT, SYSINIT, ENVTRANS, SYSTRANS, ENVGOAL, SYSGOAL.
        """
        if not self.vars:
            raise self.error(self.toks[0], "no variables declared; declare them in ENV: and "
                             "SYS:")
        order: list[Part] = ["env_init", "sys_init", "env_safety", "sys_safety", "env_prog",
                             "sys_prog"]
        uses = sorted(self.uses, key=lambda u: (order.index(self.formulas[u[0]].part), u[0]))
        for index, name, primed, t, _ in uses:
            part = self.formulas[index].part
            info = self.vars.get(name)
            if info is None:
                known = ", ".join(self.vars)
                raise self.error(t, f'undeclared variable "{name}"; declared variables: {known}')
            if part == "env_safety" and primed and info.owner == "sys":
                raise self.error(t, f'ENVTRANS may not use the next value of the system '
                                 f'variable "{name}" (the environment moves first)')
            if self.init == "ALL_ENV_EXIST_SYS_INIT" and part in ("env_init", "sys_init"):
                want = "env" if part == "env_init" else "sys"
                if info.owner != want:
                    sec = "ENVINIT" if part == "env_init" else "SYSINIT"
                    raise self.error(t, f'{sec} mentions "{name}", a {info.owner.upper()} '
                                     f"variable; under gr1c's default initial condition "
                                     f"ALL_ENV_EXIST_SYS_INIT, {sec} is over "
                                     f"{want.upper()} variables only (--gr1c-init ALL_INIT "
                                     "allows both)")
        for _, name, _, t, used in uses:
            info = self.vars[name]
            if used == "bool" and info.kind == "int":
                raise self.error(t, f'"{name}" is an integer variable [0,{info.hi}]; compare it '
                                 f"with a number, e.g. {name} = 0")
            if used == "int" and info.kind == "bool":
                raise self.error(t, f'"{name}" is Boolean; gr1c compares only integer variables '
                                 "with numbers")


def parse_gr1c(text: str, file: str, init: str = "ALL_ENV_EXIST_SYS_INIT") -> ForeignSpec:
    """Read gr1c text under the initial condition `init` (ALL_ENV_EXIST_SYS_INIT or ALL_INIT)."""
    if init not in GR1C_INITS:
        raise ValueError(init)
    p = _Parser(text, file, init)
    with deep_recursion():
        p.parse()
    p.check()
    variables_ = sorted(p.vars.values(), key=lambda v: v.owner != "env")
    all_init = init == "ALL_INIT"
    return ForeignSpec(Path(file).stem, file, hashlib.sha256(text.encode()).hexdigest(), "gr1c",
                       "gr1c_all_init" if all_init else "gr1c",
                       "gr1c_all_init" if all_init else "gr1c",
                       "\\A \\A" if all_init else "\\A \\E", variables_, p.formulas)


def load_gr1c(path: str | Path, init: str = "ALL_ENV_EXIST_SYS_INIT") -> GR1Spec:
    """The `GR1Spec` of a gr1c file."""
    return build(parse_gr1c(read_source(path), str(path), init))


# --- writing ----------------------------------------------------------------
_GR1C_NAME = re.compile(r"^[a-zA-Z_][a-zA-Z0-9_.]*$")


def _gr1c_names(gr1: GR1Spec) -> dict[str, str]:
    def ok(n: str) -> bool:
        return bool(_GR1C_NAME.match(n)) and n not in ("True", "False")

    for use_labels in (True, False):
        out = {v: (info.shown if use_labels and ok(info.shown) else v)
               for v, info in gr1.variables.items()}
        if len(set(out.values())) == len(out) and all(ok(n) for n in out.values()):
            return out
    raise ExportError(f"{gr1.name}: no collision-free gr1c names for its variables")


def _text(gr1: GR1Spec, names: dict[str, str], f: F) -> str:
    """gr1c text of `f` (no `Same`, no `Bit`: expanded before), fully parenthesized."""
    def leaf(g: F) -> str:
        match g:
            case Lit(value):
                return "True" if value else "False"
            case BVar(name, primed):
                return names[name] + ("'" if primed else "")
            case Cmp(name, op, value, primed):
                info = gr1.variables[name]
                v = value - info.lo  # gr1c's domains start at 0
                n = names[name] + ("'" if primed else "")
                if op == "=":
                    return f"({n} = {v})" if v >= 0 else "False"
                if op == "<=":
                    return f"({n} <= {v})" if v >= 0 else "False"
                return f"({n} >= {v})" if v > 0 else "True"
        raise AssertionError(g)

    def node(g: F, parts: list[str]) -> str:
        match g:
            case FNot():
                return f"!{parts[0]}"
            case FAnd() | FOr():
                op, unit, zero = (" & ", "True", "False") if isinstance(g, FAnd) else \
                    (" | ", "False", "True")
                if zero in parts:
                    return zero
                parts = [p for p in parts if p != unit]
                if not parts:
                    return unit
                return parts[0] if len(parts) == 1 else "(" + op.join(parts) + ")"
            case FImp():
                return f"({parts[0]} -> {parts[1]})"
            case FIff():
                return f"({parts[0]} <-> {parts[1]})"
        raise AssertionError(g)

    return fold(f, leaf, node)


def _written(gr1: GR1Spec, t: Tagged) -> F:
    """`t`'s formula as gr1c can take it: ``x' = x`` and integer bits over the values."""
    ranges = {v: (i.lo, i.hi) for v, i in gr1.variables.items() if i.kind == "int"}
    f = expand_bits(expand_same(t.formula, ranges), ranges)
    size = tree_size(f)
    if size > MAX_NODES:
        raise ExportError(f"{gr1.name}: {t.origin} is {size} operators written out for gr1c "
                          f"(gr1c has no shared subformulas and compares integers only with "
                          f"numbers); incsym writes at most {MAX_NODES}; use slugsin instead")
    return f


def to_gr1c(gr1: GR1Spec) -> str:
    """gr1c text of `gr1`, fully parenthesized (gr1c's precedence differs from incsym's).

    Integer domains are shifted to start at 0 (gr1c's only domains are
    ``[0,n]``) and ``x' = x`` is expanded over x's values (gr1c compares
    variables only with numbers). A spec translated under qinit '\\A \\E'
    becomes gr1c's default ALL_ENV_EXIST_SYS_INIT, which needs ENVINIT over
    environment and SYSINIT over system variables; one read with
    ``--gr1c-init ALL_INIT`` is written for ``gr1c -n ALL_INIT``.
    """
    check_exportable(gr1, "gr1c")
    all_init = gr1.init_rule == "gr1c_all_init"
    if not all_init and gr1.settings.qinit != "\\A \\E":
        raise ExportError(f"{gr1.name}: gr1c's initial conditions are ALL_ENV_EXIST_SYS_INIT "
                          f"(qinit '\\A \\E') and ALL_INIT; this spec has qinit "
                          f"'{gr1.settings.qinit}'")
    refuse_gr1c_default(gr1)
    names = _gr1c_names(gr1)
    lines = [f"# {gr1.name} ({gr1.variant}), written by incsym from {gr1.file or gr1.name}",
             f"# solve with: gr1c{' -n ALL_INIT' if all_init else ''} FILE.spc"]
    for v, info in gr1.variables.items():
        if info.kind == "int" and info.lo != 0:
            lines.append(f"# {names[v]} stands for {info.shown} - {info.lo} "
                         f"({info.shown} in {info.lo}..{info.hi})")
    for owner, head in (("env", "ENV:"), ("sys", "SYS:")):
        decl = [names[v] + (f" [0,{i.hi - i.lo}]" if i.kind == "int" else "")
                for v, i in gr1.variables.items() if i.owner == owner]
        lines.append(f"{head} {' '.join(decl)};")
    heads = {"env_init": "ENVINIT:", "env_safety": "ENVTRANS:", "env_prog": "ENVGOAL:",
             "sys_init": "SYSINIT:", "sys_safety": "SYSTRANS:", "sys_prog": "SYSGOAL:"}
    for part in PARTS:
        items = gr1.part(part)
        lines.append("")
        for t in items:
            lines.append("# " + " ".join(str(t.origin).split()))
        if not all_init and part in ("env_init", "sys_init"):
            want = "env" if part == "env_init" else "sys"
            for t in items:
                bad = [v for v, _ in variables(t.formula) if gr1.variables[v].owner != want]
                if bad:
                    raise ExportError(
                        f"{gr1.name}: gr1c's default initial condition ALL_ENV_EXIST_SYS_INIT "
                        f"needs {heads[part][:-1]} over {want.upper()} variables only; "
                        f"{t.origin} mentions {gr1.label(bad[0])}")
        texts = [_text(gr1, names, _written(gr1, t)) for t in items]
        if part in ("env_init", "sys_init"):
            body = " & ".join(texts)
        elif part in ("env_safety", "sys_safety"):
            body = "\n  & ".join(f"[]{x}" for x in texts)
        else:
            body = "\n  & ".join(f"[]<>{x}" for x in texts)
        lines.append(f"{heads[part]} {body};" if body else f"{heads[part]};")
    return "\n".join(lines) + "\n"

