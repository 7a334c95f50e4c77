"""Engines behind one interface: the native fixpoints are omega's, BDD for BDD."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_properties import specs

from helpers import ROOT, SPECS, UNREALIZABLE
from incsym.cli import main
from incsym.model import load_spec, load_spec_text
from incsym.synth import fixpoints, omega_engine
from incsym.synth.engines import DEFAULT, ENGINES, engine
from incsym.synth.game import Game, build_game
from incsym.translate import translate

VARIANTS = ["incremental", "baseline"]
SETTINGS = [{"moore": m, "plus_one": p, "qinit": q} for m in (False, True)
            for p in (False, True) for q in ("\\A \\E", "\\E \\A")]
"""Every combination the loader accepts (it refuses qinit '\\A \\A' and '\\E \\E')."""


def with_settings(text: str, synthesis: dict[str, object]) -> str:
    doc = yaml.safe_load(text)
    doc["synthesis"] = synthesis
    return yaml.safe_dump(doc, sort_keys=False)


@st.composite
def games(draw: st.DrawFn) -> str:
    """A generated spec under any of the game settings, Moore games half of the time."""
    return with_settings(draw(specs()), draw(st.sampled_from(SETTINGS)))


def _same_game_both_ways(text_or_path: str | Path, variant: str) -> bool:
    sp = (load_spec(text_or_path) if isinstance(text_or_path, Path)
          else load_spec_text(text_or_path, "<generated>"))
    game = build_game(translate(sp, variant))  # type: ignore[arg-type]
    return _solved_alike(game)


def _solved_alike(game: Game) -> bool:
    mine = fixpoints.solve(game)
    ref = omega_engine.solve(game)
    assert mine.realizable == ref.realizable
    assert mine.win == ref.win
    if mine.realizable:
        impl, init = fixpoints.strategy(game, mine)
        ref_impl, ref_init = omega_engine.strategy(game, ref)
        assert impl == ref_impl and init == ref_init
    return mine.realizable


@pytest.mark.parametrize("path", [*SPECS, *UNREALIZABLE], ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", VARIANTS)
def test_native_winning_set_and_strategy_are_omegas(path: Path, variant: str) -> None:
    realizable = _same_game_both_ways(path, variant)
    assert realizable == ("unrealizable" not in path.parts)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(), st.sampled_from(VARIANTS))
def test_native_and_omega_agree_on_generated_specs(text: str, variant: str) -> None:
    _same_game_both_ways(text, variant)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(games(), st.sampled_from(VARIANTS))
def test_native_and_omega_agree_on_generated_games_of_every_setting(text: str,
                                                                    variant: str) -> None:
    _same_game_both_ways(text, variant)


# a Moore controller commits to its action before it sees the perception: reacting to
# X(near) with X(brake) is possible only for a Mealy one (it sees X(near) first)
REACTIVE = """
name: reactive
trees: [{name: obj, root: near}]
perception: {horizon: 1, resolution: {1: 0}}
layout: {straight: 1}
actions: {names: [go, brake], exclusive: exactly_one, stationary: "false"}
rules:
  sys_safety:
    - {name: brake_when_near, formula: "X(near@1) -> X(brake)"}
    - {name: go_when_clear, formula: "X(!near) -> X(go)"}
  sys_prog:
    - {name: go_often, formula: go}
  env_prog:
    - {name: clear_often, formula: "!near"}
"""


@pytest.mark.parametrize("plus_one", [False, True])
def test_a_moore_game_is_solved_as_omega_solves_it(plus_one: bool) -> None:
    """The same spec as a Mealy and as a Moore game: native and omega agree on both,
    and the two games differ (so an engine that solved a Moore game as Mealy fails)."""
    realizable = {}
    for moore in (False, True):
        text = with_settings(REACTIVE, {"moore": moore, "plus_one": plus_one})
        realizable[moore] = _solved_alike(build_game(translate(load_spec_text(text, "<r>"))))
    assert realizable == {False: True, True: False}


def test_registry_feeds_engine_option() -> None:
    assert DEFAULT == "native" and list(ENGINES) == ["native", "omega", "tulip"]
    assert ENGINES["native"].controllers and ENGINES["omega"].controllers
    assert not ENGINES["tulip"].controllers
    r = CliRunner().invoke(main, ["synth", "--help"])
    for name in ENGINES:
        assert name in r.stdout
    r = CliRunner().invoke(main, ["synth", "specs/stop_sign.yaml", "--engine", "z3"])
    assert r.exit_code == 2 and "'native', 'omega', 'tulip'" in r.stderr


def test_every_engine_decides_the_shipped_specs_alike() -> None:
    for path in [*SPECS, *UNREALIZABLE]:
        gr1 = translate(load_spec(path))
        answers = {name: engine(name).realizable(gr1) for name in ENGINES}
        assert len(set(answers.values())) == 1, (path, answers)


def test_realizability_only_engine_refuses_to_solve() -> None:
    from incsym.errors import IncsymError

    game = build_game(translate(load_spec(ROOT / "specs/stop_sign.yaml")))
    with pytest.raises(IncsymError, match="realizability only"):
        ENGINES["tulip"].solve(game)


@pytest.mark.parametrize("name", ["native", "omega"])
def test_cli_synth_with_each_controller_engine(name: str, tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", "specs/stop_sign.yaml", "--engine", name,
                                  "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert f"engine      {name}" in r.stdout and "verified    yes" in r.stdout
    assert "strategy    204 BDD nodes" in r.stdout  # the same relation on both engines


def test_verify_shares_no_fixpoint_code_with_the_solvers() -> None:
    """verify may use the encoding (incsym.symbolic), never a solver's fixpoints."""
    tree = ast.parse((ROOT / "incsym/verify/check.py").read_text())
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    imported |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert not {m for m in imported if m and ("fixpoint" in m or m.startswith("omega")
                                             or m.endswith("vacuity"))}
