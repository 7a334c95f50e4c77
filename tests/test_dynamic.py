"""A world that changes (issue 18): dynamic levels, their formulas, fairness, the simulator.

The translation is checked against an independent transcription of
docs/semantics.md, section 3.1 (`_documented`), state by state; fairness
against the environment's Büchi fixpoint; the simulator against the spec's
assumptions and against its own memo-free runs.
"""

from __future__ import annotations

import itertools
import random
from pathlib import Path
from typing import Any

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from incsym.cli import main
from incsym.model import load_spec, load_spec_text
from incsym.model.spec import Spec
from incsym.scenario import load_scenario
from incsym.scenario.dynamics import MarkovTrajectory, PhaseTrajectory
from incsym.sim.compare import controller_for, results_json, run_event, trials_csv
from incsym.sim.simulate import Simulator, draw_worlds, run_trials
from incsym.symbolic.compiled import Compiled
from incsym.synth import vacuity
from incsym.synth.controller import synthesize
from incsym.synth.fairness import candidates, missing_fairness
from incsym.synth.game import build_game
from incsym.translate import translate
from incsym.translate.dynamic import next_dwell
from incsym.translate.gr1 import admissible, may_appear

EXAMPLES = ["pedestrian_crossing", "traffic_light_cycle", "railway_crossing"]
LIGHT = Path("specs/traffic_light_cycle.yaml")


# --- an independent transcription of section 3.1 ----------------------------------------
def _documented(spec: Spec, variant: str, slot: str, now: tuple[int, int, int], still: bool,
                nxt: tuple[int, int, int]) -> bool:
    """Whether env_safety allows (k, c, h) -> (k', c', h') of `slot` (one tree, no rules),
    as docs/semantics.md states it (P1, P3-P7 and D1, D4-D6)."""
    tree = spec.trees[0]
    dyn = tree.dynamic
    assert dyn is not None
    k, c, h = now
    k2, c2, h2 = nxt
    cells = spec.layout.cells_within(spec.perception.horizon)
    nodes = ("none", *tree.nodes)
    mem = {tree.index[m] for m in dyn.members}
    top = dyn.dwell - 1
    if not (0 <= k2 < len(nodes) and 0 <= c2 <= len(cells) and 0 <= h2 <= top):
        return False
    if (c2 == 0) != (k2 == 0):  # P1
        return False
    if c2:  # P7
        adm = admissible(spec, tree, variant, spec.layout.distance[cells[c2 - 1]])  # type: ignore[arg-type]
        if nodes[k2] not in adm:
            return False
    name = nodes[k] if k else None
    nxt_of = {tree.index[b] for b in dyn.next(name)} if name in dyn.members else set()
    leave = {n for a in dyn.members if dyn.gone(a) for n in tree.ancestors(a)}
    if still:
        stays = c2 == c and (k2 == k or k2 in nxt_of)
        if not (stays or (name in leave and c2 == 0 and k2 == 0)):
            return False
    else:
        if c == 0:  # P4
            ok = k2 == 0 or any(c2 == i + 1 and nodes[k2] in admissible(
                spec, tree, variant, spec.layout.distance[cell]) and may_appear(  # type: ignore[arg-type]
                spec, tree, variant, cell, nodes[k2]) for i, cell in enumerate(cells))  # type: ignore[arg-type]
            if not ok:
                return False
        else:
            cell = cells[c - 1]
            if cell == spec.layout.target:  # P5t
                if c2 != 0:
                    return False
            else:  # P5, with leaving
                succ = {cells.index(s) + 1 for s in spec.layout.successors(cell) if s in cells}
                if c2 not in succ and not (c2 == 0 and name in leave):
                    return False
        if c2 != 0 and k != 0:  # P6, with changes
            lo, hi = tree.subtree(nodes[k])
            if not (lo <= k2 <= hi or k2 in nxt_of):
                return False
    if dyn.dwell > 1:  # D4-D6
        if k2 not in mem and h2 != 0:
            return False
        change = k in mem and k2 in nxt_of
        if change and (h != top or h2 != 0):
            return False
        if k in mem and k2 == k and h2 != min(h + 1, top):
            return False
    return True


