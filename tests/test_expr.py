"""The rule expression parser: precedence, distances, errors, round trips."""

from __future__ import annotations

import functools

import lark
import pytest
from hypothesis import given
from hypothesis import strategies as st

from incsym.expr import And, Atom, ExprSyntaxError, Implies, Next, Not, Or, parse
from incsym.expr.ast import Iff


def test_precedence_and_over_or_over_implies() -> None:
    e = parse("a | b & c -> d")
    assert e == Implies(Or((Atom("a", column=1), And((Atom("b", column=5),
                                                       Atom("c", column=9))))),
                        Atom("d", column=14))


def test_implication_is_right_associative() -> None:
    e = parse("a -> b -> c")
    assert isinstance(e, Implies) and isinstance(e.right, Implies)


def test_next_and_negation_bind_tightest() -> None:
    e = parse("X a & !b")
    assert isinstance(e, And)
    assert isinstance(e.args[0], Next) and isinstance(e.args[1], Not)


def test_distances_and_exactly() -> None:
    e = parse("exactly(red)@1..5 <-> stop_sign@0")
    assert isinstance(e, Iff)
    assert e.left == Atom("red", 1.0, 5.0, True, 9)
    assert e.right == Atom("stop_sign", 0.0, 0.0, False, 23)


def test_names_starting_with_x_are_names() -> None:
    e = parse("Xray & X_1")
    assert e == And((Atom("Xray", column=1), Atom("X_1", column=8)))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("a & & b", 'unexpected "&" at column 5'),
        ("(a | b", "ends too early"),
        ("a # b", 'unexpected character "#" at column 3'),
        ("", "empty expression"),
        ("a @", "ends too early"),
        ("@3", 'unexpected "@" at column 1'),
    ],
)
def test_syntax_errors_name_the_column(text: str, message: str) -> None:
    with pytest.raises(ExprSyntaxError, match=message):
        parse(text)


names = st.sampled_from(["a", "b", "stop", "red", "sign_present"])


def exprs() -> st.SearchStrategy[object]:
    leaf = st.one_of(names.map(Atom), st.builds(lambda n, d: Atom(n, d, d), names,
                                                st.integers(0, 5).map(float)))
    return st.recursive(
        leaf,
        lambda sub: st.one_of(
            sub.map(Not),
            sub.map(Next),
            st.lists(sub, min_size=2, max_size=3).map(lambda xs: And(tuple(xs))),
            st.lists(sub, min_size=2, max_size=3).map(lambda xs: Or(tuple(xs))),
            st.builds(Implies, sub, sub),
            st.builds(Iff, sub, sub),
        ),
        max_leaves=8,
    )


def _strip(e: object) -> object:
    """Drop columns, which depend on the printed text."""
    from dataclasses import fields, is_dataclass, replace

    if isinstance(e, Atom):
        return replace(e, column=0)
    if isinstance(e, tuple):
        return tuple(_strip(x) for x in e)
    if is_dataclass(e) and not isinstance(e, type):
        return replace(e, **{f.name: _strip(getattr(e, f.name)) for f in fields(e)})
    return e


@given(exprs())
def test_print_parse_round_trip(e: object) -> None:
    assert _strip(parse(str(e))) == _strip(e)


# --- the shipped parser tables (issue 23, row 2: no cache, no pickle) --------------------
def test_the_shipped_tables_are_for_this_grammar_and_the_installed_lark() -> None:
    """The tables' key binds lark's version, the options and the grammar; their bytes vary
    from build to build (lark orders states by hashes), so equality is checked by parsing
    (the next test)."""
    import json
    import os
    from pathlib import Path

    import lark

    from incsym.expr import parser as P

    path = Path(P.__file__).with_name(P.TABLES)
    if os.environ.get("INCSYM_UPDATE_GOLDEN") == "1":  # pragma: no cover - maintenance
        path.write_text(P.tables_json(), encoding="utf-8")
    shipped = json.loads(path.read_text(encoding="utf-8"))
    if shipped["lark"] != lark.__version__:  # pragma: no cover - another lark installed
        pytest.skip(f"tables built by lark {shipped['lark']}, lark {lark.__version__} is "
                    "installed (the parser is built in process; regenerate the tables)")
    assert shipped["key"] == P._grammar_key(P._grammar()), (
        "grammar.lark changed: INCSYM_UPDATE_GOLDEN=1 pytest tests/test_expr.py")


@functools.cache
def _fresh_parser() -> lark.Lark:
    from incsym.expr import parser as P

    return lark.Lark(P._grammar(), **P.OPTIONS)


@given(exprs())
def test_the_shipped_tables_parse_as_a_freshly_built_parser(e: object) -> None:
    from incsym.expr import parser as P

    text = str(e)
    assert P._parser().parse(text) == _fresh_parser().parse(text)


def test_other_lark_versions_build_the_parser_in_process(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from incsym.expr import parser as P

    loads: list[object] = []
    monkeypatch.setattr(lark.Lark, "_load_from_dict",
                        classmethod(lambda cls, *a, **k: loads.append(a)))
    P._parser.cache_clear()
    try:
        assert P._parser() is None and len(loads) == 1, "the shipped tables are used"
        P._parser.cache_clear()
        monkeypatch.setattr(lark, "__version__", "0.0.1")
        assert isinstance(P._parser(), lark.Lark) and len(loads) == 1
    finally:
        P._parser.cache_clear()
