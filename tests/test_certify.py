"""Certified unrealizability: counter-strategies verify, damaged ones are rejected."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import SPECS, UNREALIZABLE
from incsym.certify import store
from incsym.certify.counter import MEMORY, CounterStrategy, counter_strategy, declare_memory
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
    assert rep.checks == {"support": True, "init": True, "env_safety": False}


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
def test_the_environment_playing_at_random_fails_on_every_shipped_realizable_spec(
        path: Path) -> None:
    game = build_game(translate(load_spec(path)))
    aut = game.aut
    aut.declare_variables(_ck=(0, 1))
    start = aut.init["env"] & aut.add_expr("_ck = 0")
    keep = aut.add_expr("_ck' = _ck")
    rep = check_counter(game, start, aut.action["env"], keep, ["_ck"])
    assert not rep.ok and rep.failure is not None
    assert rep.failure.check in ("env_goals", "sys_goals")


# --- forged certificates for a realizable spec: the environment must not read ahead -----
REAL = "ENV: x;\nSYS: y;\nSYSTRANS: [] (y' <-> x');\nSYSGOAL: []<>True;\n"


def _forged(tmp_path: Path, init: str, move: str, update: str, text: str = REAL,
            gr1c_init: str | None = None) -> tuple[Path, Path]:
    """A certificate with the given relations (x, y: the file's variables), saved as synth does."""
    spec = tmp_path / "real.spc"
    spec.write_text(text)
    gr1 = load_gr1(spec, gr1c_init=gr1c_init)
    game = build_game(gr1)
    aut = game.aut
    memory = {"_ck": (1, 2)}
    declare_memory(aut, memory)
    names = {gr1.label(v): v for v in gr1.variables}

    def expr(e: str) -> Any:
        for label, v in names.items():
            e = e.replace(f"{{{label}}}", v)
        return aut.add_expr(e)

    cs = CounterStrategy(game, expr(init), expr(move), expr(update), memory)
    store.save(cs, store.counter_path(tmp_path, gr1))
    return spec, store.counter_path(tmp_path, gr1)


@pytest.mark.parametrize(("init", "move", "update", "message"), [
    ("_ck = 1", "{x}' <=> ~ {y}'", "_ck' = 1",
     "the relation move reads y', which the environment cannot know when it chooses; move may "
     "read only the current state, the memory and its next perception (x, y, _ck, x')"),
    ("_ck = 1", "{x}' <=> (_ck' = 2)", "(_ck' = 2) <=> ~ {y}'",
     "the relation move reads _ck', which the environment cannot know when it chooses; move "
     "may read only the current state, the memory and its next perception (x, y, _ck, x')"),
    ("(_ck = 1) /\\ ({y}' <=> ~ {x}')", "TRUE", "_ck' = 1",
     "the relation init reads x', y', which the environment cannot know when it chooses; init "
     "may read only the initial perception and the memory (x, _ck)"),
    ("(_ck = 1) /\\ {y}", "TRUE", "_ck' = 1",
     "the relation init reads y, which the environment cannot know when it chooses; init may "
     "read only the initial perception and the memory (x, _ck)"),
])
def test_a_certificate_that_reads_ahead_is_refused(tmp_path: Path, init: str, move: str,
                                                   update: str, message: str) -> None:
    spec, saved = _forged(tmp_path, init, move, update)
    r = CliRunner().invoke(main, ["verify", str(spec), "--counter", "--out", str(tmp_path)])
    assert r.exit_code == 1, r.output
    assert r.stdout.splitlines() == [
        "support         FAILED", "reachable       0 closed-loop states",
        *[line for line in r.stdout.splitlines() if line.startswith("time ")],
        f"counterexample  support: {message}"]
    assert r.stderr == (f"Error: {saved}: the counter-strategy does not defeat every controller "
                        f"of {spec}\n")


def test_under_all_init_the_initial_choice_may_read_the_system_variables(tmp_path: Path) -> None:
    # realizable under ALL_INIT: every initial state has a winning answer; the forged
    # certificate picks one, passes `support` and `init`, and then fails on the goals
    text = "ENV: x;\nSYS: y;\nSYSINIT: y;\nSYSGOAL: []<>y;\n"
    spec, _ = _forged(tmp_path, "(_ck = 1) /\\ {y}", "TRUE", "_ck' = 1", text, "ALL_INIT")
    r = CliRunner().invoke(main, ["verify", str(spec), "--counter", "--gr1c-init", "ALL_INIT",
                                  "--out", str(tmp_path)])
    assert r.exit_code == 1, r.output
    lines = r.stdout.splitlines()
    assert lines[:6] == ["support         ok", "init            ok", "env_safety      ok",
                         "env_moves       ok", "memory          ok", "env_goals       ok"]
    assert lines[6] == "sys_goals       FAILED"


# --- no legal strategy of any kind passes on a realizable spec --------------------------
REALIZABLE_SMALL = [
    ("real.spc", REAL, None),
    ("goals.spc", "ENV: x;\nSYS: y;\nENVGOAL: []<> x;\nSYSTRANS: [] (y' <-> x');\n"
                  "SYSGOAL: []<> (y & x);\n", None),
    ("ints.spc", "ENV: x [0,2];\nSYS: y [0,2];\nENVTRANS: [] (x' != 1);\n"
                 "SYSTRANS: [] (y' = 0 | y' = 2);\nSYSGOAL: []<> (y = 2) & []<> (y = 0);\n",
     None),
    ("all.spc", "ENV: x;\nSYS: y;\nENVINIT: x;\nSYSINIT: !y | x;\nSYSGOAL: []<> (y <-> x);\n",
     "ALL_INIT"),
    ("step.slugsin", "[INPUT]\na\n[OUTPUT]\nb\n[ENV_LIVENESS]\na\n[SYS_TRANS]\n| b' ! b\n"
                     "[SYS_LIVENESS]\n& b' a'\n", None),
]
_GAMES: dict[str, Any] = {}


def _small_game(name: str, text: str, init: str | None, tmp: Path) -> Any:
    if name not in _GAMES:
        spec = tmp / name
        spec.write_text(text)
        gr1 = load_gr1(spec, gr1c_init=init)
        assert counter_strategy_or_none(gr1) is None  # realizable
        game = build_game(gr1)
        declare_memory(game.aut, {"_m": (0, 1)})
        _GAMES[name] = game
    return _GAMES[name]


def counter_strategy_or_none(gr1: Any) -> Any:
    from incsym.errors import IncsymError

    try:
        return counter_strategy(gr1)
    except IncsymError:
        return None


def _relation(aut: Any, names: list[str], table: int) -> Any:
    """The function over the bits of `names` whose truth table is the integer `table`."""
    bits = [b for n in names for b in (aut.vars[n]["bitnames"]
                                        if aut.vars[n]["type"] == "int" else [n])]
    u = aut.false
    for k in range(1 << len(bits)):
        if (table >> k) & 1:
            cube = aut.true
            for i, b in enumerate(bits):
                cube &= aut.bdd.var(b) if (k >> i) & 1 else ~aut.bdd.var(b)
            u |= cube
    return u


@settings(max_examples=120, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(spec=st.sampled_from(REALIZABLE_SMALL), tables=st.tuples(
    st.integers(0, (1 << 64) - 1), st.integers(0, (1 << 512) - 1),
    st.integers(0, (1 << 2048) - 1)))
def test_no_legal_strategy_passes_on_a_small_realizable_spec(
        spec: tuple[str, str, str | None], tables: tuple[int, int, int],
        tmp_path_factory: pytest.TempPathFactory) -> None:
    """Random environment strategies, made legal, are all refused by a goal check.

    Each relation is a random function over exactly the variables it may read, made
    legal: initial choices within what the rule allows (or one such choice), moves within
    the environment's safety (every legal perception where the random move has none),
    and a memory update for every step. The checker must still refuse each one: a
    realizable spec has a controller that beats every environment strategy.
    """
    name, text, init = spec
    game = _small_game(name, text, init, tmp_path_factory.mktemp("small"))
    gr1, aut = game.gr1, game.aut
    env, sys = list(gr1.env_vars), list(gr1.sys_vars)
    primed = [f"{v}'" for v in [*env, *sys, "_m"]]
    all_init = gr1.init_rule == "gr1c_all_init"
    allowed = aut.init["env"] & (aut.init["sys"] if all_init else aut.true)
    if gr1.init_rule == "gr1c":
        allowed &= aut.exist(sys, aut.init["sys"])
    init_u = _relation(aut, [*env, *(sys if all_init else []), "_m"], tables[0]) & allowed
    if init_u == aut.false:
        init_u = allowed & aut.add_expr("_m = 0")
    env_p = [f"{v}'" for v in env]
    move = _relation(aut, [*env, *sys, "_m", *env_p], tables[1]) & aut.action["env"]
    move |= aut.action["env"] & ~aut.exist(env_p, move)
    update = _relation(aut, [*env, *sys, "_m", *primed], tables[2])
    update |= ~aut.exist(["_m'"], update)
    rep = check_counter(game, init_u, move, update, ["_m"])
    assert not rep.ok and rep.failure is not None
    assert rep.failure.check in ("env_goals", "sys_goals"), rep.failure
    assert all(rep.checks[c] for c in ("support", "init", "env_safety", "env_moves", "memory"))


def test_synth_saves_the_certificate_and_verify_counter_checks_it(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", CONTRA, "--out", str(tmp_path)])
    assert r.exit_code == 1
    saved = tmp_path / "stop_sign_contradiction.incremental.counterstrategy.json"
    assert f"saved       {saved}" in r.stdout.splitlines()
    assert ("certified   yes (independent check of the environment's counter-strategy: support, "
            "init, env safety, moves, memory, env goals, sys goals)") in r.stdout.splitlines()
    header = json.loads(saved.read_text())
    assert header["format"] == "incsym-counterstrategy/2"
    assert header["gr1_sha256"] == translate(load_spec(CONTRA)).digest()
    assert header["bdd_file"] == "stop_sign_contradiction.incremental.counterstrategy.bdd.json"
    v = CliRunner().invoke(main, ["verify", CONTRA, "--counter", "--out", str(tmp_path)])
    assert v.exit_code == 0, v.output
    lines = v.stdout.splitlines()
    assert lines[:7] == [f"{c:<16}ok" for c in CHECKS]
    assert lines[-1] == f"certified       {saved}: {CONTRA} is unrealizable (incremental)"


def test_verify_counter_refuses_damaged_and_foreign_certificates(tmp_path: Path) -> None:
    CliRunner().invoke(main, ["synth", CONTRA, "--out", str(tmp_path)])
    saved = tmp_path / "stop_sign_contradiction.incremental.counterstrategy.json"
    table = saved.with_suffix(".bdd.json")
    wrong = CliRunner().invoke(main, ["verify", CONTRA, "--counter", "--baseline", "--controller",
                                      str(saved)])
    assert wrong.exit_code == 2
    assert wrong.stderr == (f"Error: {saved}: was computed for a different spec or variant "
                            "(stop_sign_contradiction, incremental); run `incsym synth "
                            f"{CONTRA} --baseline --out {tmp_path}` again\n")
    table.write_text(table.read_text().replace('"roots":{', '"roots": {'))
    r = CliRunner().invoke(main, ["verify", CONTRA, "--counter", "--out", str(tmp_path)])
    assert r.exit_code == 2
    assert r.stderr == (f"Error: {saved}: the node table {table.name} does not match its hash "
                        f"in the header; run `incsym synth {CONTRA} --out {tmp_path}` again\n")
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
    played = CliRunner().invoke(main, ["play", "specs/stop_sign.yaml", "--trace", str(trace)])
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
    (d,) = json.loads(r.stdout)["results"]
    assert d["realizable"] is False and d["certified"] is True
    assert d["counterstrategy"] == str(
        tmp_path / "stop_sign_contradiction.incremental.counterstrategy.json")
    assert d["explanation"]["counter_play"]["weakened_by"] == "sys_safety.prepare_for_hexagon"
    assert {"certificate", "certificate_check"} <= set(d["seconds"])
    none = CliRunner().invoke(main, ["synth", CONTRA, "--json", "--no-verify", "--out",
                                     str(tmp_path / "nv")])
    (unchecked,) = json.loads(none.stdout)["results"]
    assert unchecked["certified"] is None and "certificate_check" not in unchecked["seconds"]
    assert unchecked["counterstrategy"] == str(
        tmp_path / "nv" / "stop_sign_contradiction.incremental.counterstrategy.json")


def test_no_verify_skips_only_the_check_and_says_so(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", CONTRA, "--no-verify", "--out", str(tmp_path)])
    assert r.exit_code == 1
    lines = r.stdout.splitlines()
    assert (f"certified   not checked (--no-verify; `incsym verify {CONTRA} --counter --out "
            f"{tmp_path}` checks the saved counter-strategy)") in lines
    assert ("counter-play: the environment's counter-strategy (not checked: --no-verify), "
            "answering the controller of the spec without sys_safety.prepare_for_hexagon:"
            ) in lines
    assert not any("certified counter-strategy" in line for line in lines)
    trace = tmp_path / "stop_sign_contradiction.incremental.counterplay.yaml"
    assert "the environment's counter-strategy (not checked: --no-verify) chose against" in \
        yaml.safe_load(trace.read_text())["description"]
    v = CliRunner().invoke(main, ["verify", CONTRA, "--counter", "--out", str(tmp_path)])
    assert v.exit_code == 0, v.output  # the saved, unchecked certificate: checked now


def test_an_empty_all_init_lists_only_the_checks_that_ran(tmp_path: Path) -> None:
    spec = tmp_path / "e.spc"
    spec.write_text("ENV: x;\nSYS: y;\nENVINIT: x;\nSYSINIT: !x;\n")
    r = CliRunner().invoke(main, ["synth", str(spec), "--gr1c-init", "ALL_INIT", "--out",
                                  str(tmp_path)])
    assert r.exit_code == 1
    assert ("certified   yes (independent check of the environment's counter-strategy: "
            "support, init; no state satisfies both initial conditions (gr1c's ALL_INIT then "
            "fails))") in r.stdout.splitlines()
    v = CliRunner().invoke(main, ["verify", str(spec), "--gr1c-init", "ALL_INIT", "--counter",
                                  "--out", str(tmp_path)])
    assert v.exit_code == 0
    assert v.stdout.splitlines()[:3] == [
        "support         ok", "init            ok",
        "note            no state satisfies both initial conditions (gr1c's ALL_INIT then "
        "fails)"]


PARTWIN = ("ENV: x ze;\nSYS: y zs;\n\nENVINIT: x & !ze;\n"
           "ENVTRANS: [] (zs -> ze') & []((!ze & !zs) -> !ze');\nENVGOAL: []<>x;\n\n"
           "SYSINIT: y;\nSYSTRANS:;\nSYSGOAL: []<>y&x & []<>!y & []<> !ze;\n")  # gr1c's


def test_explain_against_reads_spec2_as_spec_and_a_controller_that_cannot_start_loses(
        tmp_path: Path) -> None:
    # gr1c's trivial_partwin under ALL_INIT: the start x ze y zs = 1011 loses
    spec = tmp_path / "partwin.txt"
    spec.write_text(PARTWIN)
    same = CliRunner().invoke(main, ["explain", str(spec), "--from", "gr1c", "--gr1c-init",
                                     "ALL_INIT", "--against", str(spec), "--out",
                                     str(tmp_path)])
    assert same.exit_code == 1 and "Traceback" not in same.output
    # SPEC2 is read with --from gr1c and ALL_INIT too, where it is unrealizable
    assert same.stderr == f"Error: {spec}: unrealizable (gr1c_all_init)\n"
    other = tmp_path / "starts_at_1010.txt"
    other.write_text(PARTWIN.replace("SYSINIT: y;", "SYSINIT: y & !zs;"))
    r = CliRunner().invoke(main, ["explain", str(spec), "--from", "gr1c", "--gr1c-init",
                                  "ALL_INIT", "--against", str(other), "--out", str(tmp_path)])
    assert r.exit_code == 1, r.output
    out = r.stdout.splitlines()
    i = out.index("counter-play: the environment's certified counter-strategy, answering the "
                  f"controller of {other}:")
    assert out[i + 1:i + 4] == [
        "  step  env  sys", "  0     x    y zs",
        "  broken at step 0: the controller cannot start in {x=1, ze=0, y=1, zs=1}, a state "
        "of ENVINIT & SYSINIT (gr1c's ALL_INIT asks it to start in each)"]
    assert r.stderr == f"Error: {spec}: unrealizable (gr1c_all_init)\n"


def test_explain_against_a_controller_without_an_initial_answer(tmp_path: Path) -> None:
    # SPEC2 assumes !x initially; the certificate of SPEC starts with x
    spec = tmp_path / "un.spc"
    spec.write_text("ENV: x;\nSYS: y;\nSYSTRANS: [] (y' <-> !x');\nSYSGOAL: []<> y & []<> !y;\n"
                    "ENVINIT: x;\n")
    other = tmp_path / "other.spc"
    other.write_text("ENV: x;\nSYS: y;\nENVINIT: !x;\n")
    r = CliRunner().invoke(main, ["explain", str(spec), "--against", str(other), "--out",
                                  str(tmp_path)])
    assert r.exit_code == 1, r.output
    out = r.stdout.splitlines()
    i = next(k for k, line in enumerate(out) if line.startswith("counter-play:"))
    assert out[i + 1:i + 4] == [
        "  step  env  sys", "  0     x    (no answer)",
        "  broken at step 0: the controller has no initial answer: initial perception {x=1} "
        f"violates the environment assumption ENVINIT#1: !x ({other}:3)"]