@st.composite
def dynamic_specs(draw: Any, tiny: bool = False) -> str:
    """A one-tree spec with a dynamic level (sibling leaves, random changes)."""
    n = draw(st.integers(2, 2 if tiny else 3))
    members = [f"b{i}" for i in range(n)]
    deep = not tiny and draw(st.booleans())
    children: dict[str, list[str]] = ({"a": ["p", "q"], "p": members} if deep else
                                      {"a": members})
    pairs = [(x, y) for x in members for y in [*members, "none"] if x != y]
    chosen = draw(st.lists(st.sampled_from(pairs), min_size=1, max_size=4, unique=True))
    changes = [f"{x} -> {y}" for x, y in chosen]
    dyn: dict[str, Any] = {"symbols": members, "changes": changes}
    dwell = draw(st.sampled_from([1, 2] if tiny else [1, 2, 3]))
    if dwell > 1:
        dyn["dwell"] = dwell
    horizon = draw(st.integers(1, 2))
    depth = 2 if deep else 1
    res = {horizon: 0, 0: depth}
    if not tiny and draw(st.booleans()):
        res = {horizon: 0, max(0, horizon - 1): depth}
    sym = st.sampled_from(["a", *members])
    templates = [
        lambda s: f"halt & X({s}@0) -> X(halt)",
        lambda s: f"X({s}) -> X(go)",
        lambda s: f"X({s}@0) & !{s} -> X(halt)",
        lambda s: f"X(halt) -> !{s}",
    ]
    rules = [{"name": f"r{i}", "formula": draw(st.sampled_from(templates))(draw(sym))}
             for i in range(draw(st.integers(0, 2)))]
    doc: dict[str, Any] = {
        "name": "dyn",
        "trees": [{"name": "obj", "root": "a", "children": children, "dynamic": dyn}],
        "perception": {"horizon": horizon, "resolution": res},
        "actions": {"names": ["go", "halt"], "exclusive": "exactly_one", "stationary": "halt"},
        "rules": {"sys_safety": rules,
                  "sys_prog": [{"name": "progress", "formula": draw(st.sampled_from(
                      ["go", "!a", "go | halt"]))}]},
    }
    spec = load_spec_text(yaml.safe_dump(doc, sort_keys=False), "<dyn>")
    tree = spec.trees[0]
    assert tree.dynamic is not None
    options = candidates(tree.dynamic)
    if options and draw(st.booleans()):
        dyn["eventually"] = ["none" if b is None else b for b in draw(st.sampled_from(options))]
    return yaml.safe_dump(doc, sort_keys=False)


def _check_relation(text: str, variant: str) -> None:
    spec = load_spec_text(text, "<dyn>")
    gr1 = translate(spec, variant)  # type: ignore[arg-type]
    game = build_game(gr1)
    slot = spec.trees[0].slots()[0]
    dwell = spec.trees[0].dwell_var(slot)
    env = [slot, f"{slot}_cell", *([dwell] if dwell else [])]
    assert gr1.env_vars == env
    halt = spec.actions.stationary_text  # one action; the first other one moves the car
    acts = list(gr1.sys_vars)
    go = next(a for a in acts if a != halt)
    rel = Compiled(game.space, game.aut.action["env"], [*env, *acts, *(f"{v}'" for v in env)])
    top = gr1.variables[dwell].hi if dwell else 0
    kmax, cmax = gr1.variables[slot].hi, gr1.variables[f"{slot}_cell"].hi
    # every value the bits can hold, beyond the domains too
    ks, cs = range(2 ** max(1, kmax.bit_length())), range(2 ** max(1, cmax.bit_length()))
    hs = range(2 ** max(1, top.bit_length())) if dwell else range(1)
    for k, c, h in itertools.product(ks, cs, hs):
        if k > kmax or c > cmax or h > top:
            continue  # a state beyond the domains: env_init and env_safety exclude it
        for still in (False, True):
            for k2, c2, h2 in itertools.product(ks, cs, hs):
                on = halt if still else go
                vec = [k, c, *([h] if dwell else []), *(int(a == on) for a in acts),
                       k2, c2, *([h2] if dwell else [])]
                want = _documented(spec, variant, slot, (k, c, h), still, (k2, c2, h2))
                assert rel(vec) == want, (text, variant, (k, c, h), still, (k2, c2, h2))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dynamic_specs(), st.sampled_from(["incremental", "baseline"]))
