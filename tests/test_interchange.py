"""Interchange with gr1c and slugs: writing slugsin, reading it back, same game."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import SPECS, UNREALIZABLE
from incsym.certify.counter import counter_strategy
from incsym.cli import main
from incsym.interchange import load_gr1
from incsym.interchange.foreign import build
from incsym.interchange.gr1c import parse_gr1c
from incsym.interchange.slugsin import export_names, parse_slugsin, to_slugsin
from incsym.model import load_spec
from incsym.model.spec import PARTS
from incsym.synth.controller import synthesize
from incsym.synth.omega_engine import build_game
from incsym.translate import translate
from incsym.translate.formula import to_bdd
from incsym.translate.gr1 import GR1Spec
from incsym.verify.counter import check_counter

ALL_YAML = [*SPECS, *UNREALIZABLE]


def _linked(gr1: GR1Spec, back: GR1Spec) -> tuple[Any, Any]:
    """One automaton with `gr1`'s integers and `back`'s bits, and the link between them."""
    game = build_game(gr1)
    aut = game.aut
    bits = {info.shown: name for name, info in back.variables.items()}
    aut.declare_variables(**{v: "bool" for v in bits.values()})
    link = aut.true
    names = export_names(gr1)
    for v, info in gr1.variables.items():
        if info.kind == "bool":
            for p in ("", "'"):
                link &= aut.add_expr(f"{v}{p} <=> {bits[v]}{p}")
            continue
        for p in ("", "'"):
            u = aut.false
            for val in range(info.lo, info.hi + 1):
                c = val - info.lo
                term = aut.add_expr(f"{v}{p} = {val}")
                for i, b in enumerate(names[v]):
                    bit = aut.add_expr(f"{bits[b]}{p}")
                    term &= bit if (c >> i) & 1 else ~bit
                u |= term
            link &= u
    return aut, link


@pytest.mark.parametrize("path", ALL_YAML, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", ["incremental", "baseline"])
def test_slugsin_of_every_shipped_spec_is_the_same_game(path: Path, variant: str) -> None:
    gr1 = translate(load_spec(path), variant)  # type: ignore[arg-type]
    back = build(parse_slugsin(to_slugsin(gr1), "exported.slugsin"))
    ours = [t for p in PARTS for t in gr1.part(p)]
    theirs = [t for t in back.formulas if t.origin.kind == "source"]
    assert [t.part for t in theirs] == [t.part for t in ours]
    aut, link = _linked(gr1, back)
    cache: dict[Any, Any] = {}
    for t, u in zip(ours, theirs, strict=True):
        a = to_bdd(t.formula, aut, cache)
        b = to_bdd(u.formula, aut, cache)
        assert link & ~a.equiv(b) == aut.false, t.origin
    assert synthesize(back).solution.realizable == synthesize(gr1).solution.realizable == \
        (path not in UNREALIZABLE)


def test_slugsin_bit_blasts_integers_as_slugs_does() -> None:
    text = to_slugsin(translate(load_spec(Path("specs/stop_sign.yaml"))))
    head = text[:text.index("[ENV_INIT]")]
    assert "[INPUT]\nsign@0.0.4\nsign@1\nsign@2\nsign_cell@0.0.6\nsign_cell@1\nsign_cell@2\n" \
        in head
    assert "[OUTPUT]\nmove\nattention\nslow_down\nprepare_to_stop\nstop\n" in head
    # the domain bound sign <= 4 on the bits of sign - 0: !b2 | (!b1 & !b0)
    assert "# env_init: domain sign: 0..4\n| ! sign@2 & ! sign@1 & ! sign@0.0.4 1\n" in text
    assert "# env_safety: domain sign: 0..4\n| ! sign@2' & ! sign@1' & ! sign@0.0.4' 1\n" in text
    sections = [line for line in text.splitlines() if line.startswith("[")]
    assert sections == ["[INPUT]", "[OUTPUT]", "[ENV_INIT]", "[ENV_TRANS]", "[ENV_LIVENESS]",
                        "[SYS_INIT]", "[SYS_TRANS]", "[SYS_LIVENESS]"]


def test_slugsin_refuses_semantics_slugs_lacks() -> None:
    import dataclasses

    from incsym.interchange.errors import ExportError
    from incsym.model.spec import Settings

    gr1 = translate(load_spec(Path("specs/work_zone.yaml")))
    moore = dataclasses.replace(gr1, settings=Settings(moore=True))
    with pytest.raises(ExportError) as exc:
        to_slugsin(moore)
    assert str(exc.value) == (
        "work_zone: slugs solves Mealy games in which the system wins once the environment "
        "breaks its safety (moore=False, plus_one=False); this spec has moore=True, "
        "plus_one=False")
    ea = dataclasses.replace(gr1, settings=Settings(qinit="\\E \\A"))
    with pytest.raises(ExportError) as exc:
        to_slugsin(ea)
    assert str(exc.value).endswith("this spec has qinit '\\E \\A'")


# --- reading gr1c -------------------------------------------------------------
def _equivalent(text_a: str, text_b: str, header: str) -> bool:
    """Whether two gr1c SYSTRANS conjunct texts denote the same relation."""
    a = load_gr1_text(f"{header}SYSTRANS: [] {text_a};\n", "a.spc")
    b = load_gr1_text(f"{header}SYSTRANS: [] {text_b};\n", "b.spc")
    game = build_game(a)
    fa = [t.formula for t in a.formulas if t.origin.kind == "source"]
    fb = [t.formula for t in b.formulas if t.origin.kind == "source"]
    assert len(fa) == len(fb) == 1
    return bool(to_bdd(fa[0], game.aut) == to_bdd(fb[0], game.aut))


def load_gr1_text(text: str, name: str, init: str = "ALL_ENV_EXIST_SYS_INIT") -> GR1Spec:
    return build(parse_gr1c(text, name, init))


GR1C_HEADER = "ENV: a b;\nSYS: c d x [0,3];\n"


@pytest.mark.parametrize(("written", "meant"), [
    ("a | b & c", "(a | b) & c"),  # & and | share one precedence, grouping to the left
    ("a & b | c", "(a & b) | c"),
    ("!a & b", "(!a) & b"),
    ("!a | b", "(!a) | b"),
    ("a -> b -> c", "(a -> b) -> c"),  # -> groups to the left too
    ("a <-> b -> c", "a <-> (b -> c)"),
    ("a -> b <-> c", "(a -> b) <-> c"),
    ("a <-> b <-> c", "(a <-> b) <-> c"),
    ("a | b -> c & d", "(a | b) -> (c & d)"),
    ("!x = 1", "!(x = 1)"),
    ("x' != 2", "x' = 0 | x' = 1 | x' = 3"),
    ("x < 2 -> x' > 2", "(x = 0 | x = 1) -> x' = 3"),
    ("x <= 7", "True"),
    ("x = 9", "False"),
])
def test_gr1c_precedence_and_comparisons_as_gr1c_parses_them(written: str, meant: str) -> None:
    assert _equivalent(written, meant, GR1C_HEADER)


@pytest.mark.parametrize(("written", "other"), [
    ("a | b & c", "a | (b & c)"),
    ("a -> b -> c", "a -> (b -> c)"),
])
def test_gr1c_precedence_is_not_the_usual_one(written: str, other: str) -> None:
    assert not _equivalent(written, other, GR1C_HEADER)


def test_gr1c_conjuncts_split_only_at_and_box() -> None:
    gr1 = load_gr1_text("ENV: x;\nSYS: y;\nENVGOAL: []<> x & !y\n& []<> x & y;\n"
                        "SYSTRANS: [] x -> y' & [] !y;\n", "t.spc")
    src = [(t.part, t.origin.name, t.origin.detail, t.origin.loc.line if t.origin.loc else 0)
           for t in gr1.formulas if t.origin.kind == "source"]
    assert src == [("env_prog", "ENVGOAL#1", "x & !y", 3), ("env_prog", "ENVGOAL#2", "x & y", 4),
                   ("sys_safety", "SYSTRANS#1", "x -> y'", 5),
                   ("sys_safety", "SYSTRANS#2", "!y", 5)]


def test_gr1c_integer_ranges_are_enforced_in_the_owners_init_and_safety() -> None:
    gr1 = load_gr1_text("ENV: e [0,2];\nSYS: s [0,4];\n", "r.spc")
    dom = [(t.part, t.text) for t in gr1.formulas if t.origin.kind == "domain"]
    assert dom == [("env_init", "(v0_e >= 0) & (v0_e <= 2)"),
                   ("env_safety", "(X (v0_e >= 0)) & (X (v0_e <= 2))"),
                   ("sys_init", "(v1_s >= 0) & (v1_s <= 4)"),
                   ("sys_safety", "(X (v1_s >= 0)) & (X (v1_s <= 4))")]


@pytest.mark.parametrize(("text", "error"), [
    ("ENV: x;\nSYS: y;\nSYSINIT: x;\n",
     '3:10: SYSINIT mentions "x", a ENV variable; under gr1c\'s default initial condition '
     "ALL_ENV_EXIST_SYS_INIT, SYSINIT is over SYS variables only (--gr1c-init ALL_INIT "
     "allows both)"),
    ("ENV: x;\nSYS: y [0,2];\nSYSTRANS: [] y;\n",
     '3:14: "y" is an integer variable [0,2]; compare it with a number, e.g. y = 0'),
    ("ENV: x;\nSYS: y;\nSYSGOAL: []<> x = 1;\n",
     '3:15: "x" is Boolean; gr1c compares only integer variables with numbers'),
    ("ENV: x;\nSYS: y;\nSYSGOAL: []<> y';\n",
     "3:16: SYSGOAL takes no primed variables (next values are for ENVTRANS and SYSTRANS)"),
    ("ENV: x;\nSYS: y;\nSYSTRANS: [] x & [] y [] x;\n",
     '3:23: SYSTRANS joins its conjuncts with & [] (on one line); got "[]"'),
    ("ENV: x;\nSYS: y;\nSYSTRANS: [] x & [] y | [] x;\n",
     '3:25: expected a formula (True, False, a variable, !, or a parenthesis); got "[]"'),
    ("ENV: x;\nSYS: y;\nSYSTRANS: [] (x & y;\n",
     '3:20: expected ")" closing the parenthesis at line 3, column 14; got ";"'),
    ("ENV: x;\n  SYS: y; ENVINIT: x;\n",
     '2:11: expected a section (ENV:, SYS:, ENVINIT:, ENVTRANS:, ENVGOAL:, SYSINIT:, SYSTRANS:, '
     'SYSGOAL:) at the start of a line; got "ENVINIT"'),
    ("ENV: x;\nSYS: y [0,1.5];\n", "2:11: expected a nonnegative integer for the upper bound of "
     "a domain [0,n]; got 1.5 (gr1c would silently read it as 1; incsym refuses it: write the "
     "integer you mean)"),
    ("ENV: x [0,3];\nSYS: y;\nSYSGOAL: []<> x >= 2.5;\n", "3:20: expected a nonnegative integer "
     "for the comparison x >=; got 2.5 (gr1c would silently read it as 2; incsym refuses it: "
     "write the integer you mean)"),
    ("ENV: x;\nSYS: y;\nSYSGOAL: []<> y;\n# the end", '4:1: a comment ends with a newline in '
     'gr1c (its lexer\'s rule is "#".*"\\n", so gr1c refuses a last line that is a comment '
     "without one); end the file with a newline"),
    ("SYSGOAL: []<> y;\nENVGOAL: []<> x;\n", "1:1: no variables declared; declare them in ENV: "
     "and SYS:"),
])
def test_gr1c_faults_are_located(text: str, error: str) -> None:
    """Each fault as gr1c finds it: its lexer, its grammar, check_gr1c_form in its order."""
    from incsym.interchange.errors import InterchangeError

    with pytest.raises(InterchangeError) as exc:
        parse_gr1c(text, "f.spc")
    assert str(exc.value) == f"f.spc:{error}"


def test_gr1c_all_init_allows_any_variable_in_both_inits() -> None:
    text = "ENV: x;\nSYS: y;\nENVINIT: x & y;\nSYSINIT: x;\nSYSGOAL: []<> y;\n"
    gr1 = load_gr1_text(text, "a.spc", "ALL_INIT")
    assert gr1.init_rule == "gr1c_all_init" and gr1.variant == "gr1c_all_init"
    assert synthesize(gr1).solution.realizable


def test_gr1c_default_is_vacuously_realizable_when_sysinit_cannot_hold() -> None:
    # gr1c's check_realizable compares (∃y. θe ∧ θs) with (∃y. θe ∧ θs ∧ W): both empty
    gr1 = load_gr1_text("ENV: x;\nSYS: y;\nSYSINIT: y & !y;\nSYSGOAL: []<> False;\n", "v.spc")
    res = synthesize(gr1)
    assert res.solution.realizable and res.controller is not None
    from incsym.verify.check import verify

    assert verify(res.controller).ok


def test_gr1c_all_init_needs_an_initial_state_and_every_one_winning() -> None:
    empty = load_gr1_text("ENV: x;\nSYS: y;\nENVINIT: x;\nSYSINIT: !x;\n", "e.spc", "ALL_INIT")
    assert not synthesize(empty).solution.realizable
    cs = counter_strategy(empty)
    assert cs.empty_init and check_counter(*_cert_args(cs)).ok
    some = load_gr1_text("ENV: x;\nSYS: y;\nSYSTRANS: [] y';\nSYSGOAL: []<> y;\n", "s.spc")
    assert synthesize(some).solution.realizable  # the system picks y initially ...
    every = load_gr1_text("ENV: x;\nSYS: y;\nSYSTRANS: [] y' <-> y;\nSYSGOAL: []<> y;\n", "s.spc",
                          "ALL_INIT")
    assert not synthesize(every).solution.realizable  # ... but not under ALL_INIT
    cs = counter_strategy(every)
    assert not cs.empty_init and check_counter(*_cert_args(cs)).ok


def _cert_args(cs: Any) -> tuple[Any, ...]:
    from incsym.certify.store import reload

    b = reload(cs)
    return b.game, b.init, b.move, b.update, list(b.memory), b.empty_init


# --- reading slugs --------------------------------------------------------------
@pytest.mark.parametrize(("text", "error"), [
    ("[INPUT]\na\n[OUTPUT]\nb\n[ENV_INIT]\nb\n",
     "6:1: [ENV_INIT] may not mention b (an output variable); it may mention: input"),
    ("[INPUT]\na\n[OUTPUT]\nb\n[ENV_TRANS]\n| a b'\n",
     "6:5: [ENV_TRANS] may not mention b' (a next output variable); it may mention: input, next "
     "input, output"),
    ("[INPUT]\na\n[SYS_TRANS]\n& a\n", "4:4: premature end of line: an operator lacks an operand"),
    ("[INPUT]\na\n[SYS_TRANS]\na a\n", '4:3: stray characters after the formula: "a"'),
    ("[INPUT]\na\n[SYS_TRANS]\n| a c\n", '4:5: undeclared variable "c"; declared: a'),
    ("[INPUT]\na\na\n", "3:1: variable \"a\" declared twice (slugs also names the next value of "
     "each variable with a \"'\": \"a'\")"),
    ("[INPUT]\na\n[FOO]\n", "3:1: unknown section [FOO]; slugs' sections: [INPUT], [OUTPUT], "
     "[ENV_INIT], [SYS_INIT], [ENV_TRANS], [SYS_TRANS], [ENV_LIVENESS], [SYS_LIVENESS]"),
    ("a\n", "1:1: a line before the first section; start with [INPUT] or another section header"),
    ("[INPUT]\na\n[SYS_TRANS]\n$ 2 a ? 1\n", "4:7: recall ? 1 of a formula not stored yet (1 "
     "stored so far)"),
])
def test_slugsin_faults_are_located(text: str, error: str) -> None:
    from incsym.interchange.errors import InterchangeError

    with pytest.raises(InterchangeError) as exc:
        parse_slugsin(text, "f.slugsin")
    assert str(exc.value) == f"f.slugsin:{error}"


def test_slugsin_memory_buffers_share_formulas() -> None:
    spec = build(parse_slugsin("[INPUT]\na\nb\n[OUTPUT]\nc\n[SYS_TRANS]\n"
                               "$ 3 ^ a b & ? 0 c | ? 1 ! ? 0\n", "m.slugsin"))
    plain = build(parse_slugsin("[INPUT]\na\nb\n[OUTPUT]\nc\n[SYS_TRANS]\n"
                                "| & ^ a b c ! ^ a b\n", "p.slugsin"))
    game = build_game(spec)
    f = next(t.formula for t in spec.formulas)
    g = next(t.formula for t in plain.formulas)
    assert to_bdd(f, game.aut) == to_bdd(g, game.aut)


STRUCT_HEADER = "[INPUT]\na\nb\n[OUTPUT]\nc\nx: 2...5\n[SYS_TRANS]\n"


def _structured(line: str) -> tuple[GR1Spec, Any]:
    from incsym.interchange.structured import parse_structuredslugs

    spec = build(parse_structuredslugs(STRUCT_HEADER + line + "\n", "s.structuredslugs"))
    src = [t.formula for t in spec.formulas if t.origin.kind == "source"]
    assert len(src) == 1
    return spec, src[0]


@pytest.mark.parametrize(("written", "meant"), [
    ("a -> b -> c", "(a -> b) -> c"),  # grammar.wi: Implication groups to the left
    ("a | b & c", "a | (b & c)"),
    ("!a & b", "(!a) & b"),
    ("X a & b", "a' & b"),
    ("next(a) <-> ~b", "a' <-> !b"),
    ("a /\\ b \\/ c", "(a & b) | c"),
    ("a --> b <--> c", "(a -> b) <-> c"),
    ("| a b", "a | b"),  # a line that is already slugsin passes through
    ("x@0.2.5", "x = 3 | x = 5"),  # the least significant bit of x - 2
])
def test_structured_slugs_precedence_as_its_grammar(written: str, meant: str) -> None:
    spec, f = _structured(written)
    _, g = _structured(meant)
    game = build_game(spec)
    dom = _conj(game.aut, [u for t, u in game.conjuncts if t.origin.kind == "domain"])
    assert dom & to_bdd(f, game.aut) == dom & to_bdd(g, game.aut)


@pytest.mark.parametrize(("line", "holds"), [
    ("x' = x + 1", lambda x, xp: xp == x + 1),
    ("x' + 1 = x", lambda x, xp: xp + 1 == x),
    ("x' <= x + 1", lambda x, xp: xp <= x + 1),
    ("x' != x", lambda x, xp: xp != x),
    ("x + x' > 7", lambda x, xp: x + xp > 7),
    ("(x + 3) >= x' + x'", lambda x, xp: x + 3 >= 2 * xp),
])
def test_structured_slugs_arithmetic_is_exact_on_the_declared_range(line: str,
                                                                    holds: Any) -> None:
    spec, f = _structured(line)
    aut = build_game(spec).aut
    u = to_bdd(f, aut)
    x = next(v for v, i in spec.variables.items() if i.shown == "x")
    for a in range(2, 6):
        for b in range(2, 6):
            assert (aut.let({x: a, f"{x}'": b}, u) == aut.true) == holds(a, b), (a, b)


@pytest.mark.parametrize(("line", "error"), [
    ("x' = x - 1", '1:8: subtraction is not supported by slugs\' compiler (it refuses it for its '
     "semantic difficulties); move the term to the other side"),
    ("x * 2 = 4", "1:3: multiplication is not supported by slugs' compiler"),
    ("G a", "1:1: temporal operators (F, G, <>, []) are not GR(1) parts; slugs' compiler refuses "
     "them: write each part in its section"),
    ("a U b", '1:3: the temporal operator "U" is not GR(1); slugs\' compiler refuses it'),
    ("X (a')", "1:4: \"a'\" is primed inside a next operator"),
    ("y = 3", '1:1: undeclared variable "y" (integer variables: x)'),
    ("a + 1 = 2", '1:1: "a" is Boolean; only integer variables and numbers take part in '
     "arithmetic"),
    ("a ^ b | c", '1:3: slugs\' compiler does not translate an infix "^" (its '
     'parseSimpleFormula has no case for it); write the line in slugsin prefix notation, e.g. '
     '"^ a b"'),
])
def test_structured_slugs_faults_are_located(line: str, error: str) -> None:
    from incsym.interchange.errors import InterchangeError
    from incsym.interchange.structured import parse_structuredslugs

    with pytest.raises(InterchangeError) as exc:
        parse_structuredslugs(STRUCT_HEADER + line + "\n", "s.structuredslugs")
    line_no = STRUCT_HEADER.count("\n") + 1
    want = error.replace("1:", f"{line_no}:", 1)
    assert str(exc.value) == f"s.structuredslugs:{want}"


def test_liveness_over_next_values_is_a_monitored_step_goal() -> None:
    from incsym.interchange.structured import parse_structuredslugs

    text = "[OUTPUT]\nx: 0...3\n[SYS_TRANS]\nx' = x + 1 | x = 3\n[SYS_LIVENESS]\nx' = 3\n"
    gr1 = build(parse_structuredslugs(text, "m.structuredslugs"))
    aux = [v for v, i in gr1.variables.items() if i.aux]
    assert aux == ["m0"] and gr1.variables["m0"].shown == "[SYS_LIVENESS#1]"
    monitors = [t for t in gr1.formulas if t.origin.kind == "monitor"]
    assert [(t.part, t.text) for t in monitors] == [("sys_safety", "(X m0) <-> (X (v0_x = 3))")]
    assert [t.text for t in gr1.part("sys_prog")] == ["m0"]
    assert synthesize(gr1).solution.realizable


def test_names_clashing_with_omega_are_kept_for_display_only(tmp_path: Path) -> None:
    spec = tmp_path / "names.slugsin"
    spec.write_text("[INPUT]\nX\nx_0\n[OUTPUT]\nnext\nTRUE\n[SYS_TRANS]\n| ! X' next'\n"
                    "[SYS_LIVENESS]\n| TRUE x_0\n")
    gr1 = load_gr1(spec)
    assert [i.shown for i in gr1.variables.values()] == ["X", "x_0", "next", "TRUE"]
    assert list(gr1.variables) == ["v0_X", "v1_x_0", "v2_next", "v3_TRUE"]
    r = CliRunner().invoke(main, ["synth", str(spec), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "variables   env 2: X, x_0" in r.stdout and "sys 2: next, TRUE" in r.stdout


@pytest.mark.parametrize("path", ALL_YAML, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", ["incremental", "baseline"])
def test_gr1c_of_every_shipped_spec_is_the_same_game(path: Path, variant: str) -> None:
    from incsym.interchange.foreign import rename
    from incsym.interchange.gr1c import to_gr1c

    gr1 = translate(load_spec(path), variant)  # type: ignore[arg-type]
    back = build(parse_gr1c(to_gr1c(gr1), "exported.spc"))
    to_ours = {v: i.shown for v, i in back.variables.items()}
    aut = build_game(gr1).aut
    # x' = x is written out over x's values, so compare within the declared ranges
    dom = _conj(aut, [to_bdd(t.formula, aut) for t in gr1.formulas if t.origin.kind == "domain"])
    for part in PARTS:  # ENVINIT and SYSINIT are one conjunction; the others one per formula
        ours = [dom & to_bdd(t.formula, aut) for t in gr1.part(part)]
        theirs = [dom & to_bdd(rename(t.formula, to_ours), aut) for t in back.part(part)
                  if t.origin.kind == "source"]
        if part in ("env_init", "sys_init"):
            assert _conj(aut, ours) == _conj(aut, theirs), part
        else:
            assert ours == theirs, part
    assert synthesize(back).solution.realizable == (path not in UNREALIZABLE)


def _conj(aut: Any, us: list[Any]) -> Any:
    out = aut.true
    for u in us:
        out &= u
    return out


def test_gr1c_export_shifts_domains_and_refuses_what_gr1c_lacks(tmp_path: Path) -> None:
    from incsym.interchange.errors import ExportError
    from incsym.interchange.gr1c import to_gr1c
    from incsym.interchange.structured import parse_structuredslugs

    spec = build(parse_structuredslugs("[INPUT]\na\n[OUTPUT]\nl: 3...6\n[SYS_INIT]\nl = 4\n"
                                       "[SYS_TRANS]\nl' = l | a\n", "w.structuredslugs"))
    text = to_gr1c(spec)
    assert "SYS: l [0,3];" in text and "SYSINIT: (l <= 3) & (l = 1);" in text
    back = build(parse_gr1c(text, "w.spc"))
    assert synthesize(back).solution.realizable == synthesize(spec).solution.realizable
    mixed = build(parse_slugsin("[INPUT]\na\n[OUTPUT]\nx\n[SYS_INIT]\n| a x\n", "m.slugsin"))
    with pytest.raises(ExportError) as exc:
        to_gr1c(mixed)
    assert str(exc.value) == (
        "m: gr1c's default initial condition ALL_ENV_EXIST_SYS_INIT needs SYSINIT over SYS "
        "variables only; SYS_INIT#1: | a x (m.slugsin:6) mentions a")


# specs on which gr1c's default rule and slugs' rule differ: SYSINIT cannot hold
NO_START = [
    # gr1c: no initial state, realizable; its slugsin gets ENV_INIT 0 (no initial state)
    ("a.spc", "ENV: x;\nSYS: y;\nSYSINIT: y & !y;\n", 0, {"slugsin": 0, "gr1c": 0}),
    # slugs: unrealizable (the initial input has no answer); gr1c cannot say so
    ("b.slugsin", "[INPUT]\nx\n[OUTPUT]\ny\n[SYS_INIT]\n& y ! y\n", 1,
     {"slugsin": 1, "gr1c": 2}),
    # both inits impossible: realizable for both tools
    ("c.slugsin", "[INPUT]\nx\n[OUTPUT]\ny\n[ENV_INIT]\n& x ! x\n[SYS_INIT]\n& y ! y\n", 0,
     {"slugsin": 0, "gr1c": 0}),
    ("d.spc", "ENV: x;\nSYS: y;\nENVINIT: x & !x;\nSYSINIT: y & !y;\n", 0,
     {"slugsin": 0, "gr1c": 0}),
]


@pytest.mark.parametrize(("name", "text", "verdict", "exports"), NO_START,
                         ids=[n for n, *_ in NO_START])
def test_export_keeps_the_verdict_when_sys_init_cannot_hold(
        tmp_path: Path, name: str, text: str, verdict: int, exports: dict[str, int]) -> None:
    spec = tmp_path / name
    spec.write_text(text)
    r = CliRunner().invoke(main, ["synth", str(spec), "--out", str(tmp_path)])
    assert r.exit_code == verdict, r.output
    for fmt, ext in (("slugsin", ".slugsin"), ("gr1c", ".spc")):
        out = tmp_path / f"out_{spec.stem}{ext}"
        e = CliRunner().invoke(main, ["spec", str(spec), "--to", fmt, "-o", str(out)])
        if exports[fmt] == 2:
            assert e.exit_code == 2
            assert e.stderr == (
                f"Error: {spec.stem}: SYS_INIT cannot hold (SYS_INIT#1: & y ! y ({spec}:6)) "
                "while ENV_INIT can, so the spec is unrealizable (an initial input has no "
                "initial answer); gr1c's default ALL_ENV_EXIST_SYS_INIT calls such a file "
                "realizable (it has no initial state at all), so no gr1c file has this "
                "verdict\n")
            continue
        assert e.exit_code == 0, e.output
        back = CliRunner().invoke(main, ["synth", str(out), "--out", str(tmp_path)])
        assert back.exit_code == exports[fmt], (fmt, back.output)
    if name == "a.spc":
        written = (tmp_path / "out_a.slugsin").read_text()
        assert written.split("[ENV_INIT]\n")[1].splitlines()[:2] == [
            "# gr1c's ALL_ENV_EXIST_SYS_INIT: SYSINIT cannot hold, so gr1c finds no initial "
            "state and calls the spec realizable; ENV_INIT 0 says the same to slugs", "0"]


def test_a_yaml_spec_whose_sys_init_cannot_hold_is_not_written_for_gr1c(tmp_path: Path) -> None:
    text = Path("specs/stop_sign.yaml").read_text().replace(
        '    - name: start_moving\n      formula: "move"',
        '    - name: start_moving\n      formula: "move & stop"')
    spec = tmp_path / "stuck.yaml"
    spec.write_text(text)
    r = CliRunner().invoke(main, ["synth", str(spec), "--out", str(tmp_path)])
    assert r.exit_code == 1  # no initial answer (exactly one action at a time)
    g = CliRunner().invoke(main, ["spec", str(spec), "--to", "gr1c"])
    assert g.exit_code == 2
    assert g.stderr.startswith("Error: stop_sign: sys_init cannot hold (actions exactly_one: "
                               f"exclusivity of actions ({spec}:")
    assert g.stderr.endswith("so no gr1c file has this verdict\n")
    out = tmp_path / "stuck.slugsin"
    s = CliRunner().invoke(main, ["spec", str(spec), "--to", "slugsin", "-o", str(out)])
    assert s.exit_code == 0
    assert CliRunner().invoke(main, ["synth", str(out), "--out", str(tmp_path)]).exit_code == 1


def test_cli_spec_exports_and_reads_back(tmp_path: Path) -> None:
    out = tmp_path / "stop.slugsin"
    r = CliRunner().invoke(main, ["spec", "specs/stop_sign.yaml", "--to", "slugsin", "-o",
                                  str(out)])
    assert r.exit_code == 0 and r.stdout == f"wrote {out}\n"
    assert out.read_text() == to_slugsin(translate(load_spec(Path("specs/stop_sign.yaml"))))
    s = CliRunner().invoke(main, ["synth", str(out), "--out", str(tmp_path)])
    assert s.exit_code == 0, s.output
    assert "semantics   slugs (moore=False plus_one=False qinit=\\A \\E)" in s.stdout
    assert f"saved       {tmp_path / 'stop.slugs.controller.json'}" in s.stdout
    g = CliRunner().invoke(main, ["spec", "specs/stop_sign.yaml", "--to", "gr1c"])
    assert g.exit_code == 0 and g.stdout.startswith("# stop_sign (incremental), written by incsym")
    assert "ENV: sign [0,4] sign_cell [0,6];" in g.stdout


def test_cli_format_detection_and_its_errors(tmp_path: Path) -> None:
    odd = tmp_path / "spec.txt"
    odd.write_text("ENV: x;\nSYS: y;\n")
    r = CliRunner().invoke(main, ["synth", str(odd)])
    assert r.exit_code == 2
    assert r.stderr.startswith(f"Error: {odd}: cannot tell the format from the extension '.txt'")
    ok = CliRunner().invoke(main, ["synth", str(odd), "--from", "gr1c", "--out",
                                   str(tmp_path)])
    assert ok.exit_code == 0, ok.output
    base = CliRunner().invoke(main, ["synth", str(odd), "--from", "gr1c", "--baseline"])
    assert base.exit_code == 2
    assert base.stderr == (f"Error: {odd}: --baseline applies to incsym's YAML specs "
                           "(refinement trees); this is a gr1c file\n")
    init = CliRunner().invoke(main, ["synth", "specs/stop_sign.yaml", "--gr1c-init", "ALL_INIT"])
    assert init.exit_code == 2
    assert init.stderr == ("Error: specs/stop_sign.yaml: --gr1c-init applies to gr1c files "
                           "(.spc); this is a yaml file\n")
    binary = tmp_path / "bad.spc"
    binary.write_bytes(b"ENV: x;\n\xff\n")
    b = CliRunner().invoke(main, ["synth", str(binary)])
    assert b.exit_code == 2
    assert b.stderr == f"Error: {binary}:2:1: not a text file (invalid UTF-8 byte 0xff)\n"


def test_play_table_and_mealy_on_an_imported_spec(tmp_path: Path) -> None:
    spec = tmp_path / "two.spc"
    spec.write_text("ENV: x;\nSYS: y;\nENVINIT: x;\nENVGOAL: []<> x;\nSYSINIT: y;\n"
                    "SYSGOAL: []<> (y & x) & []<> !y;\n")
    trace = tmp_path / "t.yaml"
    trace.write_text("steps:\n  - {x: true}\n  - {x: false}\n  - {x: true}\n")
    p = CliRunner().invoke(main, ["play", str(spec), "--trace", str(trace)])
    assert p.exit_code == 0, p.output
    assert p.stdout == "step  env  sys\n0     x    y\n1     -    -\n2     x    -\n"
    bad = tmp_path / "bad.yaml"
    bad.write_text("steps:\n  - {x: false}\n")
    b = CliRunner().invoke(main, ["play", str(spec), "--trace", str(bad)])
    assert b.exit_code == 1
    assert b.stderr == (f"Error: step 0: initial perception {{x=0}} violates the environment "
                        f"assumption ENVINIT#1: x ({spec}:3)\n")
    # every choice is a complete assignment: "!y" (y false) is not "-" (no choice at all)
    t = CliRunner().invoke(main, ["table", str(spec)])
    assert t.exit_code == 0, t.output
    assert t.stdout == ("env  always allowed  in some contexts\n"
                        "!x   !y, y           -\n"
                        "x    y               !y\n")
    j = CliRunner().invoke(main, ["table", str(spec), "--json"])
    assert json.loads(j.stdout)["rows"] == [
        {"perception": {"x": False}, "always": [{"y": False}, {"y": True}], "sometimes": []},
        {"perception": {"x": True}, "always": [{"y": True}], "sometimes": [{"y": False}]}]
    dot = tmp_path / "m.dot"
    m = CliRunner().invoke(main, ["synth", str(spec), "--mealy", str(dot), "--out",
                                  str(tmp_path)])
    assert m.exit_code == 0, m.output
    assert f"mealy       5 states, 10 transitions -> {dot}" in m.stdout.splitlines()
    assert dot.read_text() == """digraph "two_gr1c_mealy" {
  rankdir=LR;
  node [shape=box, fontsize=9]; "init" [shape=point];
  s0 [label="x=1, y=1\\ngoal 0"];
  s1 [label="x=0, y=0\\ngoal 1"];
  s2 [label="x=1, y=0\\ngoal 1"];
  s3 [label="x=0, y=0\\ngoal 0"];
  s4 [label="x=1, y=0\\ngoal 0"];
  "init" -> s0;
  s0 -> s1;
  s0 -> s2;
  s1 -> s3;
  s1 -> s4;
  s2 -> s3;
  s2 -> s4;
  s3 -> s3;
  s3 -> s0;
  s4 -> s3;
  s4 -> s0;
}
"""


def test_mealy_follows_the_gr1c_initial_conditions(tmp_path: Path) -> None:
    # gr1c's tests/specs/count_onestep.spc: under ALL_INIT every y in 0..2 is a start
    spec = tmp_path / "count.spc"
    spec.write_text("ENV: ;\nSYS: y [0,2];\nENVINIT: ;\nENVTRANS:;\nENVGOAL: ;\n\nSYSINIT: ;\n"
                    "SYSTRANS: ;\nSYSGOAL: []<>(y = 1 & y != 0);\n")
    dot = tmp_path / "c.dot"
    r = CliRunner().invoke(main, ["synth", str(spec), "--gr1c-init", "ALL_INIT", "--mealy",
                                  str(dot), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert [ln for ln in dot.read_text().splitlines() if "->" in ln or "label" in ln] == [
        '  s0 [label="y=0"];', '  s1 [label="y=1"];', '  s2 [label="y=2"];',
        '  "init" -> s0;', '  "init" -> s1;', '  "init" -> s2;',
        "  s0 -> s1;", "  s1 -> s0;", "  s2 -> s1;"]
    # the default rule: one answer to the (empty) initial perception
    d = CliRunner().invoke(main, ["synth", str(spec), "--mealy", str(dot), "--out",
                                  str(tmp_path)])
    assert d.exit_code == 0, d.output
    assert sum('"init" ->' in ln for ln in dot.read_text().splitlines()) == 1
    # realizable for gr1c without any initial state: an empty machine, exit 0
    none = tmp_path / "none.spc"
    none.write_text("ENV: x;\nSYS: y [0,2];\nSYSINIT: y = 3;\n")
    e = CliRunner().invoke(main, ["synth", str(none), "--mealy", str(dot), "--out",
                                  str(tmp_path)])
    assert e.exit_code == 0, e.output
    assert (f"mealy       0 states, 0 transitions -> {dot}  (no initial state, so no play: the "
            "spec is realizable without one)") in e.stdout.splitlines()
    assert dot.read_text() == ('digraph "none_gr1c_mealy" {\n  rankdir=LR;\n'
                               '  node [shape=box, fontsize=9]; "init" [shape=point];\n}\n')


def test_play_takes_an_omitted_integer_at_the_low_end_of_its_range(tmp_path: Path) -> None:
    spec = tmp_path / "r.structuredslugs"
    spec.write_text("[INPUT]\nx: 2...5\n[OUTPUT]\ny: 0...9\n[SYS_TRANS]\ny' = x' + 1\n")
    trace = tmp_path / "t.yaml"
    trace.write_text("steps:\n  - {}\n  - {x: 4}\n  -\n")
    p = CliRunner().invoke(main, ["play", str(spec), "--trace", str(trace), "--json"])
    assert p.exit_code == 0, p.output
    steps = json.loads(p.stdout)["steps"]
    assert [s["env"] for s in steps] == [{"x": 2}, {"x": 4}, {"x": 2}]
    assert [s["sys"]["y"] for s in steps[1:]] == [5, 3]


def test_explain_imported_spec_names_the_files_lines(tmp_path: Path) -> None:
    spec = tmp_path / "un.spc"
    spec.write_text("ENV: x;\nSYS: y;\n\nENVINIT:x;\nENVGOAL:[]<>x;\n\nSYSTRANS:[](x' -> !y');\n"
                    "SYSGOAL:[]<>(y&x);\n")
    r = CliRunner().invoke(main, ["explain", str(spec), "--out", str(tmp_path)])
    assert r.exit_code == 1
    out = r.stdout.splitlines()
    assert out[1:3] == [f"  {spec}:7: SYSTRANS#1: (x' -> !y')", f"  {spec}:8: SYSGOAL#1: (y&x)"]
    assert out[4] == ("counter-play: the environment's certified counter-strategy, answering the "
                      "controller of the spec without SYSTRANS#1:")
    assert out[-2].startswith("certified: the counter-strategy passed its independent check")
    trace = tmp_path / "un.gr1c.counterplay.yaml"
    assert out[-1] == f"wrote {trace}"
    assert "steps:\n- x: true\n" in trace.read_text()


# --- robustness: any text is read or refused with a location, never a traceback ------
_GR1C_ALPHABET = ["ENV:", "SYS:", "ENVINIT:", "SYSTRANS:", "SYSGOAL:", "ENVTRANS:", " x", " y",
                  " z [0,3]", ";", " [] ", " []<> ", " & [] ", "&", "|", "!", "->", "<->", "(",
                  ")", "'", "=", "!=", "<", " 2", "True", "\n", "#c\n", "[", "]", ","]
_SLUGS_ALPHABET = ["[INPUT]", "[OUTPUT]", "[ENV_TRANS]", "[SYS_LIVENESS]", "[SYS_INIT]", "a",
                   "b'", "x: 0...3", "x", "x'", "x@1", "&", "|", "^", "!", "~", "0", "1", "$ 2",
                   "? 0", "->", "<->", "(", ")", "=", "+", "<=", "X", "G", "\n", " "]


def _read_or_refuse(parse: Any, text: str) -> None:
    from incsym.interchange.errors import InterchangeError

    try:
        build(parse(text, "fuzz"))
    except InterchangeError as exc:
        assert str(exc).startswith("fuzz:") and str(exc).split(":")[1].isdigit()


@settings(max_examples=150, deadline=None)
@given(st.lists(st.sampled_from(_GR1C_ALPHABET), max_size=40))
def test_any_gr1c_text_is_read_or_refused_with_a_location(parts: list[str]) -> None:
    _read_or_refuse(parse_gr1c, "".join(parts))


@settings(max_examples=150, deadline=None)
@given(st.lists(st.sampled_from(_SLUGS_ALPHABET), max_size=40))
def test_any_slugs_text_is_read_or_refused_with_a_location(parts: list[str]) -> None:
    from incsym.interchange.structured import parse_structuredslugs

    text = " ".join(parts)
    _read_or_refuse(parse_slugsin, text)
    _read_or_refuse(parse_structuredslugs, text)


def test_deep_nesting_is_refused_with_a_location() -> None:
    from incsym.interchange.errors import InterchangeError
    from incsym.interchange.structured import parse_structuredslugs

    with pytest.raises(InterchangeError, match=r"^d:3:\d+: formula nested deeper than 200 "):
        parse_gr1c("ENV: x;\nSYS: y;\nSYSGOAL: []<> " + "(" * 300 + "x" + ")" * 300 + ";\n",
                   "d")
    with pytest.raises(InterchangeError, match=r"^d:4:\d+: formula nested deeper than 150 "):
        parse_structuredslugs("[INPUT]\nx\n[SYS_TRANS]\n" + "(" * 300 + "x" + ")" * 300, "d")
    with pytest.raises(InterchangeError) as exc:  # the first level past the limit
        parse_structuredslugs("[INPUT]\nx\n[SYS_TRANS]\n" + "(" * 150 + "x" + ")" * 150, "d")
    assert str(exc.value) == "d:4:151: formula nested deeper than 150 levels"
    with pytest.raises(InterchangeError, match=r"^d:4:\d+: formula nested deeper than 500 "):
        parse_slugsin("[INPUT]\nx\n[SYS_TRANS]\n" + "! ^ x " * 600 + "x", "d")
    chain = parse_slugsin("[OUTPUT]\ny\n[SYS_TRANS]\n" + "& y' " * 400 + "y'\n", "c")
    assert synthesize(build(chain)).solution.realizable  # long chains are flattened


@pytest.mark.parametrize("depth", [17, 60, 140])
@pytest.mark.parametrize("body", ["b' | a", "x' + 1 = x", "(x' + 1) = x & !b"])
def test_deep_but_legal_nesting_reads_as_without_it(depth: int, body: str) -> None:
    from incsym.interchange.structured import parse_structuredslugs

    head = "[INPUT]\na\nx: 0...3\n[OUTPUT]\nb\n[SYS_TRANS]\n"
    deep = parse_structuredslugs(head + "(" * depth + body + ")" * depth + "\n", "d")
    flat = parse_structuredslugs(head + body + "\n", "d")
    assert deep.formulas[0].formula == flat.formulas[0].formula


def test_an_imported_specs_vacuity_findings_only_warn(tmp_path: Path) -> None:
    # gr1c's trivial_mustblock: realizable for gr1c, won by blocking the environment
    spec = tmp_path / "block.spc"
    spec.write_text("ENV: x;\nSYS: y;\n\nENVGOAL: []<> x & !y\n& []<> x & y;\n\n"
                    "SYSGOAL: []<> False;\n")
    r = CliRunner().invoke(main, ["synth", str(spec), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    vac = [line for line in r.stdout.splitlines() if line.startswith("vacuity")]
    assert len(vac) == 2 and all(line.startswith("vacuity     warning: ") for line in vac)
    assert "it wins by blocking the environment [ENVGOAL#1: x & !y" in vac[1]
    tulip = CliRunner().invoke(main, ["synth", str(spec), "--gr1c-init", "ALL_INIT",
                                      "--engine", "tulip"])
    assert tulip.exit_code == 2
    assert tulip.stderr == (f"Error: {spec}: --engine tulip and --cross-check have no gr1c "
                            "ALL_INIT semantics (tulip's qinit '\\A \\A' differs); use the "
                            "omega engine\n")


def test_tulip_and_cross_check_compare_only_where_the_init_rules_coincide(
        tmp_path: Path) -> None:
    stuck = tmp_path / "stuck.spc"
    stuck.write_text("ENV: x;\nSYS: y;\nSYSINIT: y & !y;\n")
    why = (f"Error: {stuck}: --engine tulip and --cross-check decide qinit '\\A \\E', which "
           "differs here from gr1c's rule: SYSINIT cannot hold: gr1c's ALL_ENV_EXIST_SYS_INIT "
           "then calls the spec realizable (no initial state), qinit '\\A \\E' unrealizable "
           "(ENVINIT can hold and has no initial answer); use the omega engine\n")
    for extra in (["--engine", "tulip"], ["--cross-check"]):
        r = CliRunner().invoke(main, ["synth", str(stuck), *extra, "--out", str(tmp_path)])
        assert r.exit_code == 2 and r.stdout == "" and r.stderr == why, r.output
    # a satisfiable SYSINIT: the rules coincide, and all three solvers are asked
    fine = tmp_path / "fine.spc"
    fine.write_text("ENV: x;\nSYS: y;\nSYSINIT: y;\nSYSTRANS: [] (y' <-> x');\n")
    c = CliRunner().invoke(main, ["synth", str(fine), "--cross-check", "--out", str(tmp_path)])
    assert c.exit_code == 0, c.output
    assert ("cross-check native yes  omega yes  tulip yes  gr1py yes  (agree)"
            in c.stdout.splitlines())
    # no initial state on either side: both rules call it realizable
    none = tmp_path / "none.spc"
    none.write_text("ENV: x;\nSYS: y;\nENVINIT: x & !x;\nSYSINIT: y & !y;\n")
    t = CliRunner().invoke(main, ["synth", str(none), "--engine", "tulip"])
    assert t.exit_code == 0 and "realizable  yes" in t.stdout.splitlines(), t.output
