"""The symbolic core: encoding, picks in omega's order, compiled evaluation."""

from __future__ import annotations

import itertools
import random
from typing import Any

import pytest

from helpers import ROOT, SPECS
from incsym.model import load_spec
from incsym.symbolic.compiled import Compiled
from incsym.symbolic.core import Space
from incsym.synth.game import build_game
from incsym.translate import translate

DECL = [("k", "int", 0, 5, True), ("c", "int", 0, 3, True), ("a", "bool", 0, 1, False),
        ("b", "bool", 0, 1, False), ("_goal", "int", 0, 2, False)]


def _omega_twin() -> Any:
    """The same variables declared by omega alone (never reordered)."""
    from omega.symbolic import temporal as trl

    aut = trl.Automaton()
    aut.declare_variables(**{n: "bool" if k == "bool" else (lo, hi)
                             for n, k, lo, hi, _ in DECL})
    return aut


def _random_bdd(sp: Space, rng: random.Random, names: list[str]) -> Any:
    """A random union of a few random cubes over `names` (and primes)."""
    u = sp.false
    for _ in range(rng.randint(1, 5)):
        vals: dict[str, Any] = {}
        for n in names:
            if rng.random() < 0.6:
                v = sp.var(n)
                vals[n] = rng.random() < 0.5 if v.kind == "bool" else rng.randint(0, v.hi)
        u |= sp.cube(vals)
    return u


def test_level_order_interleaves_next_values_and_puts_env_msb_first() -> None:
    sp = Space.declare(DECL, ["c", "k", "a", "b", "_goal"])
    levels = [sp.bdd.var_at_level(i) for i in range(len(sp.bdd.vars))]
    assert levels[:4] == ["c_1", "c_1'", "c_0", "c_0'"]
    assert levels[-4:] == ["_goal_0", "_goal_0'", "_goal_1", "_goal_1'"]
    assert sp.bdd.configure()["reordering"] is False
    # the canonical order is omega's own declaration order
    aut = _omega_twin()
    assert sp.canonical == [aut.bdd.var_at_level(i) for i in range(len(aut.bdd.vars))]


def test_a_tuple_of_integers_is_interleaved_by_significance() -> None:
    sp = Space.declare(DECL, [("k", "c"), "a", "b", "_goal"])
    levels = [sp.bdd.var_at_level(i) for i in range(len(sp.bdd.vars))]
    assert levels[:10] == ["k_0", "k_0'", "c_0", "c_0'", "k_1", "k_1'", "c_1", "c_1'",
                           "k_2", "k_2'"]
    aut = _omega_twin()  # picks keep omega's declaration order
    assert sp.canonical == [aut.bdd.var_at_level(i) for i in range(len(aut.bdd.vars))]
    with pytest.raises(ValueError, match="only integers are interleaved"):
        Space.declare(DECL, [("k", "a"), "c", "b", "_goal"])


@pytest.mark.parametrize("seed", range(12))
def test_pick_and_pick_iter_agree_with_omega_on_an_unreordered_manager(seed: int) -> None:
    """Whatever the level order, picks are omega's (canonical) picks."""
    rng = random.Random(seed)
    sp = Space.declare(DECL, ["c", "k", "_goal", "a", "b"])
    aut = _omega_twin()
    names = ["k", "c", "a", "b", "_goal", "k'", "a'"]
    u = _random_bdd(sp, rng, names)
    # the same function in omega's manager, through assignments
    twin = aut.false
    care = ["k", "c", "a", "b", "_goal", "k'", "a'"]
    for d in sp.pick_iter(u, care):
        twin |= aut.add_expr(" /\\ ".join(
            (k if v else f"~ {k}") if isinstance(v, bool) else f"({k} = {v})"
            for k, v in d.items()))
    for subset in (care, ["k", "a"], ["c", "_goal"]):
        mine = sp.pick(u, subset)
        theirs = aut.pick(twin, care_vars=subset)
        assert mine is not None and theirs is not None
        assert {k: mine[k] for k in subset} == {k: theirs[k] for k in subset}
    assert sorted(map(sorted, (d.items() for d in sp.pick_iter(u, care)))) == \
        sorted(map(sorted, (d.items() for d in aut.pick_iter(twin, care_vars=care))))
    assert sp.count(u, care) == len(list(sp.pick_iter(u, care)))