def test_env_safety_is_the_documented_relation(text: str, variant: str) -> None:
    _check_relation(text, variant)


@pytest.mark.slow
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dynamic_specs(), st.sampled_from(["incremental", "baseline"]))
def test_env_safety_is_the_documented_relation_many(text: str, variant: str) -> None:
    _check_relation(text, variant)


def test_the_light_cycle_relation_state_by_state() -> None:
    """The shipped light, outside any generator: every transition of section 3.1."""
    spec = load_spec(LIGHT)
    doc = yaml.safe_load(LIGHT.read_text())
    doc["rules"] = {}
    _check_relation(yaml.safe_dump(doc), "incremental")
    assert spec.trees[0].dynamic is not None


def _fairness_is_always_met(text: str) -> None:
    """Every state the environment can reach, against any system, wins D2 for it."""
    spec = load_spec_text(text, "<dyn>")
    gr1 = translate(spec)
    game = build_game(gr1)
    goals = [u for t, u in game.conjuncts
             if t.part == "env_prog" and t.origin.kind == "dynamic"]
    if not goals:
        return
    sp = game.space
    env, sys = list(gr1.env_vars), list(gr1.sys_vars)
    reach = vacuity.reachable(game, game.aut.init["env"], game.aut.action["env"], env + sys)
    epre = vacuity._EPre(game, sp.true, env + sys, [f"{a}'" for a in sys], reach)
    win = vacuity._env_buchi(game, goals, epre, reach)
    assert reach & ~win == sp.false, text


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dynamic_specs())
def test_the_environment_can_always_keep_the_fairness(text: str) -> None:
    _fairness_is_always_met(text)


@pytest.mark.parametrize("name", EXAMPLES)
def test_the_examples_fairness_is_always_met(name: str) -> None:
    _fairness_is_always_met(Path(f"specs/{name}.yaml").read_text())


# --- the model -----------------------------------------------------------------------------
def test_level_and_symbols_declare_the_same_members() -> None:
    text = LIGHT.read_text()
    by_level = load_spec_text(text, "<l>").trees[0].dynamic
    by_symbols = load_spec_text(text.replace(
        "level: light_color", "symbols: [red_light, yellow_light, green_light]"), "<s>"
    ).trees[0].dynamic
    assert by_level is not None and by_symbols is not None
    assert by_level.members == by_symbols.members == ("red_light", "yellow_light", "green_light")
    assert by_level.changes == by_symbols.changes == (
        ("red_light", "green_light"), ("green_light", "yellow_light"),
        ("yellow_light", "red_light"))
    assert by_level.next("red_light") == ("green_light",) and not by_level.gone("red_light")


def test_a_static_spec_translates_as_before() -> None:
    """No `dynamic`: P3 and P6 read as section 3 states them (the goldens check every text)."""
    gr1 = translate(load_spec("specs/stop_sign.yaml"))
    assert not any(t.origin.kind == "dynamic" for t in gr1.formulas)
    assert gr1.env_vars == ["sign", "sign_cell"]


def test_dwell_counter_values() -> None:
    dyn = load_spec("specs/railway_crossing.yaml").trees[0].dynamic
    assert dyn is not None and dyn.dwell == 3
    idx = load_spec("specs/railway_crossing.yaml").trees[0].index
    up, down = idx["barriers_up"], idx["barriers_down"]
    assert next_dwell(dyn, idx, 0, 0, up) == 2  # entering the level: the most permissive
    assert next_dwell(dyn, idx, up, 0, up) == 1
    assert next_dwell(dyn, idx, up, 2, up) == 2
    assert next_dwell(dyn, idx, up, 2, down) == 0  # a change restarts the count
    assert next_dwell(dyn, idx, down, 1, 0) == 0  # gone
    assert next_dwell(dyn, idx, idx["level_crossing"], 0, up) == 2


