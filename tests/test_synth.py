"""Synthesis: realizability of shipped specs, engines agreeing, plus_one, vacuity, save/load."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from helpers import ROOT, SPECS, UNREALIZABLE
from incsym.cli import main
from incsym.model import load_spec, load_spec_text
from incsym.synth import tulip_engine
from incsym.synth.controller import Controller, synthesize
from incsym.synth.omega_engine import is_realizable
from incsym.synth.vacuity import check_controller, check_game
from incsym.translate import translate

VARIANTS = ["incremental", "baseline"]


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", VARIANTS)
def test_shipped_specs_are_realizable_on_both_engines(path: Path, variant: str) -> None:
    gr1 = translate(load_spec(path), variant)  # type: ignore[arg-type]
    assert is_realizable(gr1)
    assert tulip_engine.is_realizable(gr1)[0]


@pytest.mark.parametrize("path", UNREALIZABLE, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", VARIANTS)
def test_unrealizable_examples_on_both_engines(path: Path, variant: str) -> None:
    gr1 = translate(load_spec(path), variant)  # type: ignore[arg-type]
    assert not is_realizable(gr1)
    assert not tulip_engine.is_realizable(gr1)[0]


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_shipped_specs_have_no_vacuity_findings(path: Path) -> None:
    res = synthesize(translate(load_spec(path)))
    assert res.controller is not None
    assert check_game(res.game) == []
    assert check_controller(res.game, res.controller.impl, res.controller.init) == []


# plus_one: the environment promises never to show a work zone, and the system
# "guarantees" an impossible reaction to one. Under strict realizability
# (plus_one=False) the system is released once the environment breaks its
# promise, so this is realizable; with plus_one=True the system must keep its
# safety on that very step too, which it cannot.
PLUS_ONE = """
name: promise
trees: [{name: zone, root: work_zone}]
perception: {horizon: 1, resolution: {1: 0}}
layout: {straight: 1}
actions: {names: [slow], exclusive: none, stationary: "false"}
rules:
  env_safety:
    - {name: never_a_work_zone, formula: "!X(work_zone)"}
  sys_safety:
    - {name: impossible_reaction, formula: "X(work_zone) -> X(slow) & X(!slow)"}
"""


@pytest.mark.parametrize(("plus_one", "expected"), [(False, True), (True, False)])
def test_plus_one_settings_disagree_on_a_small_spec(plus_one: bool, expected: bool) -> None:
    text = PLUS_ONE + f"synthesis: {{plus_one: {str(plus_one).lower()}}}\n"
    gr1 = translate(load_spec_text(text, "<t>"))
    assert is_realizable(gr1) is expected
    assert tulip_engine.is_realizable(gr1)[0] is expected


# A controller that wins by standing still: halting is an environment dead end.
DEAD_END = """
name: dead_end
trees: [{name: zone, root: work_zone}]
perception: {horizon: 1, resolution: {1: 0}}
layout: {straight: 1}
actions: {names: [go, halt], exclusive: exactly_one, stationary: halt}
rules:
  env_safety:
    - {name: halting_is_impossible, formula: "!halt"}
  sys_prog:
    - {name: unreachable_goal, formula: "false"}
"""

# A controller that wins by blocking the environment's liveness: the
# environment promises work zones to come and go; a halted car sees nothing
# new, so halting for ever breaks that promise.
BLOCKING = """
name: blocking
trees: [{name: zone, root: work_zone}]
perception: {horizon: 1, resolution: {1: 0}}
layout: {straight: 1}
actions: {names: [go, halt], exclusive: exactly_one, stationary: halt}
rules:
  env_prog:
    - {name: infinitely_often_clear, formula: "!work_zone"}
    - {name: infinitely_often_a_zone, formula: "work_zone"}
  sys_prog:
    - {name: unreachable_goal, formula: "false"}
