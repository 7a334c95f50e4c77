"""Names: the loader refuses every engine's keywords, and every name it accepts works.

The keywords are read from the installed lexers (omega, dd, TuLiP, gr1py), so
a new keyword in a dependency fails here; gr1c's and slugs' come from their
sources (cited in incsym/names.py). The hypothesis suites (slow) generate
names, keywords and YAML mutations and run every command on them; with the
names of an accepted spec changed, every outcome must stay the same.
"""

from __future__ import annotations

import copy
import keyword
import random
import re
import tempfile
from pathlib import Path
from typing import Any

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from incsym.cli import main
from incsym.names import KEYWORDS, Role, bit_clash, gr1py_names, next_clash, reserved_reason
from incsym.quiet import silenced
from names_harness import (
    CANONICAL,
    ROLES,
    check_output,
    invoke,
    isolated,
    run_all_isolated,
    spec_doc,
    write_case,
)

# gr1c, src/gr1c_scan.l; slugs, tools/StructuredSlugsParser/slugs/compiler.py (tokenize)
GR1C_WORDS = ("True", "False")
SLUGS_WORDS = ("X", "F", "G", "U", "W", "FALSE", "TRUE", "next", "LEASTSIGNIFICANTBITOVERWRITES")


def engine_words() -> dict[str, set[str]]:
    """Every word some back end's lexer treats as other than a name."""
    from dd._parser import Lexer as DdLexer
    from omega.logic.lexyacc import Lexer as OmegaLexer

    with silenced():
        import gr1py.form.gr1c as gr1py_lexer
        from tulip.spec.lexyacc import Lexer as TulipLexer

        tulip = TulipLexer()
    gr1py = {f.__doc__ for name, f in vars(gr1py_lexer).items()
             if name.startswith("t_") and callable(f) and f.__doc__ and f.__doc__.isalpha()}
    return {"omega": set(OmegaLexer.reserved) | set(OmegaLexer.values),
            "dd": set(DdLexer().reserved), "tulip": set(tulip.reserved) | set(tulip.values),
            "gr1py": gr1py, "gr1c": set(GR1C_WORDS), "slugs": set(SLUGS_WORDS)}


def test_every_engine_keyword_is_reserved() -> None:
    words = engine_words()
    assert {"U", "ite", "VARIABLE", "next"} <= words["omega"]
    assert words["gr1py"] == {"True", "False"}
    for tool, ws in words.items():
        for w in ws:
            assert reserved_reason(w) is not None, (tool, w)
    for w in words["gr1py"]:  # its lexer tries these before names: Trueish is True ish
        assert reserved_reason(w + "ish") is not None
    for w in ("true", "True", "tRuE", "FALSE", "fAlse"):  # TuLiP upper-cases true/false
        assert reserved_reason(w) is not None


def test_near_keywords_stay_usable() -> None:
    for w in ("Xs", "nexts", "iterate", "TRUEish", "ENV", "SYS", "ENVINIT", "Gx", "inn",
              "and_", "lambda1", "match", "case", "A", "E", "sign_cell", "none1", "absent_",
              "Next", "u", "x_0"):
        assert reserved_reason(w) is None, w


@pytest.mark.parametrize("word", [*sorted(KEYWORDS), "tRuE", "Falsely", "_goal", "9lives"])
def test_a_reserved_action_is_refused_at_load(word: str, tmp_path: Path) -> None:
    doc = spec_doc(dict(CANONICAL, halt=word))
    p = tmp_path / "spec.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    r = CliRunner().invoke(main, ["synth", str(p), "--out", str(tmp_path / "o")])
    assert (r.exit_code, r.stdout) == (2, "")
    line = r.stderr.rstrip("\n")
    assert "\n" not in line
    assert re.fullmatch(rf'Error: {re.escape(str(p))}:\d+: actions\.names\[1\]: action name '
                        rf'(must be an identifier .*got "{re.escape(word)}": .*|'
                        rf'"{re.escape(word)}" is .*; rename it \(reserved words: .*\))', line)
    assert not (tmp_path / "o").exists()