def test_pick_iter_lists_in_canonical_order() -> None:
    sp = Space.declare(DECL)
    u = sp.cmp("k", "<=", 2) & sp.cmp("c", "=", 1)
    got = [d["k"] for d in sp.pick_iter(u, ["k"])]
    # k's bits least significant first: 0 (000), 2 (010), 1 (100)
    assert got == [0, 2, 1]


def test_prime_unprime_image_and_preimage() -> None:
    sp = Space.declare(DECL)
    s = sp.cmp("k", "=", 2)
    trans = sp.cmp("k", "<=", 4) & (sp.cmp("k", "=", 2) | sp.cmp("k", "=", 3)) & \
        sp.cmp("k", "=", 3, True) & sp.same("c")
    assert sp.unprime(sp.prime(s, ["k"]), ["k"]) == s
    post = sp.image(s, trans, ["k", "c"])
    assert post == sp.cmp("k", "=", 3)
    pre = sp.preimage(sp.cmp("k", "=", 3), trans, ["k", "c"])
    assert pre == sp.cmp("k", "=", 2) | sp.cmp("k", "=", 3)


def test_compiled_evaluation_equals_the_bdd_everywhere() -> None:
    rng = random.Random(7)
    sp = Space.declare(DECL, ["c", "k", "a", "b", "_goal"])
    slots = ["k", "c", "a", "b", "k'", "a'"]
    # unions of cubes (CUDD stores them with a negated root), their complements (a plain
    # root), mixtures, and the constants
    cases = [_random_bdd(sp, rng, slots) for _ in range(8)]
    cases += [~u for u in cases[:4]] + [cases[0] & ~cases[1], ~cases[2] | cases[3]]
    cases += [sp.true, sp.false]
    assert {u.negated for u in cases} == {True, False}
    for u in cases:
        comp = Compiled(sp, u, slots)
        doms = [range(sp.var(n).hi + 1) if sp.var(n).kind == "int" else (0, 1)
                for n in slots]
        for vals in itertools.product(*doms):
            assert comp(list(vals)) == sp.holds(
                u, {n: (bool(v) if sp.var(n).kind == "bool" else v)
                    for n, v in zip(slots, vals, strict=True)})


def test_compiled_pick_is_the_least_choice_of_the_free_slots() -> None:
    rng = random.Random(3)
    sp = Space.declare(DECL, ["c", "k", "a", "b", "_goal"])
    slots = ["k", "c", "a", "b", "a'", "b'", "_goal'"]
    free = ["a'", "b'", "_goal'"]
    cases = [_random_bdd(sp, rng, slots) for _ in range(16)]
    cases += [~u for u in cases[:6]] + [sp.true, sp.false]
    for u in cases:
        comp = Compiled(sp, u, slots, free)
        for k, c in itertools.product(range(6), range(4)):
            known = {"k": k, "c": c, "a": rng.random() < 0.5, "b": False}
            vals = [int(known[n]) if n in known else 0 for n in slots]
            expect = sp.pick(sp.let(known, u), free)
            if expect is None:
                assert not comp.pick(vals)
                continue
            assert comp.pick(vals)
            got = dict(zip(slots, vals, strict=True))
            assert {n: got[n] for n in free} == {n: int(expect[n]) for n in free}


def test_compiled_refuses_free_bits_out_of_canonical_order() -> None:
    sp = Space.declare(DECL, ["c", "k", "a", "b", "_goal"])
    u = sp.cmp("k", ">=", 1, True)
    with pytest.raises(ValueError, match="canonical order"):
        Compiled(sp, u, ["k'"], ["k'"])  # k is most significant bit first


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_games_use_every_declared_bit_once(path: Any) -> None:
    game = build_game(translate(load_spec(path)))
    sp = game.space
    assert len(sp.canonical) == len(sp.bdd.vars) == len(set(sp.canonical))
    assert sp.canonical == [b for v in sp.vars.values() for b in (*v.bits, *v.pbits)]


def test_to_bdd_on_a_plain_omega_automaton_still_works() -> None:
    from incsym.translate.formula import Cmp, to_bdd

    aut = _omega_twin()
    assert to_bdd(Cmp("k", "<=", 3), aut) == aut.add_expr("k <= 3")
    assert ROOT.exists()