# --- fairness: the missing assumption is named ------------------------------------------------
def test_a_spec_that_needs_fairness_is_told_which() -> None:
    text = Path("specs/pedestrian_crossing.yaml").read_text()
    text = text.replace("      eventually: [zebra_clear, drive_signal]\n", "")
    gr1 = translate(load_spec_text(text, "crossing.yaml"))
    assert synthesize(gr1).controller is None
    found = missing_fairness(gr1)
    assert found is not None and found.kind == "missing_fairness"
    assert found.message == (
        "the world may keep crossing at person_on_crosswalk or walk_signal for ever; the spec "
        "is realizable with the fairness assumption eventually: [zebra_clear, drive_signal] on "
        'the dynamic level state of tree "crossing": add it to trees[0].dynamic')
    assert found.origins == ("dynamic crossing: level state (crossing.yaml:19)",)


def test_no_finding_where_fairness_does_not_help() -> None:
    text = LIGHT.read_text().replace("      eventually: green_light\n", "").replace(
        'formula: "X(!may_stop) -> X(proceed)"', 'formula: "X(!may_stop) -> X(stop)"')
    gr1 = translate(load_spec_text(text, "light.yaml"))
    assert synthesize(gr1).controller is None
    assert missing_fairness(gr1) is None
    # and none for a spec whose levels all have fairness
    assert missing_fairness(translate(load_spec(LIGHT))) is None


def test_synth_prints_the_finding(tmp_path: Path) -> None:
    spec = tmp_path / "light.yaml"
    spec.write_text(LIGHT.read_text().replace("      eventually: green_light\n", ""))
    r = CliRunner().invoke(main, ["synth", str(spec), "--out", str(tmp_path / "out")])
    assert r.exit_code == 1
    line = next(x for x in r.stdout.splitlines() if x.startswith("vacuity"))
    assert line == (
        "vacuity     error: the world may keep light at red_light or yellow_light for ever; the "
        "spec is realizable with the fairness assumption eventually: green_light on the dynamic "
        'level light_color of tree "light": add it to trees[0].dynamic [dynamic light: level '
        f"light_color ({spec}:18)]")


# --- the shipped examples ---------------------------------------------------------------------
PLAYS = {
    "pedestrian_crossing": ("pedestrian_crossing_wait", ["stop"] * 3, "proceed"),
    "traffic_light_cycle": ("traffic_light_cycle_red", ["stop"] * 4, "proceed"),
    "railway_crossing": ("railway_crossing_train", ["stop"] * 4, "proceed"),
}


@pytest.mark.parametrize("name", EXAMPLES)
def test_play_waits_and_then_goes(name: str) -> None:
    trace, waits, then = PLAYS[name]
    r = CliRunner().invoke(main, ["play", f"specs/{name}.yaml", "--trace",
                                  f"specs/traces/{trace}.yaml", "--json"])
    assert r.exit_code == 0, r.output
    import json

    steps = json.loads(r.stdout)["steps"]
    acts = [s["actions"][0] for s in steps]
    first = acts.index("stop")
    assert acts[first:first + len(waits)] == waits
    assert acts[first + len(waits)] == then
    # the car stood still: the object stayed in its cell while the world changed
    cells = [next(iter(s["perception"].values())).partition("@")[2] for s in steps]
    assert len(set(cells[first:first + len(waits) + 1])) == 1


# --- the simulator ----------------------------------------------------------------------------
SCENARIOS = [Path(f"scenarios/{n}.yaml") for n in EXAMPLES]


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_memo_and_plain_runs_agree(path: Path) -> None:
    sc = load_scenario(path, trials=40)
    worlds = draw_worlds(sc)
    out = {}
    for memo in (False, True):
        sims = {v: Simulator(sc, controller_for(sc, v), memo=memo)
                for v in ("baseline", "incremental")}
        out[memo] = run_trials(sims, draw_worlds(sc) if memo else worlds, keep_steps=True)
    assert out[False] == out[True]


