"""Independent verification: shipped controllers verify, every mutation is caught."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from helpers import SPECS
from incsym.cli import main
from incsym.model import load_spec
from incsym.synth.controller import Controller, synthesize
from incsym.translate import translate
from incsym.verify.check import format_counterexample, verify

STOP = Path("specs/stop_sign.yaml")
ACTIONS = ["move", "attention", "slow_down", "prepare_to_stop", "stop"]


def cube(ctrl: Controller, values: dict[str, Any], primed: bool = False) -> Any:
    aut = ctrl.aut
    parts = []
    for k, v in values.items():
        n = k + ("'" if primed else "")
        if aut.vars[k]["type"] == "bool":
            parts.append(n if v else f"~ {n}")
        else:
            parts.append(f"({n} = {v})")
    return aut.add_expr(" /\\ ".join(parts))


def acts(on: str) -> dict[str, bool]:
    return {a: a == on for a in ACTIONS}


@pytest.fixture
def stop_ctrl() -> Controller:
    ctrl = synthesize(translate(load_spec(STOP))).controller
    assert ctrl is not None
    return ctrl


# the reachable state one cell before the stop line, and the next perception
BEFORE_LINE = {"sign": 4, "sign_cell": 5, **acts("prepare_to_stop"), "_goal": 0}
AT_LINE = {"sign": 4, "sign_cell": 6}


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", ["incremental", "baseline"])
def test_every_shipped_controller_verifies(path: Path, variant: str) -> None:
    ctrl = synthesize(translate(load_spec(path), variant)).controller  # type: ignore[arg-type]
    assert ctrl is not None
    rep = verify(ctrl)
    assert rep.ok, rep.counterexample
    assert all(rep.checks.values()) and len(rep.checks) == 5
    assert rep.reachable_states > 0


def test_flipped_action_is_caught_with_a_trace(stop_ctrl: Controller) -> None:
    here = cube(stop_ctrl, BEFORE_LINE) & cube(stop_ctrl, AT_LINE, True)
    wrong = cube(stop_ctrl, {**acts("move"), "_goal": 0}, True)
    bad = Controller(stop_ctrl.game, (stop_ctrl.impl & ~here) | (here & wrong), stop_ctrl.init)
    rep = verify(bad)
    assert not rep.ok and rep.checks["safety"] is False
    cex = rep.counterexample
    assert cex is not None and cex.kind == "safety"
    assert cex.trace[-1]["sign_cell"] == 6 and cex.trace[-1]["move"]
    assert any("stop_at_the_line" in v for v in cex.violated)
    table = format_counterexample(bad, cex)
    assert "stop_sign@c0       move" in table


def test_dropped_transition_is_a_dead_end(stop_ctrl: Controller) -> None:
    here = cube(stop_ctrl, BEFORE_LINE) & cube(stop_ctrl, AT_LINE, True)
    bad = Controller(stop_ctrl.game, stop_ctrl.impl & ~here, stop_ctrl.init)
    rep = verify(bad)
    cex = rep.counterexample
    assert cex is not None and cex.kind == "dead_end"
    assert cex.next_env == AT_LINE
    assert "next  stop_sign@c0       (no answer)" in format_counterexample(bad, cex)


def test_missing_initial_answer_is_caught(stop_ctrl: Controller) -> None:
    aut = stop_ctrl.aut
    bad = Controller(stop_ctrl.game, stop_ctrl.impl, aut.false)
    cex = verify(bad).counterexample
    assert cex is not None and cex.kind == "init"


def test_never_meeting_a_goal_is_a_liveness_lasso() -> None:
    ctrl = synthesize(translate(load_spec("specs/work_zone.yaml"))).controller
    assert ctrl is not None
    aut = ctrl.aut
    # keeps every safety guarantee, but drives slowly for ever after the start
    always_slow = aut.action["sys"] & aut.add_expr("move_slow' /\\ (_goal' = _goal)")
    bad = Controller(ctrl.game, always_slow, ctrl.init)
    rep = verify(bad)
    cex = rep.counterexample
    assert cex is not None and cex.kind == "liveness", rep.checks
    assert rep.checks["safety"] and rep.checks["no_dead_end"]
    assert cex.cycle_start is not None and cex.cycle_start < len(cex.trace)
    assert all(st["move_slow"] for st in cex.trace[cex.cycle_start:])
    # the cycle satisfies the environment's liveness: a step without a work zone
    assert any(st["zone"] == 0 for st in cex.trace[cex.cycle_start:])
    assert "repeat forever" in format_counterexample(bad, cex)


def test_cli_verify_catches_a_corrupted_saved_controller(tmp_path: Path,
                                                          stop_ctrl: Controller) -> None:
    good = tmp_path / "good.json"
    stop_ctrl.save(good)
    r = CliRunner().invoke(main, ["verify", str(STOP), "--controller", str(good)])
    assert r.exit_code == 0, r.output
    assert "verified" in r.stdout
    here = cube(stop_ctrl, BEFORE_LINE) & cube(stop_ctrl, AT_LINE, True)
    wrong = cube(stop_ctrl, {**acts("move"), "_goal": 0}, True)
    bad = tmp_path / "bad.json"
    Controller(stop_ctrl.game, (stop_ctrl.impl & ~here) | (here & wrong),
               stop_ctrl.init).save(bad)
    r = CliRunner().invoke(main, ["verify", str(STOP), "--controller", str(bad)])
    assert r.exit_code == 1
    assert "safety          FAILED" in r.stdout
    assert "counterexample  safety" in r.stdout
    assert r.stderr == f"Error: {bad}: the controller does not satisfy {STOP}\n"


def test_cli_verify_without_a_saved_controller_says_what_to_run(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["verify", str(STOP), "--out", str(tmp_path)])
    assert r.exit_code == 2
    assert f"run `incsym synth specs/stop_sign.yaml --out {tmp_path}` first" in r.stderr


def test_synth_verifies_by_default_and_can_skip(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", str(STOP), "--out", str(tmp_path), "--json"])
    import json

    (d,) = json.loads(r.stdout)["results"]
    assert d["verified"] is True and "verify" in d["seconds"]
    r = CliRunner().invoke(main, ["synth", str(STOP), "--out", str(tmp_path), "--json",
                                  "--no-verify"])
    (d,) = json.loads(r.stdout)["results"]
    assert d["verified"] is None and "verify" not in d["seconds"]


def test_other_semantics_verify_too(tmp_path: Path) -> None:
    """Controllers under qinit '\\E \\A' and plus_one=True pass the independent check."""
    from incsym.model import load_spec_text

    text = Path("specs/work_zone.yaml").read_text()
    for extra in ("synthesis: {qinit: '\\E \\A'}\n", "synthesis: {plus_one: true}\n"):
        gr1 = translate(load_spec_text(text + extra, "<t>"))
        ctrl = synthesize(gr1).controller
        assert ctrl is not None, extra
        rep = verify(ctrl)
        assert rep.ok, (extra, rep.counterexample)
