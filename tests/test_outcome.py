"""The one outcome path (`incsym.assess`) and what the commands say about a vacuous spec.

`assess` classifies every spec once (`Outcome.verdict`); synth, play, explain
and batch all read that verdict. A vacuous "realizable" gets a hint line
(what to change), `incsym explain` explains it (which assumption the
controller defeats, from which state), and `explain --drop RULE` chooses
the core member whose removal gives the counter-play's opponent.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from incsym.assess import VERDICTS, assess, controller_of
from incsym.cli import main
from incsym.errors import UnrealizableError, VacuityError
from incsym.model import load_spec_text
from incsym.translate import translate

STOP = "specs/stop_sign.yaml"
CONTRA = "specs/unrealizable/stop_sign_contradiction.yaml"

# The controller can halt for ever before the zone, so "a zone is passed infinitely
# often" never holds again: realizable only by blocking the environment.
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

# The environment cannot move once the car halts: a dead end the controller can steer to.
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


@pytest.fixture
def specs(tmp_path: Path) -> Path:
    (tmp_path / "blocking.yaml").write_text(BLOCKING)
    (tmp_path / "dead_end.yaml").write_text(DEAD_END)
    (tmp_path / "trace.yaml").write_text("steps:\n  - {zone: none}\n")
    return tmp_path


def test_one_verdict_per_spec() -> None:
    assert assess(STOP).verdict == "realizable"
    assert assess(STOP).verified is True
    out = assess(CONTRA)
    assert (out.verdict, out.realizable, out.certified) == ("unrealizable", False, True)
    for text, kind in ((BLOCKING, "env_liveness_blocked"), (DEAD_END, "env_dead_end")):
        out = assess(translate(load_spec_text(text, "<t>")))
        assert out.realizable and out.verdict == "vacuous"
        assert out.blocking is not None and out.blocking.kind == kind
        assert out.verified is None, "a vacuous controller is not verified"
    assert VERDICTS.index("unrealizable") < VERDICTS.index("realizable")


def test_controller_of_refuses_what_assess_refuses() -> None:
    with pytest.raises(UnrealizableError):
        controller_of(translate(load_spec_text(Path(CONTRA).read_text(), CONTRA)), CONTRA,
                      cache=False)
    with pytest.raises(VacuityError) as e:
        controller_of(translate(load_spec_text(BLOCKING, "<t>")), "<t>", cache=False)
    assert "go_after_stopping" in e.value.hint  # what to change


def test_synth_on_a_vacuous_spec_prints_a_hint(specs: Path) -> None:
    r = CliRunner().invoke(main, ["synth", str(specs / "blocking.yaml"), "--out",
                                  str(specs / "o")])
    assert r.exit_code == 1
    hint = [line for line in r.stdout.splitlines() if line.startswith("hint ")]
    assert len(hint) == 1 and "forces progress" in hint[0] and "incsym explain" in hint[0]
    d = CliRunner().invoke(main, ["synth", str(specs / "dead_end.yaml"), "--out",
                                  str(specs / "o")])
    assert "weaken the env_safety conjuncts" in d.stdout


def test_play_on_a_vacuous_spec_prints_the_hint_before_the_error(specs: Path) -> None:
    r = CliRunner().invoke(main, ["play", str(specs / "blocking.yaml"), "--trace",
                                  str(specs / "trace.yaml"), "--no-cache"])
    assert r.exit_code == 1
    lines = r.stderr.splitlines()
    assert lines[-1].startswith("Error: ") and "realizable only vacuously" in lines[-1]
    assert lines[-2].startswith("hint: ") and "forces progress" in lines[-2]


def test_explain_explains_a_vacuous_spec(specs: Path) -> None:
    r = CliRunner().invoke(main, ["explain", str(specs / "blocking.yaml"), "--out",
                                  str(specs / "o")])
    assert r.exit_code == 1
    assert "nothing to explain" not in r.stdout
    assert "only vacuously" in r.stdout
    # each environment liveness assumption the controller can keep from holding, with a state
    assert "rule infinitely_often_a_zone: work_zone" in r.stdout
    assert "from reachable state {zone=none, do=halt}" in r.stdout
    assert "hint: " in r.stdout
    j = json.loads(CliRunner().invoke(main, ["explain", str(specs / "dead_end.yaml"),
                                             "--json", "--out", str(specs / "o")]).stdout)
    assert (j["format_version"], j["command"], j["verdict"]) == (1, "explain", "vacuous")
    assert j["vacuity"]["kind"] == "env_dead_end"
    assert [b["part"] for b in j["vacuity"]["blocked"]] == ["env_safety"]
    assert "halting_is_impossible" in j["vacuity"]["blocked"][0]["origin"]


def test_explain_on_a_realizable_spec_exits_0() -> None:
    r = CliRunner().invoke(main, ["explain", STOP, "--json"], catch_exceptions=False)
    assert r.exit_code == 0 and json.loads(r.stdout)["verdict"] == "realizable"
    assert json.loads(r.stdout)["vacuity"] is None


def test_explain_drop_picks_the_opponent(tmp_path: Path) -> None:
    default = CliRunner().invoke(main, ["explain", CONTRA, "--json", "--out", str(tmp_path)])
    first = json.loads(default.stdout)["explanation"]["counter_play"]["weakened_by"]
    r = CliRunner().invoke(main, ["explain", CONTRA, "--drop", "never_brake_at_the_line",
                                  "--out", str(tmp_path)])
    assert r.exit_code == 1
    assert "answering the controller of the spec without " \
           "sys_safety.never_brake_at_the_line" in r.stdout
    assert first != "sys_safety.never_brake_at_the_line"
    assert "broken at step" in r.stdout and "never_brake_at_the_line" in r.stdout.split(
        "broken at step")[1]
    j = json.loads(CliRunner().invoke(main, ["explain", CONTRA, "--json", "--out",
                                             str(tmp_path), "--drop",
                                             "sys_safety.never_brake_at_the_line"]).stdout)
    assert j["explanation"]["counter_play"]["weakened_by"] == "sys_safety.never_brake_at_the_line"


def test_explain_drop_refuses_a_name_outside_the_core(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["explain", CONTRA, "--drop", "no_such_rule", "--out",
                                  str(tmp_path)])
    assert r.exit_code == 2
    assert "not a member of the minimal unrealizable core" in r.stderr
    assert "sys_safety.stop_at_the_line" in r.stderr  # the members are named
    u = CliRunner().invoke(main, ["explain", CONTRA, "--drop", "x", "--against", STOP])
    assert u.exit_code == 2


def test_synth_json_has_one_shape_for_one_spec_or_several(tmp_path: Path) -> None:
    one = json.loads(CliRunner().invoke(main, ["synth", STOP, "--json", "--out",
                                               str(tmp_path)]).stdout)
    two = CliRunner().invoke(main, ["synth", STOP, CONTRA, "--json", "--out", str(tmp_path)])
    assert two.exit_code == 1
    both = json.loads(two.stdout)
    assert list(one) == list(both) == ["format_version", "command", "results"]
    assert [r["verdict"] for r in one["results"]] == ["realizable"]
    assert [r["verdict"] for r in both["results"]] == ["realizable", "unrealizable"]
    assert set(one["results"][0]) == set(both["results"][1])


def test_batch_gives_a_vacuous_spec_its_hint(specs: Path) -> None:
    (specs / "trace.yaml").unlink()
    r = CliRunner().invoke(main, ["batch", str(specs / "blocking.yaml"), "--json", "-"])
    assert r.exit_code == 1
    cases = json.loads(r.stdout)["items"][0]["testcases"]
    inc = next(c for c in cases if c["name"] == "incremental")
    assert inc["got"] == "vacuous" and inc["detail"].startswith("hint: ")
    assert "forces progress" in inc["detail"]
