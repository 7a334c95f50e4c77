"""The vacuity checks' shortcuts change no finding: restricted fixpoints, reused arena."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_properties import specs
from test_synth import BLOCKING, DEAD_END

from helpers import SPECS
from incsym.model import load_spec, load_spec_text
from incsym.synth import vacuity
from incsym.synth.controller import synthesize
from incsym.synth.game import GOAL
from incsym.translate import translate


def _findings_both_ways(text: str, variant: str) -> None:
    res = synthesize(translate(load_spec_text(text, "<t>"), variant))  # type: ignore[arg-type]
    game = res.game
    arena = vacuity.check_game(game)
    # the arena's Büchi fixpoint restricted to its reachable states, against the full one
    if "arena_win" in game.facts:
        reach, win = game.facts["arena_win"]
        env, sys = list(game.gr1.env_vars), list(game.gr1.sys_vars)
        full = vacuity._EPre(game, game.aut.action["sys"], env + sys,
                             [f"{v}'" for v in sys])
        goals = [u for _, u in game.of_part("env_prog")]
        assert reach & ~win == reach & ~vacuity._env_buchi(game, goals, full)
    if res.controller is None:
        return
    ctrl = res.controller
    shortcut = vacuity.check_controller(game, ctrl.impl, ctrl.init)
    game.facts.clear()
    plain = vacuity.check_controller(game, ctrl.impl, ctrl.init)
    assert shortcut == plain
    assert arena == vacuity.check_game(game)


@pytest.mark.parametrize("text", [BLOCKING, DEAD_END], ids=["blocking", "dead_end"])
def test_the_known_vacuous_specs(text: str) -> None:
    _findings_both_ways(text, "incremental")


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_the_shipped_specs(path: Path) -> None:
    _findings_both_ways(path.read_text(), "incremental")
    _findings_both_ways(path.read_text(), "baseline")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(), st.sampled_from(["incremental", "baseline"]))
def test_generated_specs(text: str, variant: str) -> None:
    _findings_both_ways(text, variant)


def test_a_controller_outside_the_safe_choices_gets_the_full_check() -> None:
    """A mutated controller that breaks sys_safety is not covered by the arena."""
    res = synthesize(translate(load_spec("specs/stop_sign.yaml")))
    assert res.controller is not None
    game, ctrl = res.game, res.controller
    vacuity.check_game(game)
    sp = game.space
    # allow every next action: the relation no longer implies sys_safety
    loose = sp.exist([f"{a}'" for a in game.gr1.sys_vars], ctrl.impl)
    reach = vacuity.reachable(game, ctrl.init & game.aut.init["env"],
                              game.aut.action["env"] & loose,
                              [*game.gr1.env_vars, *game.gr1.sys_vars, GOAL])
    assert not vacuity._arena_covers(game, reach, loose)
    with_facts = vacuity.check_controller(game, loose, ctrl.init)
    game.facts.clear()
    assert with_facts == vacuity.check_controller(game, loose, ctrl.init)
