"""Identifiers: which names a spec may use, and why every other name is reserved.

A name that the loader accepts reaches every back end unchanged: tree names and
actions become variables of omega, dd, TuLiP, gr1py (through TuLiP's gr1c
text), and of the gr1c and slugs files that `incsym.interchange` writes;
symbols, cells and levels are printed in traces, tables and JSON. So a name
must be an identifier in all of them and a keyword in none. The reserved words
below are copied from the lexers of the installed versions:

* omega 0.3.1, `omega/logic/lexyacc.py` (`Lexer.reserved`, `Lexer.values`);
* dd 0.6.0, `dd/_parser.py` (`ite`, `True`, `False`, `TRUE`, `FALSE`);
* TuLiP 1.4.0, `tulip/spec/lexyacc.py`, which also reads any capitalisation of
  `true` and `false` as a constant (`t.value.upper()`);
* gr1c, `src/gr1c_scan.l` (`True`, `False`; an identifier starts with a letter);
* gr1py 0.3.1, `gr1py/form/gr1c.py`: PLY tries the tokens `True` and `False`
  before identifiers, so `Trueish` is read as `True` followed by `ish`;
* gr1py 0.3.1 also evaluates every formula with Python's `eval`
  (`gr1py/tstruct.py`), with ``v_next`` for the next value of ``v``
  (`gr1py/form/util.py`): `next_clash` finds a variable named like another's
  ``_next``, and `gr1py_names` renames the variables named like a Python
  keyword (an action ``yield``) in what gr1py is given, so those stay usable;
* slugs, `tools/StructuredSlugsParser/slugs/compiler.py` (`tokenize`);
* incsym's own rule language and files: `X`, `exactly`, `moving`,
  `stationary`, `true`, `false`; `none` (nothing known, in perception tables
  and traces) and `absent` (no object, in a scenario's ground truth).

omega also names the bits of an integer variable ``v`` ``v_0``, ``v_1``, ...;
`bit_clash` tells which variable a name would shadow (that check needs the
spec's integer variables). Names starting with ``_`` belong to the solvers
(omega's ``_goal`` counter).

All of that holds for the names that become the game's variables (tree names
and actions: the ``variable`` role). The other names never reach a back end:
symbols and definitions (``symbol``) are read by incsym's rule language only
and become numbers, and levels, cells, rules, specs and scenarios
(``label``) are only shown. They are refused only for the words that incsym
itself reads there (`SYMBOL_WORDS`, `LABEL_WORDS`), so a level may be named
``class`` and a cell ``next``.
"""

from __future__ import annotations

import keyword
import re
from collections.abc import Container, Iterable
from typing import Literal

Role = Literal["variable", "symbol", "label"]
"""What a name becomes: a game variable, a word of the rule language, or a shown label."""

IDENT_RE = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
"""An incsym identifier (use `fullmatch`): an ASCII letter, then letters, digits, _."""

MAX_LENGTH = 64
"""Longest identifier: spec and event names become file names with suffixes."""

KEYWORDS: dict[str, str] = {
    "X": "next in incsym, omega, TuLiP and slugs",
    "next": "next in omega, TuLiP and slugs",
    "U": "until in omega, TuLiP and slugs",
    "W": "weak until in omega, TuLiP and slugs",
    "V": "release in omega and TuLiP",
    "S": "since in omega",
    "T": "trigger in omega",
    "G": "always in TuLiP and slugs",
    "F": "eventually in TuLiP and slugs",
    "ite": "if-then-else in omega, dd and TuLiP",
    "IF": "if-then-else in omega",
    "THEN": "if-then-else in omega",
    "ELSE": "if-then-else in omega",
    "LET": "a let-expression in omega",
    "IN": "a let-expression in omega",
    "VARIABLE": "a declaration in omega",
    "VARIABLES": "a declaration in omega",
    "CONSTANT": "a declaration in omega",
    "CONSTANTS": "a declaration in omega",
    "LEASTSIGNIFICANTBITOVERWRITES": "an operator in slugs",
    "exactly": "exactly(symbol) in incsym rules",
    "moving": "the car moves, in incsym rules",
    "stationary": "the car stands still, in incsym rules",
    "none": "nothing known or perceived, in incsym perception tables and traces",
    "absent": "no object, in an incsym scenario's ground truth",
}
"""Every word reserved for a game variable, and what it means where it is reserved."""

SYMBOL_WORDS = ("X", "exactly", "moving", "stationary", "none", "absent")
"""The words reserved for symbols and definitions: incsym's rule language and files."""

LABEL_WORDS = ("none", "absent")
"""The words reserved for levels, cells, rules, specs and scenarios: incsym's files."""

