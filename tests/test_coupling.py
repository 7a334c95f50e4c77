"""`coupling:` in scenarios: nested (one draw per tree) versus independent draws per level."""

from __future__ import annotations

import random
from collections import Counter
from pathlib import Path

import pytest

from incsym.examples import root
from incsym.scenario import load_scenario
from incsym.sim.compare import controller_for
from incsym.sim.simulate import Simulator, draw_world, draw_worlds

INDEPENDENT = root() / "scenarios" / "yield_sign_independent.yaml"
NESTED = root() / "scenarios" / "yield_sign.yaml"


def _depths(path: Path, distance: float, n: int) -> Counter[int]:
    """How often the incremental car knows each depth of the sign at `distance` (-1: nothing)."""
    sc = load_scenario(path, n, 11)
    sim = Simulator(sc, controller_for(sc, "incremental"))
    tree = sc.spec.trees[0]
    out: Counter[int] = Counter()
    for w in draw_worlds(sc):
        node = sim._knowledge(w, tree.name, distance)
        out[-1 if node is None else tree.depth[node]] += 1
    return out


def test_independent_levels_each_fire_with_their_own_probability() -> None:
    n = 20_000
    at3 = _depths(INDEPENDENT, 3, n)
    # sign_present fires by 3 with 0.70, sign_type with 0.80 (its own draw); at 3 the spec
    # resolves no deeper than sign_type, so depth 1 is known when sign_type fired
    assert at3[1] / n == pytest.approx(0.80, abs=0.01)
    assert at3[0] / n == pytest.approx(0.70 * 0.20, abs=0.01)
    assert at3[-1] / n == pytest.approx(0.30 * 0.20, abs=0.01)


def test_nested_levels_are_a_prefix_with_the_listed_marginals() -> None:
    n = 20_000
    at3 = _depths(NESTED, 3, n)
    assert at3[1] / n == pytest.approx(0.55, abs=0.01)
    assert (at3[0] + at3[1]) / n == pytest.approx(0.85, abs=0.01)


def test_a_finer_level_may_be_known_at_first_detection_only_when_independent() -> None:
    for path, finer_first in ((NESTED, False), (INDEPENDENT, True)):
        sc = load_scenario(path, 200, 3)
        sim = Simulator(sc, controller_for(sc, "incremental"))
        firsts = Counter()
        for i, w in enumerate(draw_worlds(sc)):
            steps = sim.run(i, w, keep_steps=True).steps
            seen = next(st["perception"]["sign"] for st in steps
                        if st["perception"]["sign"] != "none")
            firsts[seen.split("@")[0]] += 1
        assert (set(firsts) != {"sign_present"}) is finer_first, firsts


def test_nested_scenarios_keep_their_draws() -> None:
    sc = load_scenario(NESTED)
    rng = random.Random(sc.seed)
    again = [draw_world(sc, rng) for _ in range(sc.trials)]
    assert again == draw_worlds(sc)
    assert all(w.levels == {} for w in again)


def test_the_simulators_memo_keeps_independent_levels_apart() -> None:
    sc = load_scenario(INDEPENDENT, 400, 9)
    ctrl = controller_for(sc, "incremental")
    fast, slow = Simulator(sc, ctrl), Simulator(sc, ctrl, memo=False)
    for i, w in enumerate(draw_worlds(sc)):
        a, b = fast.run(i, w), slow.run(i, w)
        assert (a.first_cell, a.s, a.chosen) == (b.first_cell, b.s, b.chosen), i