def test_python_keywords_are_renamed_for_gr1py_only_and_freshly() -> None:
    names = gr1py_names(["yield", "yield_kw", "class", "class_kw_next", "go", "in"])
    assert names == {"yield": "yield_kw1", "class": "class_kw1", "in": "in_kw"}
    taken = {"yield", "yield_kw", "class", "class_kw_next", "go", "in"}
    for new in names.values():
        assert new not in taken and f"{new}_next" not in taken
        assert all(new != f"{v}_next" for v in taken)


def test_each_role_refuses_only_the_words_read_where_it_goes() -> None:
    for word in ("class", "yield", "lambda", "in", "not"):  # Python's: gr1py gets them renamed
        assert reserved_reason(word, "variable") is None, word
    for word in ("U", "next", "ite", "G", "True", "_x", "class"):  # never in a formula
        assert reserved_reason(word, "label") is None, word
    assert reserved_reason("U", "symbol") is None and reserved_reason("_x", "symbol") is None
    for word in ("X", "exactly", "moving", "stationary", "none", "absent", "tRuE", "FALSE"):
        assert reserved_reason(word, "symbol") is not None, word
    for word in ("none", "absent"):
        assert reserved_reason(word, "label") is not None, word
    assert reserved_reason("U", "variable") is not None  # omega's until


# a name in every role that a back end or Python reserves but where it goes nobody reads
KEYWORDISH = {"spec": "def", "tree": "class", "root": "lambda", "leaf": "U", "lv0": "class",
              "lv1": "next", "far": "X", "near": "ite", "go": "yield", "halt": "import",
              "here": "nonlocal", "r1": "G", "r2": "F", "r3": "True", "r4": "_r4",
              "r5": "while", "scenario": "assert"}


def test_keywords_that_reach_no_formula_give_the_same_outcomes_in_every_command(
        tmp_path: Path) -> None:
    got = run_all_isolated(tmp_path, KEYWORDISH)
    assert got == _base()
    assert got["synth"][2] == "native yes  omega yes  tulip yes  gr1py yes  (agree)"
    assert got["synth_unreal"][1] == "native no  omega no  tulip no  gr1py no  (agree)"


def test_bit_names_are_found_for_the_integer_variables_only() -> None:
    assert bit_clash("sign_0", ["sign", "sign_cell"]) == "sign"
    assert bit_clash("sign_cell_12", ["sign", "sign_cell"]) == "sign_cell"
    assert bit_clash("sign_x", ["sign"]) is None
    assert bit_clash("sign_0", ["other"]) is None


# --- every command on renamed specs ---------------------------------------------------
TRICKY = {"spec": "Xs", "tree": "match", "root": "TRUEish", "leaf": "ENV", "lv0": "inn",
          "lv1": "lambda_", "far": "A", "near": "E", "go": "Gx", "halt": "SYS",
          "here": "iterate", "r1": "U1", "r2": "W_", "r3": "case", "r4": "Gx_nexts",
          "r5": "none1", "scenario": "absent_"}
_BASE: dict[str, Any] = {}


def _base() -> dict[str, Any]:
    if not _BASE:
        with tempfile.TemporaryDirectory() as d:
            _BASE.update(run_all_isolated(Path(d), CANONICAL))
    return _BASE


def test_near_keyword_names_give_the_same_outcomes_in_every_command(tmp_path: Path) -> None:
    got = run_all_isolated(tmp_path, TRICKY)
    assert got == _base()
    assert got["synth"][2] == "native yes  omega yes  tulip yes  gr1py yes  (agree)"
    assert got["synth_unreal"][1] == "native no  omega no  tulip no  gr1py no  (agree)"


def _variable_roles(n: dict[str, str]) -> list[str]:
    """Names that become game variables (or decide them), and so must be unique."""
    return [n["tree"], f"{n['tree']}_cell", n["go"], n["halt"], n["root"], n["leaf"],
            n["here"]]


