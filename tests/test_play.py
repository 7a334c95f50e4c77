"""Controller behaviour on concrete traces (`incsym play`)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner, Result

from incsym.cli import main
from incsym.errors import AssumptionViolation
from incsym.model import load_spec
from incsym.play.trace import load_trace, run_trace
from incsym.synth.controller import Controller, synthesize
from incsym.translate import translate

STOP = Path("specs/stop_sign.yaml")


def actions_of(variant: str, trace: str) -> list[str]:
    gr1 = translate(load_spec(STOP), variant)  # type: ignore[arg-type]
    ctrl = synthesize(gr1).controller
    assert ctrl is not None
    steps = run_trace(ctrl, load_trace(Path(trace), gr1))
    return ["+".join(s.actions(gr1)) for s in steps]


def test_stop_sign_approach_is_cautious_then_stops_then_moves() -> None:
    acts = actions_of("incremental", "specs/traces/stop_sign_approach.yaml")
    assert acts == ["move", "move", "attention", "slow_down", "prepare_to_stop",
                    "prepare_to_stop", "prepare_to_stop", "stop", "move", "move"]


def test_baseline_reacts_only_when_the_exact_sign_is_seen() -> None:
    acts = actions_of("baseline", "specs/traces/stop_sign_baseline.yaml")
    assert acts == ["move"] * 5 + ["prepare_to_stop", "prepare_to_stop", "stop", "move",
                                   "move"]


def test_cli_play_prints_one_row_per_step() -> None:
    r = CliRunner().invoke(main, ["play", "specs/stop_sign.yaml", "--trace",
                                  "specs/traces/stop_sign_approach.yaml"])
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0].split() == ["step", "sign", "actions"]
    assert lines[3].split() == ["2", "sign_present@c5", "attention"]
    assert lines[8].split() == ["7", "stop_sign@c0", "stop"]
    assert len(lines) == 11


@pytest.mark.parametrize(
    ("steps", "message"),
    [
        ("[{}, {sign: sign_red@c5}]", "new objects appear only at the horizon edge"),
        ("[{}, {sign: sign_present@c3}]", "new objects appear only at the horizon edge"),
        ("[{}, {sign: sign_present@c5}, {sign: sign_present@c4}]", "resolution at c4"),
    ],
)
def test_inadmissible_perceptions_are_rejected(tmp_path: Path, steps: str,
                                               message: str) -> None:
    trace = tmp_path / "t.yaml"
    trace.write_text(f"steps: {steps}\n")
    gr1 = translate(load_spec(STOP))
    ctrl = synthesize(gr1).controller
    assert ctrl is not None
    with pytest.raises(AssumptionViolation, match=message):
        run_trace(ctrl, load_trace(trace, gr1))
    r = CliRunner().invoke(main, ["play", str(STOP), "--trace", str(trace)])
    assert r.exit_code == 1
    assert r.stderr.startswith("Error: step ") and "perception {sign=" in r.stderr
    assert "violates the environment assumption" in r.stderr
    assert "Traceback" not in r.output


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("steps: [{light: none}]", 'unknown object slot "light"; slots: sign'),
        ("steps: [{sign: octagon@c5}]", 'unknown symbol "octagon" for slot "sign"'),
        ("steps: [{sign: stop_sign@c9}]", 'unknown cell "c9"'),
        ("steps: []", ":1: steps: expected a non-empty list"),
    ],
)
def test_malformed_traces_exit_2(tmp_path: Path, body: str, message: str) -> None:
    trace = tmp_path / "t.yaml"
    trace.write_text(body + "\n")
    r = CliRunner().invoke(main, ["play", str(STOP), "--trace", str(trace)])
    assert r.exit_code == 2
    assert r.stderr.startswith("Error: ") and message in r.stderr


# --- play --json: the steps and the violation that stopped the play ---------------------
APPROACH = "specs/traces/stop_sign_approach.yaml"
BASELINE_TRACE = "specs/traces/stop_sign_baseline.yaml"
ACTIONS = ["move", "attention", "slow_down", "prepare_to_stop", "stop"]


def _play(*args: str) -> tuple[Result, Result]:
    """The same play in text and in JSON."""
    text = CliRunner().invoke(main, ["play", *args])
    as_json = CliRunner().invoke(main, ["play", *args, "--json"])
    assert text.exception is None or isinstance(text.exception, SystemExit), text.exception
    return text, as_json


def test_play_json_of_a_complete_play_has_a_null_violation() -> None:
    r = CliRunner().invoke(main, ["play", str(STOP), "--trace", APPROACH, "--json"])
    assert (r.exit_code, r.stderr) == (0, "")
    out = json.loads(r.stdout)
    assert list(out) == ["format_version", "command", "file", "variant", "trace", "controller",
                         "steps", "violation"]
    assert (out["file"], out["variant"], out["trace"], out["controller"],
            out["violation"]) == (str(STOP), "incremental", APPROACH, None, None)
    assert ["+".join(s["actions"]) for s in out["steps"]] == [
        "move", "move", "attention", "slow_down", "prepare_to_stop", "prepare_to_stop",
        "prepare_to_stop", "stop", "move", "move"]
    assert out["steps"][7] == {"step": 7, "perception": {"sign": "stop_sign@c0"},
                               "actions": ["stop"]}


def test_play_json_of_an_inadmissible_trace_records_the_broken_assumption() -> None:
    text, r = _play(str(STOP), "--trace", BASELINE_TRACE)
    assert r.exit_code == text.exit_code == 1
    assert r.stderr == text.stderr
    out = json.loads(r.stdout)
    assert out["steps"] == [{"step": i, "perception": {"sign": "none"}, "actions": ["move"]}
                            for i in range(5)]
    assert len(text.stdout.splitlines()) == 1 + len(out["steps"])
    message = ("step 5: perception {sign=stop_sign@c2} after {sign=none, do=move} violates the "
               "environment assumption perception sign: new objects appear only at the horizon "
               "edge (or where still unseen) (specs/stop_sign.yaml:20)")
    assert r.stderr == f"Error: {message}\n"
    assert out["violation"] == {
        "step": 5, "kind": "assumption", "fault": "trace",
        "perception": {"sign": "stop_sign@c2"}, "actions": None,
        "broken": [{"part": "env_safety",
                    "formula": "(!stop & (sign_cell = 0)) -> (((X (sign_cell = 0)) & "
                               "(X (sign = 0))) | ((X (sign_cell = 1)) & (X (sign = 1))))",
                    "origin": {"kind": "perception", "name": "sign",
                               "detail": "new objects appear only at the horizon edge (or "
                                         "where still unseen)",
                               "file": "specs/stop_sign.yaml", "line": 20}}],
        "message": message, "exit_code": 1}


def test_play_json_of_an_inadmissible_first_perception(tmp_path: Path) -> None:
    trace = tmp_path / "t.yaml"
    trace.write_text("steps: [{sign: stop_sign@c0}, {}]\n")
    text, r = _play(str(STOP), "--trace", str(trace))
    assert r.exit_code == text.exit_code == 1 and text.stdout == ""
    out = json.loads(r.stdout)
    v = out["violation"]
    assert out["steps"] == [] and (v["step"], v["kind"], v["fault"]) == (0, "assumption",
                                                                        "trace")
    assert v["perception"] == {"sign": "stop_sign@c0"} and v["actions"] is None
    assert {b["part"] for b in v["broken"]} == {"env_init"}
    assert [b["origin"]["detail"] for b in v["broken"]] == ["initially nothing perceived"]
    assert r.stderr == text.stderr == f"Error: {v['message']}\n"
    assert v["message"].startswith("step 0: initial perception {sign=stop_sign@c0} violates "
                                   "the environment assumption perception sign: initially "
                                   "nothing perceived (specs/stop_sign.yaml:")


def cube_of(aut: Any, values: dict[str, Any], primed: bool = False) -> Any:
    parts = []
    for k, v in values.items():
        n = k + ("'" if primed else "")
        parts.append((n if v else f"~ {n}") if aut.vars[k]["type"] == "bool" else f"({n} = {v})")
    return aut.add_expr(" /\\ ".join(parts))


def _corrupted(tmp_path: Path, dead_end: bool) -> Path:
    """The stop-sign controller with its answer at the line replaced by `move` (or dropped)."""
    gr1 = translate(load_spec(STOP))
    ctrl = synthesize(gr1).controller
    assert ctrl is not None
    before = {"sign": 4, "sign_cell": 5, **{a: a == "prepare_to_stop" for a in ACTIONS},
              "_goal": 0}
    here = cube_of(ctrl.aut, before) & cube_of(ctrl.aut, {"sign": 4, "sign_cell": 6}, True)
    wrong = cube_of(ctrl.aut, {**{a: a == "move" for a in ACTIONS}, "_goal": 0}, True)
    impl = ctrl.impl & ~here if dead_end else (ctrl.impl & ~here) | (here & wrong)
    path = tmp_path / ("dead.json" if dead_end else "wrong.json")
    Controller(ctrl.game, impl, ctrl.init).save(path)
    return path


def test_play_json_of_a_controller_that_breaks_a_guarantee(tmp_path: Path) -> None:
    bad = _corrupted(tmp_path, dead_end=False)
    text, r = _play(str(STOP), "--trace", APPROACH, "--controller", str(bad))
    assert r.exit_code == text.exit_code == 1
    out = json.loads(r.stdout)
    assert out["controller"] == str(bad)
    assert ["+".join(s["actions"]) for s in out["steps"]] == [
        "move", "move", "attention", "slow_down", "prepare_to_stop", "prepare_to_stop",
        "prepare_to_stop"]
    assert text.stdout.splitlines()[-1].split() == ["6", "stop_sign@c1", "prepare_to_stop"]
    message = (f"step 7: the controller {bad} answers {{sign=stop_sign@c0, do=move}}, which "
               "breaks the guarantee rule stop_at_the_line: X(stop_sign@0) & !stop_sign@0 -> "
               "X(stop) (specs/stop_sign.yaml:47): the controller is at fault, not the trace "
               "(`incsym verify` checks a saved controller)")
    assert r.stderr == text.stderr == f"Error: {message}\n"
    assert out["violation"] == {
        "step": 7, "kind": "guarantee", "fault": "controller",
        "perception": {"sign": "stop_sign@c0"}, "actions": ["move"],
        "broken": [{"part": "sys_safety",
                    "formula": "((X (sign = 4)) & (X (sign_cell = 6)) & (!((sign = 4) & "
                               "(sign_cell = 6)))) -> (X stop)",
                    "origin": {"kind": "rule", "name": "stop_at_the_line",
                               "detail": "X(stop_sign@0) & !stop_sign@0 -> X(stop)",
                               "file": "specs/stop_sign.yaml", "line": 47}}],
        "message": message, "exit_code": 1}


def test_play_json_of_a_controller_without_an_answer(tmp_path: Path) -> None:
    dead = _corrupted(tmp_path, dead_end=True)
    text, r = _play(str(STOP), "--trace", APPROACH, "--controller", str(dead))
    assert r.exit_code == text.exit_code == 1
    out = json.loads(r.stdout)
    assert [s["step"] for s in out["steps"]] == list(range(7))
    message = (f"step 7: the controller {dead} has no answer to {{sign=stop_sign@c0}} from "
               "{sign=stop_sign@c1, do=prepare_to_stop} (a dead end of the strategy: the "
               "perception is admissible, so the controller is at fault)")
    assert r.stderr == text.stderr == f"Error: {message}\n"
    assert out["violation"] == {"step": 7, "kind": "no_answer", "fault": "controller",
                                "perception": {"sign": "stop_sign@c0"}, "actions": None,
                                "broken": [], "message": message, "exit_code": 1}


def test_play_json_of_an_imported_spec_names_the_files_variables(tmp_path: Path) -> None:
    spec = tmp_path / "r.structuredslugs"
    spec.write_text("[INPUT]\nx: 0...3\n[OUTPUT]\ny: 0...9\n[ENV_TRANS]\nx' >= x\n"
                    "[SYS_TRANS]\ny' = x' + 1\n")
    trace = tmp_path / "t.yaml"
    trace.write_text("steps:\n  - {x: 1}\n  - {x: 3}\n  - {x: 2}\n")
    text, r = _play(str(spec), "--trace", str(trace))
    assert r.exit_code == text.exit_code == 1
    out = json.loads(r.stdout)
    assert out["variant"] == "slugs"
    assert out["steps"] == [{"step": 0, "env": {"x": 1}, "sys": {"y": 0}},  # y free at first
                            {"step": 1, "env": {"x": 3}, "sys": {"y": 4}}]
    v = out["violation"]
    assert (v["step"], v["kind"], v["fault"], v["env"], v["sys"]) == (2, "assumption", "trace",
                                                                      {"x": 2}, None)
    assert [(b["part"], b["origin"]["file"], b["origin"]["line"]) for b in v["broken"]] == [
        ("env_safety", str(spec), 6)]
    assert r.stderr == text.stderr == f"Error: {v['message']}\n"