def test_the_automaton_has_omegas_table_and_delegates_the_rest() -> None:
    from omega.symbolic import temporal as trl

    from incsym.symbolic.automaton import Automaton

    sp = Space.declare(DECL)
    aut = sp.aut
    assert isinstance(aut, Automaton)
    ref = trl.Automaton()
    ref.declare_variables(**{n: "bool" if k == "bool" else (lo, hi) for n, k, lo, hi, _ in DECL})
    assert aut.vars == ref.vars
    # omega's own methods work on the same table and manager
    assert aut.add_expr("k <= 3 /\\ a") == sp.cmp("k", "<=", 3) & sp.boolean("a")
    assert aut.let({"k": 2}, sp.cmp("k", "=", 2)) == sp.true
    aut.declare_variables(k=(0, 5))  # the same again: nothing happens
    with pytest.raises(ValueError, match="redeclare"):
        aut.declare_variables(k=(0, 6))


def test_synthesis_and_saving_do_not_import_omega(tmp_path: Any) -> None:
    import subprocess
    import sys

    code = ("import sys; from pathlib import Path; from incsym.assess import assess as run_synth; "
            f"r = run_synth('specs/stop_sign.yaml', out_dir=Path({str(tmp_path)!r})); "
            "assert r.verified and r.saved; "
            "print(sorted(m for m in sys.modules if m.startswith('omega')))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=ROOT, check=True)
    assert p.stdout.strip() == "[]"


def test_synthesis_runs_no_networkx_code_and_dd_still_finds_networkx(tmp_path: Any) -> None:
    """`incsym.lazyimport.import_cudd`: a synthesis (realizable, and unrealizable with its
    certificate) leaves networkx's code unrun; dd's own networkx helper works afterwards,
    and so does the simulator, which needs networkx."""
    import subprocess
    import sys

    code = (
        "import sys; from pathlib import Path; from incsym.assess import assess as run_synth; "
        f"r = run_synth('specs/stop_sign.yaml', out_dir=Path({str(tmp_path)!r}) / 'a'); "
        "assert r.verified and r.saved; "
        "u = run_synth('specs/unrealizable/stop_sign_contradiction.yaml', "
        f"out_dir=Path({str(tmp_path)!r}) / 'b'); assert not u.realizable; "
        "print(sorted(m for m in sys.modules if m.startswith('networkx.'))); "
        "import dd.bdd; b = dd.bdd.BDD(); b.declare('x', 'y'); "
        "g = dd.bdd.to_nx(b, {b.add_expr('x /\\\\ y')}); "
        "print(type(g).__name__, g.number_of_nodes()); "
        "from incsym.model import load_spec; from incsym.translate import translate; "
        "from incsym.sim.simulate import approach_path; "
        "print(approach_path(translate(load_spec('specs/yield_sign.yaml'), 'incremental')))"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=ROOT, check=True)
    lines = p.stdout.splitlines()
    assert lines[0] == "[]"
    assert lines[1] == "MultiDiGraph 3"
    assert lines[2] == "['c4', 'c3', 'c2', 'c1', 'c0']"


def test_import_cudd_leaves_other_threads_free_to_use_networkx() -> None:
    """While dd.cudd is imported, another thread's `import networkx` works (networkx is
    refused to dd's import only, never put in sys.modules as None), and after it, threads
    that reach networkx through dd for the first time at once all succeed."""
    import subprocess
    import sys

    code = """
import threading
errors = []
go = threading.Event()
def importer():
    go.wait()
    try:
        import networkx
        networkx.DiGraph()
    except Exception as exc:
        errors.append(repr(exc))
t = threading.Thread(target=importer)
t.start()
from incsym.lazyimport import import_cudd
go.set()
import_cudd()
t.join()
import dd.bdd
def to_nx():
    try:
        b = dd.bdd.BDD(); b.declare('x'); dd.bdd.to_nx(b, {b.var('x')})
    except Exception as exc:
        errors.append(repr(exc))
ts = [threading.Thread(target=to_nx) for _ in range(4)]
for x in ts: x.start()
for x in ts: x.join()
import sys
print(errors, type(sys.modules['networkx']).__name__)
"""
    for _ in range(3):
        p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           cwd=ROOT, check=True)
        assert p.stdout.strip() == "[] module"