def test_both_cars_see_one_world_that_changes() -> None:
    sc = load_scenario("scenarios/traffic_light_cycle.yaml", trials=60)
    e = run_event(sc, keep_steps=True)
    assert any(t.waited > 0 for t in e.trials["incremental"])
    for w, a, b in zip(e.worlds, e.trials["baseline"], e.trials["incremental"], strict=True):
        traj = w.dynamic["light"]
        assert isinstance(traj, PhaseTrajectory) or w.truth["light"] == "unsignalized"
        # what either car saw at the line is the world's state at that step
        for trial in (a, b):
            for t, step in enumerate(trial.steps):
                seen = step["perception"]["light"]
                if seen.endswith("@c0"):
                    assert seen == f"{w.leaf('light', t)}@c0"
        assert a.waited == b.waited  # same arrival, same light: the same wait


def test_phase_offsets_follow_the_ground_truth() -> None:
    sc = load_scenario("scenarios/traffic_light_cycle.yaml", trials=2000)
    worlds = draw_worlds(sc)
    starts = [w.leaf("light", 0) for w in worlds]
    share = {x: starts.count(x) / len(starts) for x in set(starts)}
    assert abs(share["red_light"] - 0.45) < 0.04 and abs(share["green_light"] - 0.40) < 0.04
    offsets = {w.dynamic["light"].offset for w in worlds  # type: ignore[attr-defined]
               if w.truth["light"] == "red_light"}
    assert offsets == set(range(9))  # uniform among the red steps of the cycle


def test_markov_chains_respect_rows_and_dwell() -> None:
    sc = load_scenario("scenarios/railway_crossing.yaml")
    chain = sc.dynamics["train"]
    traj = MarkovTrajectory(chain, "train_approaching", 5)
    path = [traj.at(t) for t in range(400)]
    assert "absent" in path
    gone = path.index("absent")
    assert set(path[gone:]) == {"absent"}  # once gone, gone
    # a dwell: the phases of the barriers hold at least 3 steps, a chain too
    text = Path("scenarios/railway_crossing.yaml").read_text()
    sc3 = load_scenario("scenarios/railway_crossing.yaml")
    assert sc3.spec.trees[0].dynamic is not None and sc3.spec.trees[0].dynamic.dwell == 3
    from incsym.scenario.dynamics import Markov

    fast = Markov({"barriers_up": (("barriers_down", 1.0),),
                   "barriers_down": (("barriers_up", 1.0),)}, 3, sc3.dynamics["crossing"].loc)
    seq = [MarkovTrajectory(fast, "barriers_up", 1).at(t) for t in range(20)]
    runs = [len(list(g)) for _, g in itertools.groupby(seq)]
    assert runs[0] == 1 and all(n == 3 for n in runs[1:-1])  # a start may change at once
    assert "dynamics" in text


def test_the_same_seed_gives_the_same_trajectories() -> None:
    sc = load_scenario("scenarios/pedestrian_crossing.yaml", trials=30)
    a = [[w.leaf("crossing", t) for t in range(30)] for w in draw_worlds(sc)]
    b = [[w.leaf("crossing", t) for t in range(30)] for w in draw_worlds(sc)]
    assert a == b
    assert len({tuple(x) for x in a}) > 5
    rng = random.Random(1)
    assert rng.random() == random.Random(1).random()


def test_results_carry_the_wait_only_for_a_world_that_changes(tmp_path: Path) -> None:
    sc = load_scenario("scenarios/traffic_light_cycle.yaml", trials=30)
    e = run_event(sc)
    import json

    data = json.loads(results_json([e], None, None))["events"][0]
    inc = data["systems"]["incremental"]
    assert inc["wait"] == [t.waited for t in e.trials["incremental"]]
    assert inc["max_wait"] == max(inc["wait"]) and data["wait_range"][0] == 0
    assert trials_csv([e]).splitlines()[0].endswith(",chosen,waited")
    static = run_event(load_scenario("scenarios/yield_sign.yaml", trials=5))
    sdata = json.loads(results_json([static], None, None))["events"][0]
    assert "wait_range" not in sdata and "wait" not in sdata["systems"]["incremental"]
    assert trials_csv([static]).splitlines()[0].endswith(",chosen")


