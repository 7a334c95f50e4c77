"""Certified unrealizability: counter-strategies verify, damaged ones are rejected."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from helpers import SPECS, UNREALIZABLE
from incsym.certify import store
from incsym.certify.counter import MEMORY, CounterStrategy, counter_strategy
from incsym.cli import main
from incsym.interchange import load_gr1
from incsym.model import load_spec
from incsym.synth.omega_engine import build_game
from incsym.translate import translate
from incsym.verify.counter import CHECKS, check_counter

CONTRA = "specs/unrealizable/stop_sign_contradiction.yaml"
VARIANTS = ["incremental", "baseline"]


def _check(cs: CounterStrategy, **change: Any) -> Any:
    """Check `cs` after reloading it, with some of its relations replaced."""
    back = store.reload(cs)
    parts = {"init": back.init, "move": back.move, "update": back.update}
    aut = back.game.aut
    for k, f in change.items():
        parts[k] = f(aut, parts[k])
    return check_counter(back.game, parts["init"], parts["move"], parts["update"],
                         list(back.memory), back.empty_init)


@pytest.mark.parametrize("path", UNREALIZABLE, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", VARIANTS)
def test_every_shipped_unrealizable_spec_has_a_verified_counter_strategy(
        path: Path, variant: str) -> None:
    cs = counter_strategy(translate(load_spec(path), variant))  # type: ignore[arg-type]
    assert set(cs.memory) == set(MEMORY)
    rep = _check(cs)
    assert rep.ok, rep.failure
    assert list(rep.checks) == list(CHECKS) and all(rep.checks.values())
    assert rep.reachable_states > 0


@pytest.fixture(scope="module")
def contra() -> CounterStrategy:
    return counter_strategy(translate(load_spec(CONTRA)))


def test_a_move_that_breaks_the_environment_assumption_is_rejected(
        contra: CounterStrategy) -> None:
    rep = _check(contra, move=lambda aut, u: u | ~aut.action["env"])
    assert not rep.ok and rep.failure is not None
    assert rep.failure.check == "env_safety"
    assert rep.failure.message.endswith("picks a perception that breaks the environment's "
                                        "safety assumption")
    assert rep.checks == {"init": True, "env_safety": False}


def test_a_strategy_without_moves_is_rejected(contra: CounterStrategy) -> None:
    rep = _check(contra, move=lambda aut, u: aut.false)
    assert rep.failure is not None and rep.failure.check == "env_moves"
    assert rep.failure.message == "after step 0 the strategy has no move"
    assert len(rep.failure.trace) == 1


def test_bad_initial_choices_are_rejected(contra: CounterStrategy) -> None:
    none = _check(contra, init=lambda aut, u: aut.false)
    assert none.failure is not None and none.failure.check == "init"
    assert none.failure.message == "the environment has no initial choice"
    wrong = _check(contra, init=lambda aut, u: u | (~aut.init["env"] &
                                                     aut.add_expr("_ck = 7")))
    assert wrong.failure is not None
    assert wrong.failure.message == "an initial choice breaks the environment's initial condition"


def test_a_memory_that_cannot_follow_is_rejected(contra: CounterStrategy) -> None:
    rep = _check(contra, update=lambda aut, u: aut.false)
    assert rep.failure is not None and rep.failure.check == "memory"


def test_an_environment_that_plays_at_random_is_rejected(contra: CounterStrategy) -> None:
    # every legal perception: the system can then meet its goal (no sign ever shows up)
    rep = _check(contra, move=lambda aut, u: aut.action["env"])
    assert rep.failure is not None and rep.failure.check == "sys_goals"
    assert rep.failure.loop_start is not None  # a lasso
    assert rep.checks["env_goals"] is True


def test_a_strategy_that_forgets_its_pursued_goal_is_rejected(tmp_path: Path) -> None:
    # unrealizable1.slugsin: the environment must show a&!b and b&!a in turn; pinning its
    # pursued goal to the first leaves the second false for ever on some play
    spec = tmp_path / "two_goals.slugsin"
    spec.write_text("[INPUT]\na\nb\n[OUTPUT]\nx\n[ENV_INIT]\n! a\n! b\n[ENV_LIVENESS]\n"
                    "& a ! b\n& b ! a\n[SYS_LIVENESS]\n& a b\n")
    cs = counter_strategy(load_gr1(spec))
    assert _check(cs).ok
    rep = _check(cs, update=lambda aut, u: aut.exist(["_ci'"], u) & aut.add_expr("_ci' = 0"))
    assert rep.failure is not None and rep.failure.check == "env_goals"


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_no_strategy_passes_on_a_realizable_spec(path: Path) -> None:
    game = build_game(translate(load_spec(path)))
    aut = game.aut
    aut.declare_variables(_ck=(0, 1))
    start = aut.init["env"] & aut.add_expr("_ck = 0")
    keep = aut.add_expr("_ck' = _ck")
    rep = check_counter(game, start, aut.action["env"], keep, ["_ck"])
    assert not rep.ok and rep.failure is not None
    assert rep.failure.check in ("env_goals", "sys_goals")


def test_synth_saves_the_certificate_and_verify_counter_checks_it(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", CONTRA, "--out", str(tmp_path)])
    assert r.exit_code == 1
    saved = tmp_path / "stop_sign_contradiction.incremental.counterstrategy.json"
    assert f"saved       {saved}" in r.stdout.splitlines()
    assert ("certified   yes (independent check of the environment's counter-strategy: init, "
            "env safety, moves, memory, env goals, sys goals)") in r.stdout.splitlines()
    header = json.loads(saved.read_text())
    assert header["format"] == "incsym-counterstrategy/1"
    assert header["gr1_sha256"] == translate(load_spec(CONTRA)).digest()
    assert header["bdd_file"] == "stop_sign_contradiction.incremental.counterstrategy.bdd.json"
    v = CliRunner().invoke(main, ["verify", CONTRA, "--counter", "--out", str(tmp_path)])
    assert v.exit_code == 0, v.output
    lines = v.stdout.splitlines()
    assert lines[:6] == [f"{c:<16}ok" for c in CHECKS]
    assert lines[-1] == f"certified       {saved}: {CONTRA} is unrealizable (incremental)"


def test_verify_counter_refuses_damaged_and_foreign_certificates(tmp_path: Path) -> None:
    CliRunner().invoke(main, ["synth", CONTRA, "--out", str(tmp_path)])
    saved = tmp_path / "stop_sign_contradiction.incremental.counterstrategy.json"
    table = saved.with_suffix(".bdd.json")
    wrong = CliRunner().invoke(main, ["verify", CONTRA, "--counter", "--baseline", "--controller",
                                      str(saved)])
    assert wrong.exit_code == 2
    assert wrong.stderr == (f"Error: {saved}: was computed for a different spec or variant "
                            "(stop_sign_contradiction, incremental); run `incsym synth` again\n")
    table.write_text(table.read_text().replace('"roots":{', '"roots": {'))
    r = CliRunner().invoke(main, ["verify", CONTRA, "--counter", "--out", str(tmp_path)])
    assert r.exit_code == 2
    assert r.stderr == (f"Error: {saved}: the node table {table.name} does not match its hash "
                        "in the header; run `incsym synth` again\n")
    missing = CliRunner().invoke(main, ["verify", "specs/unrealizable/stop_sign_short_horizon"
                                        ".yaml", "--counter", "--out", str(tmp_path)])
    assert missing.exit_code == 2
    assert "no such counter-strategy; run `incsym synth specs/unrealizable/" in missing.stderr


def test_a_mutated_saved_certificate_fails_verify_counter(tmp_path: Path) -> None:
    CliRunner().invoke(main, ["synth", CONTRA, "--out", str(tmp_path)])
    saved = tmp_path / "stop_sign_contradiction.incremental.counterstrategy.json"
    gr1 = translate(load_spec(CONTRA))
    cert = store.load(saved, gr1)
    aut = cert.game.aut
    # the environment stops pursuing its strategy: any legal perception from now on
    cs = CounterStrategy(cert.game, cert.init, aut.action["env"], cert.update, cert.memory)
    store.save(cs, saved)
    r = CliRunner().invoke(main, ["verify", CONTRA, "--counter", "--out", str(tmp_path)])
    assert r.exit_code == 1
    assert "sys_goals       FAILED" in r.stdout.splitlines()
    assert "counterexample  sys_goals: the system meets every system goal infinitely often " \
        "against the strategy" in r.stdout
    assert r.stderr == (f"Error: {saved}: the counter-strategy does not defeat every controller "
                        f"of {CONTRA}\n")


def test_explain_plays_the_certificate_against_a_controller_of_choice(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["explain", CONTRA, "--against", "specs/stop_sign.yaml",
                                  "--out", str(tmp_path)])
    assert r.exit_code == 1
    out = r.stdout.splitlines()
    i = out.index("counter-play: the environment's certified counter-strategy, answering the "
                  "controller of specs/stop_sign.yaml:")
    assert out[i + 1:i + 10] == [
        "  step  sign               actions",
        "  0     none               move",
        "  1     sign_present@c5    attention",
        "  2     sign_red@c4        slow_down",
        "  3     sign_hexagonal@c3  prepare_to_stop",
        "  4     stop_sign@c2       prepare_to_stop",
        "  5     stop_sign@c1       prepare_to_stop",
        "  6     stop_sign@c0       stop",
        f"  broken at step 6: rule never_brake_at_the_line: X(stop_sign@0) -> X(!stop) "
        f"({CONTRA}:42)"]
    trace = tmp_path / "stop_sign_contradiction.incremental.counterplay.yaml"
    played = CliRunner().invoke(main, ["play", "specs/stop_sign.yaml", "--inputs", str(trace)])
    assert played.exit_code == 0, played.output
    assert played.stdout.splitlines()[-1].split() == ["6", "stop_sign@c0", "stop"]
    other = CliRunner().invoke(main, ["explain", CONTRA, "--against", "specs/work_zone.yaml"])
    assert other.exit_code == 2
    assert other.stderr == (f"Error: specs/work_zone.yaml: its variables differ from those of "
                            f"{CONTRA}; --against needs a spec over the same variables and "
                            "ranges\n")


def test_synth_json_reports_the_certificate(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", CONTRA, "--json", "--out", str(tmp_path)])
    assert r.exit_code == 1
    d = json.loads(r.stdout)
    assert d["realizable"] is False and d["certified"] is True
    assert d["counterstrategy"] == str(
        tmp_path / "stop_sign_contradiction.incremental.counterstrategy.json")
    assert d["explanation"]["counter_play"]["weakened_by"] == "sys_safety.prepare_for_hexagon"
    assert {"certificate", "certificate_check"} <= set(d["seconds"])
    none = CliRunner().invoke(main, ["synth", CONTRA, "--json", "--no-verify", "--out",
                                     str(tmp_path / "nv")])
    assert json.loads(none.stdout)["certified"] is None
    assert not (tmp_path / "nv" / "stop_sign_contradiction.incremental.counterstrategy.json"
                ).exists()
