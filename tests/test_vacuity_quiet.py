"""The arena check's quiet-strategy certificate changes no finding and no fact.

`vacuity._quiet_env_wins` may only ever say "the environment wins everywhere"
when the full Büchi fixpoint says so too; when it cannot tell, `check_game`
computes the fixpoint. Both are compared here on random slugs games (any
relations over a few bits: dead ends, blockable and unblockable liveness),
on generated and shipped specs and on the benchmark family.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from test_properties import specs
from test_synth import BLOCKING, DEAD_END

from helpers import SPECS
from incsym.bench.family import family_spec
from incsym.interchange.foreign import build
from incsym.interchange.slugsin import parse_slugsin
from incsym.model import load_spec, load_spec_text
from incsym.synth import vacuity
from incsym.synth.game import Game, build_game
from incsym.translate import translate

INPUTS, OUTPUTS = ["a", "b"], ["c", "d"]


def _prefix(atoms: list[str]) -> st.SearchStrategy[str]:
    """A slugs prefix formula over `atoms`."""
    leaf = st.sampled_from([*atoms, "1", "0"])
    return st.recursive(
        leaf, lambda sub: st.one_of(
            sub.map(lambda f: f"! {f}"),
            st.tuples(st.sampled_from(["&", "|", "^"]), sub, sub).map(" ".join)),
        max_leaves=6)


@st.composite
def slugs_games(draw: Any) -> str:
    """slugsin text of a random game over two inputs and two outputs."""
    now = [*INPUTS, *OUTPUTS]
    env_next = [f"{v}'" for v in INPUTS]
    sys_next = [f"{v}'" for v in OUTPUTS]

    def part(name: str, atoms: list[str], lo: int, hi: int) -> list[str]:
        fs = draw(st.lists(_prefix(atoms), min_size=lo, max_size=hi))
        return [f"[{name}]", *fs] if fs else []

    lines = ["[INPUT]", *INPUTS, "[OUTPUT]", *OUTPUTS,
             *part("ENV_INIT", INPUTS, 0, 1), *part("SYS_INIT", now, 0, 1),
             *part("ENV_TRANS", [*now, *env_next], 0, 2),
             *part("SYS_TRANS", [*now, *env_next, *sys_next], 0, 2),
             *part("ENV_LIVENESS", now, 1, 2), *part("SYS_LIVENESS", now, 0, 1)]
    return "\n".join(lines) + "\n"


def _slugs(text: str) -> Game:
    return build_game(build(parse_slugsin(text, "g.slugsin")))


def _without_certificate(game: Game, monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    game.facts.clear()
    with monkeypatch.context() as m:
        m.setattr(vacuity, "_quiet_env_wins", lambda *a: False)
        return vacuity.check_game(game)


def _same_both_ways(game: Game, monkeypatch: pytest.MonkeyPatch) -> bool | None:
    """check_game with and without the certificate: equal findings and facts.

    Returns what the certificate said (None when it was not tried).
    """
    sp = game.space
    said: list[bool] = []
    real = vacuity._quiet_env_wins

    def spy(*a: Any) -> bool:
        said.append(real(*a))
        return said[-1]

    game.facts.clear()
    with monkeypatch.context() as m:
        m.setattr(vacuity, "_quiet_env_wins", spy)
        fast = vacuity.check_game(game)
    fast_facts = dict(game.facts)
    slow = _without_certificate(game, monkeypatch)
    assert fast == slow
    assert fast_facts.keys() == game.facts.keys()
    if "arena_win" in fast_facts:
        (r1, w1), (r2, w2) = fast_facts["arena_win"], game.facts["arena_win"]
        assert r1 == r2 and w1 == w2
        if said and said[0]:
            # the certificate's claim, against the unrestricted fixpoint too
            env, sys = list(game.gr1.env_vars), list(game.gr1.sys_vars)
            full = vacuity._EPre(game, game.aut.action["sys"], env + sys,
                                 [f"{v}'" for v in sys])
            goals = [u for _, u in game.of_part("env_prog")]
            assert r1 & ~vacuity._env_buchi(game, goals, full) == sp.false
    return said[0] if said else None


def _quiet_is_a_strategy(game: Game) -> None:
    """The quiet relation: inside env_action, a move wherever it has one, one only."""
    sp = game.space
    env_act = game.aut.action["env"]
    q = vacuity.quiet_strategy(game)
    env_p = [f"{v}'" for v in game.gr1.env_vars]
    assert q & ~env_act == sp.false
    assert sp.exist(env_p, q) == sp.exist(env_p, env_act)
    if sp.support(env_act) & set(sp.bits(f"{v}'" for v in game.gr1.sys_vars)):
        return  # the certificate is not tried then
    bits = sp.bits(env_p)
    for b in bits:
        lit = sp.lit(b)
        assert sp.exist(env_p, q & lit) & sp.exist(env_p, q & ~lit) == sp.false


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(slugs_games())
def test_random_games_get_the_same_findings(text: str) -> None:
    game = _slugs(text)
    with pytest.MonkeyPatch.context() as mp:
        said = _same_both_ways(game, mp)
    event(f"certificate={said}")
    _quiet_is_a_strategy(game)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(), st.sampled_from(["incremental", "baseline"]))
def test_generated_specs_get_the_same_findings(text: str, variant: str) -> None:
    game = build_game(translate(load_spec_text(text, "<t>"), variant))  # type: ignore[arg-type]
    with pytest.MonkeyPatch.context() as mp:
        event(f"certificate={_same_both_ways(game, mp)}")
    _quiet_is_a_strategy(game)


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", ["incremental", "baseline"])
def test_the_shipped_specs(path: Path, variant: str, monkeypatch: pytest.MonkeyPatch) -> None:
    _same_both_ways(build_game(translate(load_spec(path), variant)), monkeypatch)  # type: ignore[arg-type]


@pytest.mark.parametrize("case", [(8, 3, 2, 2), (16, 2, 2, 3), (4, 1, 2, 4)],
                         ids=lambda c: "P({},{},{},{})".format(*c))
def test_the_family_is_certified(case: tuple[int, int, int, int],
                                 monkeypatch: pytest.MonkeyPatch) -> None:
    """The certificate decides the benchmark family (no fixpoint needed), rightly."""
    game = build_game(translate(load_spec_text(family_spec(*case), "<family>")))
    assert _same_both_ways(game, monkeypatch) is True


def test_known_vacuous_specs(monkeypatch: pytest.MonkeyPatch) -> None:
    # blocking: the system can halt for ever; the certificate cannot tell, the fixpoint finds it
    blocking = build_game(translate(load_spec_text(BLOCKING, "<t>")))
    assert _same_both_ways(blocking, monkeypatch) is False
    assert [f.kind for f in vacuity.check_game(blocking)] == ["env_liveness_blockable"]
    # a dead end: the certificate is not tried
    assert _same_both_ways(build_game(translate(load_spec_text(DEAD_END, "<t>"))),
                           monkeypatch) is None


def test_an_undecided_certificate_leaves_the_exact_answer(monkeypatch: pytest.MonkeyPatch) -> None:
    """The quiet environment never shows `a`, yet the environment can: no finding."""
    game = _slugs("[INPUT]\na\n[OUTPUT]\nc\n[ENV_LIVENESS]\na\n[SYS_LIVENESS]\nc\n")
    assert _same_both_ways(game, monkeypatch) is False
    assert vacuity.check_game(game) == []


def test_a_relation_reading_the_systems_next_move_is_not_certified(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """An environment relation over the system's next values: the fixpoint decides."""
    game = _slugs("[INPUT]\na\n[OUTPUT]\nc\n[ENV_LIVENESS]\n! a\n")
    sp = game.space
    (a,), (c,) = game.gr1.env_vars, game.gr1.sys_vars
    # the environment may show `a` only after a `c` step (not expressible in slugsin)
    game.aut.action["env"] &= ~sp.lit(sp.bits([f"{a}'"])[0]) | sp.lit(sp.bits([f"{c}'"])[0])
    assert vacuity._quiet_env_wins(game, sp.true, [sp.true]) is False
    _same_both_ways(game, monkeypatch)