# --- D1-D6 on concrete traces: `play` refuses what section 3.1 forbids ---------------------------
_LIGHT_TO_C0 = ["{}", "{light: intersection@c4}", "{light: traffic_light@c3}",
                "{light: red_light@c2}", "{light: red_light@c1}", "{light: red_light@c0}"]
_BARRIERS_TO_C0 = ["{}", "{crossing: level_crossing@c4}",
                   "{crossing: level_crossing@c3, train: train_near@c3}",
                   "{crossing: barriers_down@c2, train: train_near@c2}",
                   "{crossing: barriers_down@c1, train: train_approaching@c1}",
                   "{crossing: barriers_down@c0, train: train_approaching@c0}"]
REFUSED = [
    ("traffic_light_cycle", [*_LIGHT_TO_C0, "{light: yellow_light@c0}"],
     "step 6: perception {light=yellow_light@c0} after {light=red_light@c0, do=stop} violates "
     "the environment assumption dynamic light: standing still: red_light stays or changes to "
     "green_light (specs/traffic_light_cycle.yaml:18)"),
    ("railway_crossing", [*_BARRIERS_TO_C0,
                          "{crossing: barriers_up@c0, train: train_on_crossing@c0}",
                          "{crossing: barriers_down@c0, train: train_on_crossing@c0}"],
     "step 7: perception {crossing=barriers_down@c0, train=train_on_crossing@c0} after "
     "{crossing=barriers_up@c0, train=train_on_crossing@c0, do=stop} violates the environment "
     "assumption dynamic crossing: dwell: a change needs the state held 3 steps "
     "(specs/railway_crossing.yaml:24)"),
    ("railway_crossing", [*_BARRIERS_TO_C0[:2], "{crossing: level_crossing@c3}",
                          "{crossing: barriers_down@c2}", "{crossing: barriers_down@c1}",
                          "{crossing: barriers_down@c0}",
                          "{crossing: barriers_down@c0, train: train_on_crossing@c0}"],
     "step 6: perception {crossing=barriers_down@c0, train=train_on_crossing@c0} after "
     "{crossing=barriers_down@c0, train=none, do=stop} violates the environment assumption "
     "movement train: stationary: no new information (static knowledge) "
     "(specs/railway_crossing.yaml:41)"),
    ("pedestrian_crossing", ["{}", "{crossing: crossing_ahead@c3}",
                             "{crossing: zebra_crossing@c2}", "{crossing: zebra_clear@c1}",
                             "{crossing: person_on_crosswalk@c0}", "{}"],
     "step 5: perception {crossing=none} after {crossing=person_on_crosswalk@c0, do=stop} "
     "violates the environment assumption dynamic crossing: standing still: "
     "person_on_crosswalk stays or changes to zebra_clear (specs/pedestrian_crossing.yaml:19)"),
]


@pytest.mark.parametrize(("name", "steps", "error"), REFUSED,
                         ids=["D1_no_such_change", "D5_dwell", "P4_no_appearing_when_still",
                              "D1_a_person_does_not_vanish"])
def test_play_refuses_a_world_the_assumptions_forbid(name: str, steps: list[str], error: str,
                                                     tmp_path: Path) -> None:
    """Each trace is admissible up to its last step, which breaks exactly the named formula."""
    trace = tmp_path / "t.yaml"
    trace.write_text("steps:\n" + "".join(f"  - {s}\n" for s in steps))
    r = CliRunner().invoke(main, ["play", f"specs/{name}.yaml", "--trace", str(trace)])
    assert r.exit_code == 1 and r.stderr.splitlines() == [f"Error: {error}"], r.output
    # one step less is admissible, and the car is standing still at the line
    trace.write_text("steps:\n" + "".join(f"  - {s}\n" for s in steps[:-1]))
    r = CliRunner().invoke(main, ["play", f"specs/{name}.yaml", "--trace", str(trace)])
    assert r.exit_code == 0 and r.stdout.splitlines()[-1].endswith("stop"), r.output