ROLE: dict[str, Role] = {"tree": "variable", "go": "variable", "halt": "variable",
                        "root": "symbol", "leaf": "symbol", "here": "symbol"}
"""What each name of the harness becomes; the others are labels."""


def _reserved(role: str, name: str) -> str | None:
    return reserved_reason(name, ROLE.get(role, "label"))


def _acceptable(n: dict[str, str]) -> bool:
    """Whether the loader must accept the names `n` (all usable, none clashing)."""
    if any(_reserved(role, v) is not None for role, v in n.items()):
        return False
    unique = _variable_roles(n)
    if len(set(unique)) != len(unique) or len({n["lv0"], n["lv1"]}) != 2:
        return False
    if len({n["far"], n["near"]}) != 2 or len({n[f"r{i}"] for i in range(1, 6)}) != 5:
        return False
    ints = [n["tree"], f"{n['tree']}_cell"]
    variables = [*ints, n["go"], n["halt"]]
    return all(bit_clash(v, ints) is None and next_clash(v, variables) is None
               for v in variables)


def _all_words() -> list[str]:
    words = sorted(set().union(*engine_words().values()) | set(KEYWORDS))
    variants = [w.lower() for w in words] + [w.upper() for w in words] + \
        [w.capitalize() for w in words]
    return sorted(set(words + variants + keyword.kwlist + ["True_", "Falsey", "_x", "__"]))


WORDS = _all_words()
NEAR = ["Xs", "nexts", "iterate", "TRUEish", "ENV", "SYS", "Gx", "inn", "lambda_", "A", "E",
        "U1", "W_", "none1", "absent_", "obj_0", "obj_cell", "obj_cell_1", "Next", "x", "y"]
ident = st.one_of(
    st.sampled_from(NEAR),
    st.from_regex(r"[A-Za-z][A-Za-z0-9_]{0,10}", fullmatch=True),
    st.sampled_from(WORDS),
    st.builds(lambda w, d: f"{w}_{d}", st.sampled_from(["obj", "nexts", "tiny"]),
              st.integers(0, 12)),
    st.text(min_size=0, max_size=5),
)


usable = st.one_of(
    st.sampled_from(NEAR),
    st.from_regex(r"[A-Za-z][A-Za-z0-9_]{0,10}", fullmatch=True),
    st.builds(lambda w, s: w + s, st.sampled_from(WORDS), st.sampled_from(["1", "_x", "s"])),
    st.builds(lambda w: "x" + w, st.sampled_from(WORDS)),
).filter(lambda w: reserved_reason(w) is None)