"""


def test_reachable_environment_dead_end_is_reported_with_its_rule() -> None:
    res = synthesize(translate(load_spec_text(DEAD_END, "<t>")))
    assert res.solution.realizable, "realizable, but only vacuously"
    assert res.controller is not None
    arena = check_game(res.game)
    assert [f.kind for f in arena] == ["env_dead_end"]
    assert any("halting_is_impossible" in o for o in arena[0].origins)
    loop = check_controller(res.game, res.controller.impl, res.controller.init)
    assert loop and loop[0].severity == "error" and loop[0].kind == "env_dead_end"


def test_blockable_environment_liveness_is_reported() -> None:
    res = synthesize(translate(load_spec_text(BLOCKING, "<t>")))
    assert res.solution.realizable
    assert res.controller is not None
    kinds = {f.kind for f in check_game(res.game)}
    assert "env_liveness_blockable" in kinds
    loop = check_controller(res.game, res.controller.impl, res.controller.init)
    assert [f.kind for f in loop] == ["env_liveness_blocked"]
    assert any("infinitely_often_a_zone" in o for o in loop[0].origins)


def test_unsatisfiable_env_init_is_reported() -> None:
    text = DEAD_END.replace("  env_safety:\n    - {name: halting_is_impossible, formula: "
                            "\"!halt\"}\n",
                            "  env_init:\n    - {name: contradiction, formula: \"work_zone\"}\n")
    res = synthesize(translate(load_spec_text(text, "<t>")))
    findings = check_game(res.game)
    assert [f.kind for f in findings] == ["env_init_unsat"]
    assert any("contradiction" in o for o in findings[0].origins)


def test_cli_reports_vacuity_and_exits_1(tmp_path: Path) -> None:
    spec = tmp_path / "dead_end.yaml"
    spec.write_text(DEAD_END)
    r = CliRunner().invoke(main, ["synth", str(spec), "--out", str(tmp_path / "out")])
    assert r.exit_code == 1
    assert "realizable only vacuously" in r.stderr
    assert not (tmp_path / "out").exists(), "a vacuous controller is not saved"


def test_controller_save_and_reload_without_solving(tmp_path: Path) -> None:
    gr1 = translate(load_spec(ROOT / "specs" / "stop_sign.yaml"))
    res = synthesize(gr1)
    assert res.controller is not None
    path = tmp_path / "c.json"
    res.controller.save(path)
    header = json.loads(path.read_text())
    assert header["variant"] == "incremental"
    assert header["settings"] == {"moore": False, "plus_one": False, "qinit": "\\A \\E"}
    assert set(header["variables"]) == {*gr1.env_vars, *gr1.sys_vars}
    again = Controller.load(path, translate(load_spec(ROOT / "specs" / "stop_sign.yaml")))
    env = {"sign": 0, "sign_cell": 0}
    a, b = res.controller.initial(env), again.initial(env)
    assert a == b
    nxt = {"sign": 1, "sign_cell": 1}
    assert res.controller.step(a, nxt) == again.step(b, nxt)


def test_reloading_for_another_variant_is_refused(tmp_path: Path) -> None:
    from incsym.errors import ControllerFileError

    sp = load_spec(ROOT / "specs" / "stop_sign.yaml")
    res = synthesize(translate(sp))
    assert res.controller is not None
    res.controller.save(tmp_path / "c.json")
    with pytest.raises(ControllerFileError, match="different spec or variant"):
        Controller.load(tmp_path / "c.json", translate(sp, "baseline"))


def test_cli_synth_summary_and_json(tmp_path: Path) -> None:
    runner = CliRunner()
    r = runner.invoke(main, ["synth", "specs/stop_sign.yaml", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "realizable  yes" in r.stdout
    assert "vacuity     no findings" in r.stdout
    assert (tmp_path / "stop_sign.incremental.controller.json").exists()
    r = runner.invoke(main, ["synth", "specs/stop_sign.yaml", "--baseline", "--json",
                             "--out", str(tmp_path)])
    (d,) = json.loads(r.stdout)["results"]
    assert d["realizable"] is True and d["variant"] == "baseline"
    assert d["variables"]["env"] == ["sign", "sign_cell"]
    assert d["bits"] == 11 and d["strategy_nodes"] > 0
    assert set(d["seconds"]) >= {"load", "translate", "build", "solve", "strategy", "vacuity"}


def test_cli_unrealizable_exits_1_with_message(tmp_path: Path) -> None:
    path = "specs/unrealizable/stop_sign_short_horizon.yaml"
    for engine in ("omega", "tulip"):
        r = CliRunner().invoke(main, ["synth", path, "--engine", engine, "--out",
                                      str(tmp_path)])
        assert r.exit_code == 1
        assert r.stderr == (f"Error: {path}: unrealizable (incremental): no controller meets "
                            "the guarantees against every admissible environment\n")
        assert "realizable  no" in r.stdout


def test_cli_output_is_clean_of_tulip_and_omega_prints(tmp_path: Path) -> None:
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "incsym.cli", "synth", "specs/work_zone.yaml",
                        "--engine", "tulip", "--out", str(tmp_path)],
                       capture_output=True, text=True, cwd=ROOT, check=False)
    assert p.returncode == 0
    assert p.stderr == ""
    for noise in ("cvxopt", "WARNING", "pkg_resources", "linprog"):
        assert noise not in p.stdout
