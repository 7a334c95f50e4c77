"""Semantics of the translation, checked on concrete transitions of the game."""

from __future__ import annotations

import os
from itertools import pairwise
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import ROOT, SPECS, game_of, holds, step_values
from incsym.model import load_spec, load_spec_text
from incsym.translate import translate
from incsym.translate.tulip_out import to_text

STOP = (ROOT / "specs" / "stop_sign.yaml").read_text()
# stop_sign: sign = 0 none, 1 sign_present, 2 sign_red, 3 sign_hexagonal, 4 stop_sign
# sign_cell = 0 none, 1 c5, 2 c4, 3 c3, 4 c2, 5 c1, 6 c0
NONE, PRESENT, RED, HEX, STOP_SIGN = range(5)
C5, C4, C3, C2, C1, C0 = range(1, 7)


@pytest.fixture(scope="module")
def inc():  # type: ignore[no-untyped-def]
    return game_of(STOP)


@pytest.fixture(scope="module")
def base():  # type: ignore[no-untyped-def]
    return game_of(STOP, "baseline")


def env_ok(game, now, nxt) -> bool:  # type: ignore[no-untyped-def]
    return holds(game, "env_safety", step_values(game, now, nxt))


MOVING = {"move": True}
STOPPED = {"stop": True}


def obj(k: int, c: int, **acts: bool) -> dict[str, object]:
    return {"sign": k, "sign_cell": c, **acts}


def test_objects_appear_only_at_the_horizon_edge_when_moving(inc) -> None:  # type: ignore[no-untyped-def]
    assert env_ok(inc, obj(0, 0, move=True), obj(PRESENT, C5))
    assert not env_ok(inc, obj(0, 0, move=True), obj(PRESENT, C4))
    assert not env_ok(inc, obj(0, 0, move=True), obj(RED, C5)), "colour not resolvable at 5"
    assert not env_ok(inc, obj(0, 0, stop=True), obj(PRESENT, C5)), "stationary: nothing new"
    assert env_ok(inc, obj(0, 0, move=True), obj(0, 0))


def test_distance_shifts_by_one_cell_when_moving(inc) -> None:  # type: ignore[no-untyped-def]
    assert env_ok(inc, obj(PRESENT, C5, attention=True), obj(RED, C4))
    assert not env_ok(inc, obj(PRESENT, C5, attention=True), obj(RED, C3))
    assert not env_ok(inc, obj(PRESENT, C5, attention=True), obj(PRESENT, C5))


def test_no_change_when_stationary(inc) -> None:  # type: ignore[no-untyped-def]
    assert env_ok(inc, obj(HEX, C3, stop=True), obj(HEX, C3))
    assert not env_ok(inc, obj(HEX, C3, stop=True), obj(STOP_SIGN, C3))
    assert not env_ok(inc, obj(HEX, C3, stop=True), obj(HEX, C2))


def test_resolution_by_distance_is_exact_here(inc) -> None:  # type: ignore[no-untyped-def]
    # guaranteed = resolution by default: at c3 the shape is known, not less, not more
    assert env_ok(inc, obj(RED, C4, slow_down=True), obj(HEX, C3))
    assert not env_ok(inc, obj(RED, C4, slow_down=True), obj(RED, C3))
    assert not env_ok(inc, obj(RED, C4, slow_down=True), obj(STOP_SIGN, C3))


def test_persistence_never_coarsens(inc) -> None:  # type: ignore[no-untyped-def]
    assert not env_ok(inc, obj(STOP_SIGN, C2, prepare_to_stop=True), obj(HEX, C1))
    assert env_ok(inc, obj(STOP_SIGN, C2, prepare_to_stop=True), obj(STOP_SIGN, C1))


# Perception that may stay coarse (guaranteed: presence only) in a branching tree: the
# resolution alone admits every symbol at every distance, so only persistence can refuse
# forgetting (red -> sign) or changing one's mind (red -> blue) as the car moves on.
VAGUE = """
name: vague
trees:
  - name: sign
    root: sign_present
    levels: [presence, colour, exact]
    children:
      sign_present: [red, blue]
      red: [stop_sign, give_way]
      blue: [parking]
perception:
  horizon: 3
  resolution: {3: exact, 2: exact, 1: exact, 0: exact}
  guaranteed: {3: presence, 2: presence, 1: presence, 0: presence}
layout: {straight: 3}
actions: {names: [move, halt], exclusive: exactly_one, stationary: halt}
rules: {}
"""