@pytest.mark.slow
@settings(max_examples=30, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(st.lists(usable, min_size=len(ROLES), max_size=len(ROLES), unique=True))
def test_usable_names_give_the_same_outcomes_in_every_command(words: list[str]) -> None:
    names = dict(zip(ROLES, words, strict=True))
    with tempfile.TemporaryDirectory() as d:
        case = write_case(Path(d), names)
        r = invoke(["spec", str(case.spec)])
        if r.exit_code != 0:  # only a clash with an omega bit or gr1py next name refuses
            assert not _acceptable(names), (names, r.stderr)
            assert re.search("has the name of (a bit|the next value) of the", r.stderr), r.stderr
            event("refused: an omega bit or gr1py next name")
            return
        event("accepted: every command run")
        got = run_all_isolated(Path(d), names)
    assert got == _base(), names


@pytest.mark.slow
@settings(max_examples=200, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.fixed_dictionaries({role: st.one_of(st.just(CANONICAL[role]), ident)
                              for role in ROLES}))
def test_generated_names_are_refused_at_load_or_work_in_every_command(
        names: dict[str, str]) -> None:
    with tempfile.TemporaryDirectory() as d:
        case = write_case(Path(d), names)
        if _reserved("scenario", names["scenario"]) is not None:  # the scenario's own name
            r = invoke(["compare", str(case.scenario), "--out", str(Path(d) / "o")])
            assert (r.exit_code, r.stdout) == (2, "")
            assert r.stderr.startswith(f"Error: {case.scenario}:")
            names = dict(names, scenario=CANONICAL["scenario"])
            case = write_case(Path(d), names)
        r = invoke(["spec", str(case.spec)])
        if r.exit_code != 0:
            assert (r.exit_code, r.stdout) == (2, "")
            assert r.stderr.startswith(f"Error: {case.spec}:")
            assert not _acceptable(names), (names, r.stderr)
            event("refused at load")
            return
        event("accepted: every command run")
        got = run_all_isolated(Path(d), names)
    assert got == _base(), names


# --- YAML mutations -------------------------------------------------------------------
VALUES = st.one_of(st.none(), st.booleans(), st.integers(-3, 12), st.sampled_from(
    [0.5, 1e308, float("nan"), -0.0, 10**9]), ident, st.lists(ident, max_size=2),
    st.dictionaries(ident, st.integers(0, 3), max_size=2))


def _paths(doc: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _paths(v, (*prefix, i))
    return out


def _mutate(doc: Any, rnd: random.Random, value: Any) -> Any:
    """One random edit: replace a value (by `value`, or by a value of the same kind found
    elsewhere in `doc`), delete it, duplicate a list item or rename a key."""
    paths = _paths(doc)[1:]
    path = rnd.choice(paths)
    parent = doc
    for k in path[:-1]:
        parent = parent[k]
    last = path[-1]
    op = rnd.choice(["replace", "same_kind", "same_kind", "delete", "duplicate", "rename"])
    if op == "replace":
        parent[last] = value
    elif op == "same_kind":
        here = parent[last]
        pool = [_get(doc, q) for q in paths if type(_get(doc, q)) is type(here)]
        parent[last] = copy.deepcopy(rnd.choice(pool)) if pool else value  # never a cycle
    elif op == "delete":
        del parent[last]
    elif op == "duplicate" and isinstance(parent, list):
        parent.insert(last, parent[last])
    elif isinstance(parent, dict):
        parent[str(value)] = parent.pop(last)
    return doc


def _get(doc: Any, path: tuple[Any, ...]) -> Any:
    for k in path:
        doc = doc[k]
    return doc


def _mutant_commands(path: str) -> str:
    """Every command on the mutated spec at `path`; the outcome as an event label."""
    p = Path(path)
    out = str(p.parent / "o")
    r = invoke(["synth", path, "--out", out, "--timeout", "120"])
    if r.exit_code == 2 and r.stdout == "":
        assert r.stderr.startswith(f"Error: {p}"), r.stderr
        return "refused at load"
    for args in (["verify", path, "--out", out],
                 ["explain", path, "--out", out, "--timeout", "120"],
                 ["table", path], ["analyze", path, "--timeout", "120"],
                 ["spec", path, "--to", "json"], ["tree", path],
                 ["synth", path, "--engine", "tulip", "--out", out, "--timeout", "120"]):
        rr = CliRunner().invoke(main, args)
        assert rr.exception is None or isinstance(rr.exception, SystemExit), args
        check_output(args, rr.exit_code, rr.output)
        assert rr.exit_code in (0, 1, 2), (args, rr.output)
    return f"accepted: synth exit {r.exit_code}"


@pytest.mark.slow
@settings(max_examples=300, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32), st.lists(VALUES, min_size=1, max_size=3),
       st.sampled_from(["tiny", "stop_sign", "traffic_light"]))
def test_yaml_mutations_never_crash_any_command(seed: int, values: list[Any],
                                                base: str) -> None:
    rnd = random.Random(seed)
    if base == "tiny":
        doc: Any = spec_doc(CANONICAL)
    else:
        doc = yaml.safe_load(Path(f"specs/{base}.yaml").read_text())
    for v in values:
        doc = _mutate(doc, rnd, v)
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "m.yaml"
        p.write_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))
        r = invoke(["spec", str(p)])  # the loader in this process, the rest in a child
        if r.exit_code == 2 and r.stdout == "":
            assert r.stderr.startswith(f"Error: {p}"), r.stderr
            event("refused at load")
            return
        event(isolated(_mutant_commands, str(p)))