CLASSES = "any capitalisation of true and false, and names starting with True, False or _"
"""The reserved classes of names, as the error messages list them."""


def syntax_problem(name: str) -> str | None:
    """What keeps `name` from being an identifier at all, or None (see `IDENT_RE`).

    A leading ``_`` is not a syntax problem here but a reserved class
    (`reserved_reason` reports it).
    """
    if not name:
        return "it is empty"
    if len(name) > MAX_LENGTH:
        return f"it has {len(name)} characters, more than {MAX_LENGTH}"
    for c in name:
        if not (c.isascii() and (c.isalnum() or c == "_")):
            return f"it contains {_char(c)}; use ASCII letters, digits and _ only"
    if name[0].isdigit():
        return "it starts with a digit"
    return None


def reserved_reason(name: str, role: Role = "variable") -> str | None:
    """Why `name` cannot be an incsym identifier in `role`, or None when it can be one."""
    problem = syntax_problem(name)
    if problem is not None:
        return problem
    if role != "variable":
        if name in (SYMBOL_WORDS if role == "symbol" else LABEL_WORDS):
            return f"a reserved word ({KEYWORDS[name]})"
        if role == "symbol" and name.lower() in ("true", "false"):
            return f"reserved: rules read {name.lower()} as a constant"
        return None
    if name.startswith("_"):
        return 'reserved: names starting with "_" are the solvers\' own (omega\'s _goal)'
    if name in KEYWORDS:
        return f"a reserved word ({KEYWORDS[name]})"
    if name.lower() in ("true", "false"):
        return f"reserved: TuLiP reads any capitalisation of {name.lower()} as {name.upper()}"
    for prefix in ("True", "False"):
        if name.startswith(prefix):
            return (f"reserved: gr1py reads a name starting with {prefix} as {prefix} "
                    f"followed by a name ({prefix} {name[len(prefix):]})")
    return None


def _char(c: str) -> str:
    if c == "\n":
        return "a line break"
    if c.isspace():
        return "a space" if c == " " else f"white space (U+{ord(c):04X})"
    if not c.isprintable() or not c.isascii():
        return f'"{c}" (U+{ord(c):04X})' if c.isprintable() else f"U+{ord(c):04X}"
    return f'"{c}"'


def reserved_words(role: Role = "variable") -> tuple[str, ...]:
    """The words `reserved_reason` refuses in `role` (its classes of names aside)."""
    if role == "variable":
        return tuple(sorted(KEYWORDS, key=str.lower))
    if role == "symbol":
        return (*SYMBOL_WORDS, "true", "false", "TRUE", "FALSE")
    return LABEL_WORDS


def reserved_summary(role: Role = "variable") -> str:
    """The reserved set in one line, for error messages."""
    if role == "variable":
        return f"reserved words: {', '.join(reserved_words())}; also reserved: {CLASSES}"
    if role == "symbol":
        return (f"reserved in symbols and definitions: {', '.join(SYMBOL_WORDS)} and any "
                "capitalisation of true and false")
    return f"reserved in levels, cells, rules, specs and scenarios: {', '.join(LABEL_WORDS)}"


def gr1py_names(variables: Iterable[str]) -> dict[str, str]:
    """New names for the variables that gr1py's `eval` would read as Python keywords
    (``yield`` -> ``yield_kw``), each fresh: no other variable's name, nor its
    ``_next``, nor the ``_next`` of another."""
    names = list(variables)
    taken = set(names) | {f"{v}_next" for v in names}
    out: dict[str, str] = {}
    for v in names:
        if not keyword.iskeyword(v):
            continue
        i = 0
        while True:
            cand = f"{v}_kw" if i == 0 else f"{v}_kw{i}"
            if cand not in taken and f"{cand}_next" not in taken:
                break
            i += 1
        out[v] = cand
        taken |= {cand, f"{cand}_next"}
    return out


def next_clash(name: str, variables: Container[str]) -> str | None:
    """The variable whose gr1py next-value name (``v_next``) `name` is, or None.

    `variables` is a set or a mapping (one lookup per name: a spec of 40,000
    actions named ``a_next`` made a scan of a list quadratic)."""
    if name.endswith("_next"):
        base = name[: -len("_next")]
        if base in variables:
            return base
    return None


def bit_clash(name: str, int_vars: Container[str]) -> str | None:
    """The integer variable of which `name` would be an omega bit (``v_3``), or None
    (`int_vars`: a set or a mapping)."""
    base, sep, digits = name.rpartition("_")
    if sep and digits and digits.isascii() and digits.isdigit() and base in int_vars:
        return base
    return None
