"""Formulas as DAGs: slugs' memory buffers and integer adders stay shared down to the BDD."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from incsym.cli import main
from incsym.interchange import export, load_gr1
from incsym.interchange.foreign import build
from incsym.interchange.slugsin import parse_slugsin
from incsym.interchange.structured import parse_structuredslugs
from incsym.synth.controller import synthesize
from incsym.synth.omega_engine import build_game
from incsym.translate.formula import (
    TEXT_NODES,
    Bit,
    BVar,
    F,
    FAnd,
    FNot,
    dag_size,
    map_leaves,
    prime,
    to_bdd,
    to_text,
    tree_size,
    variables,
)
from incsym.verify.check import verify

WIDE = ("[INPUT]\nx: 0...65535\n[OUTPUT]\ny: 0...65535\nz: 0...131070\n[SYS_TRANS]\n"
        "z' = x + y\n")


def _doubling(n: int) -> F:
    """x & x, (x & x) & (x & x), ...: n shared nodes standing for a tree of 2**n leaves."""
    f: F = BVar("x")
    for _ in range(n):
        f = FAnd((f, f))
    return f


def test_walks_visit_each_shared_node_once_and_keep_it_shared() -> None:
    f = _doubling(60)
    assert dag_size(f) == 61 and tree_size(f) == 2 ** 61 - 1
    assert variables(f) == {("x", False)}
    g = prime(f)
    assert isinstance(g, FAnd) and g.args[0] is g.args[1]  # still shared
    assert dag_size(g) == 61 and variables(g) == {("x", True)}
    renamed = map_leaves(f, lambda leaf: BVar("y") if leaf == BVar("x") else leaf)
    assert dag_size(renamed) == 61 and variables(renamed) == {("y", False)}


def test_walks_need_no_recursion() -> None:
    f: F = BVar("x")
    for _ in range(50_000):
        f = FNot(f)
    assert dag_size(f) == 50_001 and variables(prime(f)) == {("x", True)}
    assert to_text(f) == "!" * 50_000 + "x"


def test_a_formula_too_large_to_write_out_is_printed_with_its_shared_parts_named() -> None:
    f = FNot(_doubling(20))
    assert tree_size(f) > TEXT_NODES
    assert to_text(f).startswith("let $0 = x & x; $1 = $0 & $0; $2 = $1 & $1; ")
    assert to_text(f).endswith("; $18 = $17 & $17 in !($18 & $18)")  # $19 is used once


@pytest.mark.parametrize(("lo", "hi"), [(0, 5), (3, 12), (7, 7), (1, 16)])
def test_a_bit_is_the_bit_of_the_offset_from_the_lower_bound(lo: int, hi: int) -> None:
    spec = build(parse_structuredslugs(f"[INPUT]\nx: {lo}...{hi}\n", "b.structuredslugs"))
    aut = build_game(spec).aut
    x = next(iter(spec.variables))
    for i in range((hi - lo).bit_length() + 1):
        for primed in (False, True):
            u = to_bdd(Bit(x, i, primed), aut)
            for v in range(lo, hi + 1):
                name = f"{x}'" if primed else x
                assert (aut.let({name: v}, u) == aut.true) == bool(((v - lo) >> i) & 1)


def test_a_sum_of_16_bit_integers_is_an_adder_not_a_case_split() -> None:
    gr1 = build(parse_structuredslugs(WIDE, "w.structuredslugs"))
    (f,) = [t.formula for t in gr1.formulas if t.origin.kind == "source"]
    assert dag_size(f) < 1_000  # 16 full adders and a comparator, every carry shared
    res = synthesize(gr1)
    assert res.solution.realizable and res.controller is not None
    assert verify(res.controller).ok
    ctrl = res.controller
    s0 = ctrl.initial({"v0_x": 65535})
    s1 = ctrl.step(s0, {"v0_x": 0})
    assert s1["v2_z"] == 65535 + s0["v1_y"]  # the controller adds
    # the adder's bits are interleaved by significance (one integer after the
    # other, the strategy had 1.4 million nodes and took about 40 s)
    assert ctrl.size() < 1_000


def test_a_slugsin_files_integer_bits_are_interleaved(tmp_path: Path) -> None:
    from incsym.synth.game import level_order

    out = tmp_path / "w.slugsin"
    out.write_text(export(build(parse_structuredslugs(WIDE, "w.structuredslugs")), "slugsin"))
    back = load_gr1(out)
    order = [back.label(v) for v in level_order(back) if isinstance(v, str)][:6]
    assert order == ["x@0.0.65535", "y@0.0.65535", "z@0.0.131070", "x@1", "y@1", "z@1"]


def test_the_sum_is_exact_at_the_top_of_the_range(tmp_path: Path) -> None:
    gr1 = build(parse_structuredslugs(WIDE, "w.structuredslugs"))
    game = build_game(gr1)
    aut = game.aut
    (u,) = [b for t, b in game.conjuncts if t.origin.kind == "source"]
    for x, y in ((65535, 65535), (0, 0), (1, 65535), (40000, 30000)):
        for z in (x + y, x + y - 1, x + y + 1):
            if 0 <= z <= 131070:
                got = aut.let({"v0_x": x, "v1_y": y, "v2_z'": z}, u)
                assert (got == aut.true) == (z == x + y), (x, y, z)


def test_wide_slugsin_with_memory_buffers_round_trips(tmp_path: Path) -> None:
    gr1 = build(parse_structuredslugs(WIDE, "w.structuredslugs"))
    text = export(gr1, "slugsin")
    assert "\n$ " in text  # the carries are stored once and recalled
    out = tmp_path / "w.slugsin"
    out.write_text(text)
    back = load_gr1(out)
    assert synthesize(back).solution.realizable
    src = [t for t in back.formulas if t.origin.kind == "source" and t.part == "sys_safety"]
    assert max(dag_size(t.formula) for t in src) < 1_000


def test_a_long_chain_of_memory_recalls_loads(tmp_path: Path) -> None:
    # 3000 buffer entries, each the negation of the one before (a RecursionError before)
    n = 3000
    line = f"$ {n} x " + " ".join(f"! ? {i}" for i in range(n - 1))
    spec = tmp_path / "deep.slugsin"
    spec.write_text(f"[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n! ^ y' {line}\n")
    r = CliRunner().invoke(main, ["synth", str(spec), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "realizable  yes" in r.stdout.splitlines()


def test_a_doubling_memory_buffer_is_solved_and_shown_without_expansion(tmp_path: Path) -> None:
    # 40 entries, each the conjunction of the one before with itself: 2**40 leaves as a tree
    line = "$ 40 x " + " ".join(f"& ? {i} ? {i}" for i in range(39))
    spec = tmp_path / "double.slugsin"
    spec.write_text(f"[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n! ^ y' {line}\n")
    r = CliRunner().invoke(main, ["synth", str(spec), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    s = CliRunner().invoke(main, ["spec", str(spec)])
    assert s.exit_code == 0
    (shown,) = [line for line in s.stdout.splitlines() if line.startswith("let ")]
    assert shown.startswith("let $0 = x & x; $1 = $0 & $0;") and len(shown) < 2_000
    t = CliRunner().invoke(main, ["synth", str(spec), "--engine", "tulip"])
    assert t.exit_code == 2
    assert t.stderr.startswith(f"Error: {spec}: SYS_TRANS#1: ! ^ y' $ 40 x ")
    assert "written out, more than the 100000 incsym hands to TuLiP (TuLiP's text has no " \
        "shared subformulas); use the omega engine" in t.stderr


def test_the_size_bound_refuses_a_larger_formula(monkeypatch: pytest.MonkeyPatch) -> None:
    from incsym.interchange import slugs
    from incsym.interchange.errors import InterchangeError

    monkeypatch.setattr(slugs, "MAX_NODES", 40)
    with pytest.raises(InterchangeError) as exc:
        parse_structuredslugs(WIDE, "w.structuredslugs")
    assert str(exc.value) == ("w.structuredslugs:7:1: this formula has more than 40 distinct "
                              "subformulas (incsym's size bound)")
    with pytest.raises(InterchangeError) as exc:
        parse_slugsin("[INPUT]\nx\n[ENV_TRANS]\n$ 40 x " +
                      " ".join(f"& ? {i} x'" for i in range(39)) + "\n", "s.slugsin")
    assert str(exc.value).startswith("s.slugsin:4:1: this formula has more than 40 distinct ")


# --- the structured slugs comparisons against integer arithmetic ------------------------
RANGES = {"a": (0, 3), "b": (2, 6), "c": (5, 5), "d": (1, 9)}
TERMS = ["a", "b", "c", "d", "a'", "d'"]
HEAD = ("[INPUT]\na: 0...3\nb: 2...6\n[OUTPUT]\nc: 5...5\nd: 1...9\n[SYS_TRANS]\n")


def _sum() -> st.SearchStrategy[list[str]]:
    return st.lists(st.one_of(st.sampled_from(TERMS), st.integers(0, 12).map(str)),
                    min_size=1, max_size=4)


@settings(max_examples=60, deadline=None)
@given(left=_sum(), op=st.sampled_from(["=", "!=", "<", "<=", ">", ">="]), right=_sum())
def test_structured_comparisons_are_integer_arithmetic(left: list[str], op: str,
                                                       right: list[str]) -> None:
    line = f"{' + '.join(left)} {op} {' + '.join(right)}"
    gr1 = build(parse_structuredslugs(HEAD + line + "\n", "h.structuredslugs"))
    (f,) = [t.formula for t in gr1.formulas if t.origin.kind == "source"]
    aut = build_game(gr1).aut
    u = to_bdd(f, aut)
    ids = {gr1.label(v): v for v in gr1.variables}

    def value(term: str, env: dict[str, int]) -> int:
        return int(term) if term.isdigit() else env[term]

    for a in (0, 1, 3):
        for b in (2, 5, 6):
            for d in (1, 4, 9):
                for ap in (0, 3):
                    for dp in (1, 8, 9):
                        env = {"a": a, "b": b, "c": 5, "d": d, "a'": ap, "d'": dp}
                        lhs = sum(value(t, env) for t in left)
                        rhs = sum(value(t, env) for t in right)
                        want = {"=": lhs == rhs, "!=": lhs != rhs, "<": lhs < rhs,
                                "<=": lhs <= rhs, ">": lhs > rhs, ">=": lhs >= rhs}[op]
                        vals: dict[str, Any] = {ids["a"]: a, ids["b"]: b, ids["c"]: 5,
                                                ids["d"]: d, f"{ids['a']}'": ap,
                                                f"{ids['d']}'": dp}
                        assert (aut.let(vals, u) == aut.true) == want, (line, env)