def test_a_change_while_moving_shows_on_arrival(tmp_path: Path) -> None:
    """P6 with changes: a clear crosswalk may be taken by someone as the car comes closer."""
    trace = tmp_path / "t.yaml"
    trace.write_text("steps:\n  - {}\n  - {crossing: crossing_ahead@c3}\n"
                     "  - {crossing: zebra_crossing@c2}\n  - {crossing: zebra_clear@c1}\n"
                     "  - {crossing: person_on_crosswalk@c0}\n"
                     "  - {crossing: zebra_clear@c0}\n  - {}\n")
    r = CliRunner().invoke(main, ["play", "specs/pedestrian_crossing.yaml", "--trace",
                                  str(trace)])
    assert r.exit_code == 0, r.output
    acts = [line.split()[-1] for line in r.stdout.splitlines()[1:]]
    assert acts == ["proceed", "slow_gently", "slow_gently", "proceed", "stop", "proceed",
                    "proceed"]


# --- the independent re-solve: three solvers on the new assumptions -------------------------
def _three_way(text: str, variant: str) -> None:
    from incsym.synth import tulip_engine
    from incsym.synth.omega_engine import is_realizable

    gr1 = translate(load_spec_text(text, "<dyn>"), variant)  # type: ignore[arg-type]
    omega = is_realizable(gr1)
    tulip = tulip_engine.is_realizable(gr1, "omega")[0]
    gr1py = tulip_engine.is_realizable(gr1, "gr1py")[0]
    assert omega == tulip == gr1py, (omega, tulip, gr1py, text)


@pytest.mark.slow  # gr1py is explicit-state: about 3 s a spec here
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dynamic_specs(tiny=True), st.sampled_from(["incremental", "baseline"]))
def test_omega_tulip_and_gr1py_agree_on_dynamic_specs_many(text: str, variant: str) -> None:
    _three_way(text, variant)


def test_the_examples_export_and_solve_again(tmp_path: Path) -> None:
    """gr1c and slugsin exports of the new examples give the same verdict when read back."""
    from incsym.interchange import export, load_gr1

    for name in EXAMPLES:
        gr1 = translate(load_spec(f"specs/{name}.yaml"))
        for fmt, ext in (("gr1c", "spc"), ("slugsin", "slugsin")):
            path = tmp_path / f"{name}.{ext}"
            path.write_text(export(gr1, fmt))  # type: ignore[arg-type]
            back = synthesize(load_gr1(path))
            assert back.controller is not None, (name, fmt)


# --- the issue's bad inputs: one Error line, exit 2 --------------------------------------------
ISSUE_BAD = {  # case: (fixture, what the line says would be valid)
    "a change that names a symbol outside its level": (
        "bad/dynamic_change_to_unsignalized.yaml", "its symbols: red_light, yellow_light"),
    "a change that names no symbol of the tree": (
        "bad/dynamic_change_outside_level.yaml", "its symbols: red_light, yellow_light"),
    "a dynamic level with no changes": (
        "bad/dynamic_no_changes.yaml", 'e.g. changes: ["red_light -> green_light"]'),
    "fairness on a symbol that cannot occur": (
        "bad/dynamic_eventually_unknown.yaml", "its symbols: red_light, yellow_light"),
    "fairness on a state no change leads to": (
        "bad/dynamic_eventually_unreachable.yaml", "add a change, or name a state every member"),
    "a phase duration that is not an integer": (
        "bad_scenarios/phase_duration_fraction.yaml", "a whole number of steps >= 1; got 2.5"),
    "a phase duration that is not positive": (
        "bad_scenarios/phase_duration_zero.yaml", "a whole number of steps >= 1; got 0"),
    "a Markov row that does not sum to 1": (
        "bad_scenarios/markov_row_sum.yaml", "sums to 0.9; each row of a Markov chain must sum"),
}


