"""Unrealizability explained: minimal cores with YAML lines, counter-plays that defeat."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from helpers import UNREALIZABLE
from incsym.cli import main
from incsym.explain.core import (
    _realizable_with,
    explain,
    guarantees,
    minimal_core,
    trace_yaml,
    weakened,
)
from incsym.model import load_spec
from incsym.play.trace import load_trace, run_trace
from incsym.synth.controller import Controller, synthesize
from incsym.synth.omega_engine import build_game, is_realizable
from incsym.translate import translate

SHORT = "specs/unrealizable/stop_sign_short_horizon.yaml"
CONTRA = "specs/unrealizable/stop_sign_contradiction.yaml"

EXPECTED = {
    (SHORT, "incremental"): ["22: actions.exclusive", "35: sys_safety.attention_on_presence",
                             "37: sys_safety.stop_at_the_line",
                             "41: sys_safety.no_abrupt_stop",
                             "44: sys_prog.move_infinitely_often"],
    (SHORT, "baseline"): ["22: actions.exclusive", "37: sys_safety.stop_at_the_line",
                          "41: sys_safety.no_abrupt_stop", "44: sys_prog.move_infinitely_often"],
    (CONTRA, "incremental"): ["21: actions.exclusive", "34: sys_safety.prepare_for_hexagon",
                              "36: sys_safety.stop_at_the_line",
                              "42: sys_safety.never_brake_at_the_line",
                              "45: sys_prog.move_infinitely_often"],
}
EXPECTED[(CONTRA, "baseline")] = EXPECTED[(CONTRA, "incremental")]


@pytest.mark.parametrize(("path", "variant"), sorted(EXPECTED))
def test_expected_minimal_cores_with_yaml_lines(path: str, variant: str) -> None:
    gr1 = translate(load_spec(path), variant)  # type: ignore[arg-type]
    core, calls = minimal_core(gr1)
    assert [f"{g.loc.line}: {g.label}" for g in core if g.loc] == EXPECTED[(path, variant)]
    assert calls == len(guarantees(gr1))


@pytest.mark.parametrize("path", UNREALIZABLE, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", ["incremental", "baseline"])
def test_cores_are_unrealizable_and_minimal(path: Path, variant: str) -> None:
    gr1 = translate(load_spec(path), variant)  # type: ignore[arg-type]
    core, _ = minimal_core(gr1)
    game = build_game(gr1)
    keep = {g.key for g in core}
    assert not _realizable_with(game, keep)
    for g in core:
        assert _realizable_with(game, keep - {g.key}), f"{g.label} is not necessary"
    # the whole spec without some core member is realizable (there the counter-play
    # has a controller to defeat); other cores may keep the rest unrealizable
    assert any(is_realizable(weakened(gr1, g.key)) for g in core)


@pytest.mark.parametrize("path", UNREALIZABLE, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", ["incremental", "baseline"])
def test_counter_play_defeats_the_weakened_controller(path: Path, variant: str,
                                                      tmp_path: Path) -> None:
    gr1 = translate(load_spec(path), variant)  # type: ignore[arg-type]
    ex = explain(gr1)
    cp = ex.counter_play
    assert cp is not None, ex.note
    assert cp.loop_start is None and cp.violated
    # replay the written trace against a freshly synthesized weakened controller
    trace = tmp_path / "cp.yaml"
    trace.write_text(trace_yaml(gr1, cp))
    weak = weakened(gr1, cp.weakened_by.key)
    fresh = synthesize(weak).controller
    assert fresh is not None
    fresh.save(tmp_path / "weak.json")  # the saved strategy of the weakened spec
    ctrl = Controller.load(tmp_path / "weak.json", weak)
    steps = run_trace(ctrl, load_trace(trace, gr1))
    assert [s.state for s in steps] == cp.steps
    game = build_game(gr1)
    aut = game.aut
    last, before = steps[-1].state, steps[-2].state if len(steps) > 1 else None
    names = [*gr1.env_vars, *gr1.sys_vars]
    vals = {k: last[k] for k in names}
    part = "sys_init" if before is None else "sys_safety"
    if before is not None:
        vals = {k: before[k] for k in names} | {f"{k}'": last[k] for k in names}
    broken = [str(t.origin) for t, u in game.of_part(part) if aut.let(vals, u) == aut.false]
    assert broken == cp.violated


def test_cli_explain_prints_core_and_writes_the_trace(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["explain", CONTRA, "--out", str(tmp_path)])
    assert r.exit_code == 1
    assert "minimal unrealizable core (5 of 9 guarantees" in r.stdout
    assert f"{CONTRA}:42: sys_safety.never_brake_at_the_line" in r.stdout
    assert "counter-play: the environment's certified counter-strategy, answering the " \
        in r.stdout
    out = tmp_path / "stop_sign_contradiction.incremental.counterplay.yaml"
    assert out.exists()
    r2 = CliRunner().invoke(main, ["play", "specs/stop_sign.yaml", "--trace", str(out)])
    assert r2.exit_code == 0, "the counter-play perceptions are admissible for stop_sign too"
    assert r.stderr == f"Error: {CONTRA}: unrealizable (incremental)\n"


def test_cli_explain_on_a_realizable_spec() -> None:
    r = CliRunner().invoke(main, ["explain", "specs/stop_sign.yaml"])
    assert r.exit_code == 0
    assert "is realizable (incremental); nothing to explain" in r.stdout


def test_synth_explains_unrealizable_specs(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", SHORT, "--out", str(tmp_path)])
    assert r.exit_code == 1
    assert "minimal unrealizable core" in r.stdout
    assert f"{SHORT}:35: sys_safety.attention_on_presence" in r.stdout


def test_batch_treats_the_unrealizable_folder_as_expected() -> None:
    r = CliRunner().invoke(main, ["batch", "specs"])
    assert r.exit_code == 0, r.output
    assert "expected unrealizable  got unrealizable" in r.stdout
    assert r.stdout.strip().splitlines()[-1] == "22 of 22 testcases as expected (11 of 11 items)"
