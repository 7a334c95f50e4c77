"""The direct rule parser (`incsym.expr.fastparse`) agrees with lark's (issue 23, row 5).

`parse_fast` must give lark's AST (columns included) for every expression it
accepts, and accept none that lark refuses; whatever it leaves to lark
(`Fallback`) gets lark's answer and lark's error message. Seeded generators:
well-formed expressions with random spacing, and random token soups (mostly
malformed): 2 seeds of each in the fast suite, 10 in the slow one.
"""

from __future__ import annotations

import random

import lark
import pytest

from incsym.expr import parser
from incsym.expr.ast import And, Atom, Expr
from incsym.expr.fastparse import MAX_NESTING, Fallback, parse_fast

NAMES = ["a", "b", "x1", "_y", "Xa", "True", "trueX", "exactlyx", "X_", "FALSEy", "exactly"]
INNER = [*NAMES, "X", "true", "TRUE", "false"]  # names inside exactly( )
SPACE = ["", "", " ", "  ", "\n", "\t ", " \n  ", "\r\n", "\f"]
SOUP = ["a", "b", "X", "true", "TRUE", "false", "exactly", "Xa", "x1", "_y", "True", "&", "|",
        "!", "->", "<->", "(", ")", "@", "..", "1", "2.5", "3.", ".5", " ", "\n", "\t", "\v",
        "-", "<", ">", ".", "exactly(", "@1..2", "#", "\u00e9", "\u00a0", "X(", "1e3"]


def by_lark(text: str) -> Expr | None:
    """lark's AST of `text`, or None where lark refuses it."""
    try:
        return parser._Build().transform(parser._parser().parse(text))  # type: ignore[no-any-return]
    except (lark.exceptions.LarkError, RecursionError):
        return None


class Gen:
    def __init__(self, seed: int) -> None:
        self.rng = random.Random(seed)

    def ws(self) -> str:
        return self.rng.choice(SPACE)

    def atom(self) -> str:
        r = self.rng
        if r.random() < 0.1:
            return r.choice(["true", "TRUE", "false", "FALSE"])
        if r.random() < 0.2:
            s = f"exactly{self.ws()}({self.ws()}{r.choice(INNER)}{self.ws()})"
        else:
            s = r.choice(NAMES)
        if r.random() < 0.3:
            s += f"{self.ws()}@{self.ws()}{r.choice(['0', '1', '2.5', '007', '3.25'])}"
            if r.random() < 0.5:
                s += f"{self.ws()}..{self.ws()}{r.choice(['1', '4', '10.5'])}"
        return s

    def expr(self, depth: int = 0) -> str:
        r = self.rng
        if depth > 6 or r.random() < 0.3:
            return self.atom()
        x = r.random()
        if x < 0.15:
            return f"!{self.ws()}{self.expr(depth + 1)}"
        if x < 0.25:
            after = r.choice([" ", "\n", "("])
            return f"X{after}{self.expr(depth + 1)}" + (")" if r.random() < 0.5 else "")
        if x < 0.4:
            return f"({self.ws()}{self.expr(depth + 1)}{self.ws()})"
        op = f"{self.ws()}{r.choice(['&', '|', '->', '<->'])}{self.ws()}"
        return op.join(self.expr(depth + 1) for _ in range(r.randint(2, 4)))

    def soup(self) -> str:
        return "".join(self.rng.choice(SOUP) + self.rng.choice(["", " "])
                       for _ in range(self.rng.randint(1, 12)))


def _agree(text: str) -> str:
    ref = by_lark(text)
    try:
        got = parse_fast(text)
    except Fallback:
        return "fallback"
    assert ref is not None, f"parse_fast accepts what lark refuses: {text!r}"
    assert got == ref, f"{text!r}: {got} != {ref}"
    return "same"


SEEDS = [0, 1, *(pytest.param(s, marks=pytest.mark.slow) for s in range(2, 10))]


@pytest.mark.parametrize("seed", SEEDS)
def test_well_formed_expressions_parse_as_lark_parses_them(seed: int) -> None:
    gen = Gen(seed)
    outcomes = [_agree(f"{gen.ws()}{gen.expr()}{gen.ws()}") for _ in range(400)]
    assert outcomes.count("same") > 200  # most are accepted directly


@pytest.mark.parametrize("seed", SEEDS)
def test_token_soups_are_refused_as_lark_refuses_them(seed: int) -> None:
    gen = Gen(100 + seed)
    for _ in range(1000):
        _agree(gen.soup())


def test_lark_words_every_error() -> None:
    """The errors are lark's (parse_fast only says `Fallback`)."""
    with pytest.raises(parser.ExprSyntaxError,
                       match=r'unexpected "&" at column 5; expected one of: !, \(, X, a name'):
        parser.parse("a & & b")
    with pytest.raises(parser.ExprSyntaxError, match="ends too early"):
        parser.parse("a & (b")


def test_deep_nesting_is_left_to_lark() -> None:
    text = "(" * (MAX_NESTING + 1) + "a" + ")" * (MAX_NESTING + 1)
    with pytest.raises(Fallback):
        parse_fast(text)
    assert parser.parse(text) == Atom("a", None, None, False, MAX_NESTING + 2)


@pytest.mark.parametrize("n", [pytest.param(200_000, marks=pytest.mark.slow), 20_000])
def test_a_long_formula_is_parsed_without_lark(n: int, monkeypatch: pytest.MonkeyPatch
                                               ) -> None:
    """lark took over 60 s on 200,000 conjuncts (1.2 million tokens); it is never asked."""
    def no_lark() -> None:
        raise AssertionError("lark's parser was used")

    monkeypatch.setattr(parser, "_parser", no_lark)
    e = parser.parse(" & ".join(["(move | stop)"] * n))
    assert isinstance(e, And) and len(e.args) == n
