"""The rule reader without lark (`parser._quick`) against lark's LALR parser.

`parse` answers with `_quick` when it accepts an expression and with lark
otherwise, so `_quick` must never accept an expression lark reads otherwise
or refuses; it should accept every expression lark accepts (else the speed
is lost, not the answer). Checked on generated well-formed expressions
(every operator, keyword-like names, distances, whitespace and new lines),
token soup and character soup.
"""

from __future__ import annotations

import subprocess
import sys
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from incsym.expr import ExprSyntaxError, parse
from incsym.expr.parser import _quick, parse_with_lark

NAMES = ["a", "b_1", "X", "Xa", "X_", "x", "true", "TRUE", "trueX", "false", "FALSE_",
         "exactly", "exactly_", "exactlyX", "move", "n_0_0", "_"]
SPACE = st.sampled_from(["", " ", "  ", "\t", "\n", " \n  ", "\r\n", "\f"])
NUM = st.sampled_from(["0", "3", "12", "3.5", "0.25", "10.0"])


@st.composite
def wellformed(draw: Any, depth: int = 0) -> str:
    ws = draw(SPACE)
    choice = draw(st.integers(0, 9 if depth < 4 else 2))
    if choice == 0:
        return ws + draw(st.sampled_from(["true", "false", "TRUE", "FALSE"]))
    if choice in (1, 2):
        name = draw(st.sampled_from(NAMES))
        if draw(st.booleans()):
            name = f"exactly{draw(SPACE)}({draw(SPACE)}{name}{draw(SPACE)})"
        if draw(st.booleans()):
            name += f"{draw(SPACE)}@{draw(SPACE)}{draw(NUM)}"
            if draw(st.booleans()):
                name += f"{draw(SPACE)}..{draw(SPACE)}{draw(NUM)}"
        return ws + name
    if choice == 3:
        return f"{ws}({draw(wellformed(depth + 1))}{draw(SPACE)})"
    if choice in (4, 5):
        op = draw(st.sampled_from(["!", "X ", "X(", "X\t"]))
        inner = draw(wellformed(depth + 1))
        return f"{ws}{op}{inner})" if op == "X(" else f"{ws}{op}{inner}"
    op = draw(st.sampled_from(["&", "|", "->", "<->"]))
    kids = draw(st.lists(wellformed(depth + 1), min_size=2, max_size=4))
    return (f"{draw(SPACE)}{op}{draw(SPACE)}").join(kids)


TOKENS = [*NAMES, "(", ")", "!", "&", "|", "->", "<->", "@", "..", "3", "2.5", "exactly(",
          "X", "-", "<", ">", ".", "<-", "=", "1.", ".5", "é", "#", "\v"]


@st.composite
def soup(draw: Any) -> str:
    toks = draw(st.lists(st.sampled_from(TOKENS), min_size=1, max_size=12))
    return "".join(t + draw(SPACE) for t in toks)


def _outcome(f: Any, text: str) -> Any:
    try:
        return f(text)
    except ExprSyntaxError as exc:
        return ("error", str(exc), exc.column)


def _same(text: str) -> None:
    quick = _quick(text)
    reference = _outcome(parse_with_lark, text)
    if quick is not None:
        assert quick == reference, text
    elif not isinstance(reference, tuple):
        raise AssertionError(f"_quick refused what lark reads: {text!r}")
    assert _outcome(parse, text) == reference


@settings(max_examples=300, deadline=None)
@given(wellformed())
def test_wellformed_expressions_read_as_lark_reads_them(text: str) -> None:
    if text.strip():
        _same(text)


@settings(max_examples=300, deadline=None)
@given(soup())
def test_token_soup_gets_larks_answer(text: str) -> None:
    if text.strip():
        _same(text)


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet="aXe(!)&|-<>@.0123 \nt", max_size=16))
def test_character_soup_gets_larks_answer(text: str) -> None:
    if text.strip():
        _same(text)


def test_nesting_beyond_the_readers_depth_goes_to_lark() -> None:
    for text in ["(" * 80 + "a" + ")" * 80, "!" * 99 + "a", "!" * 101 + "a",
                 " -> ".join(["a"] * 150), "X " * 70 + "a"]:
        assert _quick(text) is None
        assert _outcome(parse, text) == _outcome(parse_with_lark, text)


def test_reading_a_rule_imports_no_lark() -> None:
    code = ("import sys; from incsym.expr import parse; parse('X(n@0..3) & !exactly(s) -> stop');"
            "print('lark' in sys.modules)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert p.stdout.strip() == "False"