@pytest.mark.parametrize(("fixture", "valid"), list(ISSUE_BAD.values()), ids=list(ISSUE_BAD))
def test_the_issues_bad_inputs_get_one_error_line(fixture: str, valid: str,
                                                  tmp_path: Path) -> None:
    path = Path("tests/fixtures") / fixture
    expect = path.read_text().splitlines()[0].removeprefix("# expect: ")
    out = tmp_path / "out"
    cmd = ["synth", str(path), "--out", str(out)] if fixture.startswith("bad/") else [
        "compare", str(path), "--trials", "2", "--out", str(out)]
    r = CliRunner().invoke(main, cmd)
    assert (r.exit_code, r.stdout, r.stderr.splitlines()) == (2, "", [expect])
    assert expect.startswith(f"Error: {path}:") and valid in expect
    assert not out.exists()


# --- Markov chains: frequencies as the rows say ------------------------------------------------
def test_markov_frequencies_follow_the_rows() -> None:
    sc = load_scenario("scenarios/pedestrian_crossing.yaml")
    chain = sc.dynamics["crossing"]
    traj = chain.trajectory("person_on_crosswalk", 0.25)
    path = [traj.at(t) for t in range(40_000)]
    moves: dict[str, dict[str, int]] = {}
    for a, b in itertools.pairwise(path):
        moves.setdefault(a, {}).setdefault(b, 0)
        moves[a][b] += 1
    assert set(moves) == {"person_on_crosswalk", "zebra_clear"}  # a zebra stays a zebra
    for a, row in chain.rows.items():
        if a not in moves:
            continue
        n = sum(moves[a].values())
        for b, p in row:
            got = moves[a].get(b or "absent", 0) / n
            assert abs(got - p) < 4 * (p * (1 - p) / n) ** 0.5 + 1e-9, (a, b, got, p)
    # the stationary share of someone on the crosswalk: 0.1 / (0.3 + 0.1)
    assert abs(path.count("person_on_crosswalk") / len(path) - 0.25) < 0.02


def test_sweep_carries_the_wait_only_for_a_world_that_changes(tmp_path: Path) -> None:
    import csv

    for name, param, waits in (
            ("traffic_light_cycle", "resolution.light.light_color.2=0.2,0.5", True),
            ("yield_sign", "resolution.sign.sign_present.4=0.4,0.6", False)):
        r = CliRunner().invoke(main, ["sweep", f"scenarios/{name}.yaml", "--param", param,
                                      "--trials", "20", "--jobs", "1", "--out",
                                      str(tmp_path / name), "-q"])
        assert r.exit_code == 0, r.output
        rows = list(csv.DictReader((tmp_path / name / "sweep.csv").read_text().splitlines()))
        assert ("mean_wait" in rows[0]) == waits
        if waits:  # the light's cycle is the same at every point (common random numbers)
            assert len({x["mean_wait"] for x in rows}) == 1 and float(rows[0]["mean_wait"]) > 0


def test_serve_computes_the_dwell_counter_and_refuses_a_change_too_soon() -> None:
    """`incsym serve` on the railway crossing (dwell 3): clients never send the counter."""
    import json

    from incsym.play.serve import Session

    gr1 = translate(load_spec("specs/railway_crossing.yaml"))
    ctrl = synthesize(gr1).controller
    assert ctrl is not None
    session = Session(ctrl)
    steps = [yaml.safe_load(s) for s in REFUSED[1][1]]
    answers = [json.loads(session.answer_line(json.dumps(s)) or "") for s in steps]
    assert [a["status"] for a in answers] == ["ok"] * 7 + ["violation"]
    assert [a["actions"] for a in answers[5:7]] == [["stop"], ["stop"]]
    assert [b["text"] for b in answers[-1]["monitor"]["broken"]] == [
        "dynamic crossing: dwell: a change needs the state held 3 steps "
        "(specs/railway_crossing.yaml:24)"]