def test_persistence_refuses_every_step_off_the_subtree_that_resolution_admits() -> None:
    game = game_of(VAGUE)
    tree = load_spec_text(VAGUE, "<vague>").trees[0]
    symbols, cells = game.gr1.variables["sign"].values, game.gr1.variables["sign_cell"].values
    nodes = [n for n in tree.nodes if n in symbols]
    assert len(nodes) == len(tree.nodes)

    def moves(n: str, c: str, m: str, d: str) -> bool:
        now = {"sign": symbols.index(n), "sign_cell": cells.index(c), "move": True}
        return env_ok(game, now, {"sign": symbols.index(m), "sign_cell": cells.index(d)})

    refused_by_persistence = 0
    for c, d in pairwise(cells[1:]):  # one cell closer when moving
        # from the root, persistence allows every symbol: what remains is the resolution
        admitted = {m for m in nodes if moves(tree.root, c, m, d)}
        assert admitted == set(nodes), (c, d, admitted)
        for n in nodes:
            for m in nodes:
                stays = n == m or n in tree.ancestors(m)
                assert moves(n, c, m, d) == stays, (n, c, m, d)
                refused_by_persistence += not stays
    assert refused_by_persistence > 0


def test_passing_the_target_removes_the_object(inc) -> None:  # type: ignore[no-untyped-def]
    assert env_ok(inc, obj(STOP_SIGN, C0, move=True), obj(0, 0))
    assert not env_ok(inc, obj(STOP_SIGN, C0, move=True), obj(STOP_SIGN, C0))
    assert env_ok(inc, obj(STOP_SIGN, C0, stop=True), obj(STOP_SIGN, C0))


def test_baseline_sees_only_the_leaf(base) -> None:  # type: ignore[no-untyped-def]
    assert not env_ok(base, obj(0, 0, move=True), obj(PRESENT, C5))
    assert not env_ok(base, obj(0, 0, move=True), obj(STOP_SIGN, C5)), "exact not at 5"
    assert env_ok(base, obj(0, 0, move=True), obj(STOP_SIGN, C2))
    assert env_ok(base, obj(0, 0, move=True), obj(0, 0))


def test_domain_bounds_exclude_unused_bit_patterns(inc) -> None:  # type: ignore[no-untyped-def]
    # sign is 0..4 (3 bits: 5..7 exist as patterns), sign_cell 0..6 (7 exists)
    assert not env_ok(inc, obj(0, 0, move=True), obj(7, 0))
    assert not env_ok(inc, obj(0, 0, move=True), obj(0, 7))
    init = {"sign": 5, "sign_cell": 0}
    vals = step_values(inc, init, {})
    assert not holds(inc, "env_init", vals)


def test_derived_symbol_means_node_or_descendant() -> None:
    gr1 = translate(load_spec_text(STOP, "<t>"))
    texts = {t.origin.name: t.text for t in gr1.formulas if t.origin.kind == "rule"}
    # sign_hexagonal covers indices 3..4 (hexagonal and stop_sign)
    assert "(X (sign >= 3)) & (X (sign <= 4))" in texts["prepare_for_hexagon"]
    # exactly(sign_red) is the single index 2
    assert "(X (sign = 2))" in texts["slow_down_for_red"]


def test_every_formula_has_an_origin_with_a_line() -> None:
    gr1 = translate(load_spec(ROOT / "specs" / "stop_sign.yaml"))
    for t in gr1.formulas:
        if t.origin.kind != "domain":
            assert t.origin.loc is not None and t.origin.loc.line > 0, t.origin


def test_settings_default_to_strict_mealy() -> None:
    gr1 = translate(load_spec(ROOT / "specs" / "stop_sign.yaml"))
    s = gr1.settings
    assert (s.moore, s.plus_one, s.qinit) == (False, False, "\\A \\E")


def test_settings_are_overridable_in_yaml() -> None:
    text = STOP + "synthesis: {moore: true, plus_one: true, qinit: '\\E \\A'}\n"
    s = translate(load_spec_text(text, "<t>")).settings
    assert (s.moore, s.plus_one, s.qinit) == (True, True, "\\E \\A")


def test_grspec_gets_all_three_settings_explicitly() -> None:
    from incsym.translate.tulip_out import to_grspec

    g = to_grspec(translate(load_spec(ROOT / "specs" / "stop_sign.yaml")))
    assert (g.moore, g.plus_one, g.qinit) == (False, False, "\\A \\E")
    assert "sign" in g.env_vars and "stop" in g.sys_vars


BRANCHING = STOP.replace("layout:\n  straight: 5\n", """layout:
  cells: [far, left, right, near, line]
  edges: [[far, left, 1], [far, right, 2], [left, near, 1], [right, near, 1], [near, line, 1]]
  target: line
""").replace("resolution: {5: presence, 4: colour, 3: shape, 2: exact}",
             "resolution: {4: presence, 3: colour, 2: shape, 1: exact}")


