"""Engines behind one interface: the native fixpoints are omega's, BDD for BDD."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_properties import specs

from helpers import ROOT, SPECS, UNREALIZABLE
from incsym.cli import main
from incsym.model import load_spec, load_spec_text
from incsym.synth import fixpoints, omega_engine
from incsym.synth.engines import DEFAULT, ENGINES, engine
from incsym.synth.game import build_game
from incsym.translate import translate

VARIANTS = ["incremental", "baseline"]


def _same_game_both_ways(text_or_path: str | Path, variant: str) -> bool:
    sp = (load_spec(text_or_path) if isinstance(text_or_path, Path)
          else load_spec_text(text_or_path, "<generated>"))
    game = build_game(translate(sp, variant))  # type: ignore[arg-type]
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