def test_branching_layout_uses_shortest_path_distances() -> None:
    sp = load_spec_text(BRANCHING, "<t>")
    assert sp.layout.distance == {"line": 0, "near": 1, "left": 2, "right": 2, "far": 3}
    game = game_of(BRANCHING)
    cells = game.gr1.variables["sign_cell"].values
    assert cells == ("none", "far", "left", "right", "near", "line")
    far, left, right = 1, 2, 3
    # from far the object may come to either branch when moving
    # far is 3 from the line: colour known there; both branches are 2 away: shape
    assert env_ok(game, obj(0, 0, move=True), obj(RED, far))
    assert env_ok(game, obj(RED, far, slow_down=True), obj(HEX, left))
    assert env_ok(game, obj(RED, far, slow_down=True), obj(HEX, right))
    assert not env_ok(game, obj(RED, far, slow_down=True), obj(RED, left))
    assert not env_ok(game, obj(RED, far, slow_down=True), obj(HEX, 4)), "near is not adjacent"


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", ["incremental", "baseline"])
def test_golden_spec_text(path: Path, variant: str) -> None:
    gr1 = translate(load_spec(path.relative_to(ROOT)), variant)  # type: ignore[arg-type]
    golden = ROOT / "tests" / "golden" / f"{path.stem}.{variant}.txt"
    text = to_text(gr1)
    if os.environ.get("INCSYM_UPDATE_GOLDEN") == "1":  # pragma: no cover - maintenance
        golden.write_text(text)
    assert golden.exists(), f"missing {golden}; run with INCSYM_UPDATE_GOLDEN=1 to create it"
    assert text == golden.read_text()


def test_two_objects_of_one_tree_are_tracked_independently() -> None:
    game = game_of((ROOT / "specs" / "traffic_signs.yaml").read_text())
    assert set(game.gr1.slots) == {"sign1", "sign2"}
    vals = game.gr1.variables
    unknown = vals["sign1"].values.index("unknown_sign")
    regulatory = vals["sign1"].values.index("regulatory_sign")
    blue_square = vals["sign1"].values.index("blue_square")
    c5, c4, c3 = (vals["sign1_cell"].values.index(c) for c in ("c5", "c4", "c3"))
    now = {"sign1": regulatory, "sign1_cell": c4, "sign2": 0, "sign2_cell": 0,
           "slow_down": True}
    # the first sign moves on and refines while a second one enters at the edge
    nxt = {"sign1": blue_square, "sign1_cell": c3, "sign2": unknown, "sign2_cell": c5}
    assert env_ok(game, now, nxt)
    # but the first may not stay behind while the car moves
    assert not env_ok(game, now, {**nxt, "sign1": regulatory, "sign1_cell": c4})


def test_bit_level_comparisons_match_omegas_parser() -> None:
    from omega.symbolic import temporal as trl

    from incsym.translate.formula import Cmp, Same, to_bdd

    aut = trl.Automaton()
    aut.declare_variables(x=(0, 6), y=(0, 13))
    for var, hi in (("x", 6), ("y", 13)):
        for op in ("=", "<=", ">="):
            for v in range(-1, hi + 3):
                for primed in (False, True):
                    name = f"{var}'" if primed else var
                    mine = to_bdd(Cmp(var, op, v, primed), aut)
                    assert mine == aut.add_expr(f"{name} {op} {v}"), (var, op, v, primed)
        assert to_bdd(Same(var), aut) == aut.add_expr(f"{var}' = {var}")


@st.composite
def _weighted_graphs(draw: Any) -> tuple[list[str], list[tuple[str, str, float]]]:
    n = draw(st.integers(1, 8))
    cells = [f"k{i}" for i in draw(st.permutations(range(n)))]
    weights = st.sampled_from([0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 1 / 3])
    pairs = draw(st.lists(st.tuples(st.sampled_from(cells), st.sampled_from(cells)),
                          max_size=20, unique=True))
    return cells, [(a, b, draw(weights)) for a, b in pairs if a != b]


@given(_weighted_graphs())
@settings(max_examples=300, deadline=None)
def test_cell_graph_distances_and_paths_are_networkxs(g: Any) -> None:
    """The layout's own Dijkstra gives networkx's distances to the last float bit (same
    relaxation order), and `to_networkx` is the graph networkx held before."""
    import networkx as nx

    from incsym.model.spec import CellGraph

    cells, edges = g
    cg = CellGraph(tuple(cells), tuple(edges))
    ref = nx.DiGraph()
    ref.add_nodes_from(cells)
    for a, b, w in edges:
        ref.add_edge(a, b, weight=w)
    target = cells[-1]
    want = nx.single_source_dijkstra_path_length(ref.reverse(copy=False), target,
                                                 weight="weight")
    got = cg.distances_to(target)
    assert got == want
    assert [repr(got[c]) for c in got] == [repr(want[c]) for c in got]
    back = cg.to_networkx()
    assert list(back.nodes) == list(ref.nodes) and list(back.edges(data=True)) == list(
        ref.edges(data=True))
    for c in cells:
        assert sorted(cg.succ[c]) == sorted(ref.successors(c))
        assert sorted(cg.pred[c]) == sorted(ref.predecessors(c))
