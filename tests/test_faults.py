"""Sensor fault models (a scenario's faults:) and the run-time monitor (--on-violation)."""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import pytest
from click.testing import CliRunner

from incsym.cli import main
from incsym.model import load_spec
from incsym.scenario import load_scenario
from incsym.scenario.faults import FaultModel
from incsym.sim.faults import Injector, TreeSlot

N = 10_000


def _tolerance(p: float, n: int) -> float:
    """Four standard deviations of a share estimated from n Bernoulli(p) draws."""
    return 4 * math.sqrt(p * (1 - p) / n)


def _light() -> TreeSlot:
    tree = next(t for t in load_spec(Path("specs/traffic_light.yaml")).trees
                if t.name == "light")
    # env = (knowledge, cell); five path positions with cells 1..5
    return TreeSlot(tree, 0, 1, [1, 2, 3, 4, 5])


def _inject(model: FaultModel, env: tuple[int, int], seed: int = 7) -> tuple[Injector, list]:
    slot = _light()
    inj = Injector((model,), [slot], [4.0, 3.0, 2.0, 1.0, 0.0], seed)
    return inj, [inj.apply(env, {"light": 2}) for _ in range(N)]


@pytest.mark.parametrize("p", [0.1, 0.3])
def test_misclassification_frequency_matches_its_probability(p: float) -> None:
    slot = _light()
    red = slot.tree.index["red_light"]
    inj, out = _inject(FaultModel("misclassification", "light", ((math.inf, p),), -1, 1),
                       (red, 3))
    wrong = [e for e in out if e[0] != red]
    assert abs(len(wrong) / N - p) <= _tolerance(p, N)
    assert inj.injected["misclassification"] == len(wrong)
    # a wrong sibling: the other colours, never a coarser or foreign node
    names = Counter(slot.tree.nodes[e[0] - 1] for e in wrong)
    assert set(names) == {"yellow_light", "green_light"}
    assert abs(names["yellow_light"] / len(wrong) - 0.5) <= _tolerance(0.5, len(wrong))


def test_misclassification_at_a_chosen_level_changes_the_branch() -> None:
    slot = _light()
    red = slot.tree.index["red_light"]
    _, out = _inject(FaultModel("misclassification", "light", ((math.inf, 0.2),), 1, 1),
                     (red, 3))
    wrong = {slot.tree.nodes[e[0] - 1] for e in out if e[0] != red}
    assert wrong == {"unsignalized"}  # the only other branch at light_type


def test_dropout_onsets_match_the_probability_and_last_k_steps() -> None:
    slot = _light()
    red = slot.tree.index["red_light"]
    p, k = 0.1, 3
    inj, out = _inject(FaultModel("dropout", "light", ((math.inf, p),), -1, k), (red, 3))
    lost = [e[0] == 0 for e in out]
    onsets = inj.injected["dropout"]
    eligible = N - onsets * k + onsets  # steps not inside a dropout (an onset step is one)
    assert abs(onsets / eligible - p) <= _tolerance(p, eligible)
    assert onsets * k - (k - 1) <= sum(lost) <= onsets * k  # the last one may run out
    # fallback to an ancestor keeps the coarser knowledge
    _, out = _inject(FaultModel("dropout", "light", ((math.inf, p),), 1, k), (red, 3))
    assert {slot.tree.nodes[e[0] - 1] for e in out if e[0] != red} == {"traffic_light"}


def test_phantom_onsets_match_the_probability() -> None:
    p, k = 0.05, 2
    inj, out = _inject(FaultModel("phantom", "light", ((math.inf, p),), 0, k), (0, 0))
    onsets = inj.injected["phantom"]
    eligible = N - onsets * (k - 1)
    assert abs(onsets / eligible - p) <= _tolerance(p, eligible)
    seen = [e for e in out if e[0]]
    assert set(seen) == {(1, 3)}  # the root, at the would-be place (position 2)


def test_latency_share_and_age() -> None:
    p = 0.25
    slot = _light()
    inj = Injector((FaultModel("latency", "light", ((math.inf, p),), -1, 2),), [slot],
                   [4.0, 3.0, 2.0, 1.0, 0.0], 11)
    envs = [(1 + (i % 7), 1 + (i % 5)) for i in range(N)]
    out = [inj.apply(e, {"light": 1}) for e in envs]
    late = [i for i in range(N) if out[i] != envs[i]]
    assert abs(inj.injected["latency"] / N - p) <= _tolerance(p, N)
    assert all(out[i] == envs[i - 2] for i in late if i >= 2)


def test_a_table_by_distance_applies_from_its_distance_on() -> None:
    m = FaultModel("dropout", "light", ((1.0, 0.5), (3.0, 0.1)), -1, 1)
    assert [m.p_at(d) for d in (0, 1, 2, 3, 4)] == [0.5, 0.5, 0.1, 0.1, 0.0]


FAULTY = """name: tl_faulty
spec: {spec}
event: light
trials: 60
seed: 5
ground_truth:
  light: {{red_light: 0.45, yellow_light: 0.05, green_light: 0.40, unsignalized: 0.10}}
  traction: {{reduced_traction: 0.70, absent: 0.30}}
faults:
{faults}
"""
DEFAULT_FAULTS = """  misclassification:
    light: {probability: 0.1}
  dropout:
    light: {probability: 0.1, steps: 2}
"""


def _scenario(tmp_path: Path, faults: str = DEFAULT_FAULTS) -> Path:
    p = tmp_path / "sc.yaml"
    p.write_text(FAULTY.format(spec=Path("specs/traffic_light.yaml").absolute(), faults=faults))
    return p


def test_models_are_read_with_their_levels(tmp_path: Path) -> None:
    sc = load_scenario(_scenario(tmp_path, """  dropout:
    light: {probability: {2: 0.3, 4: 0.1}, steps: 2, to: light_type}
  phantom:
    traction: {probability: 0.2}
  latency:
    light: {steps: 1}
"""))
    kinds = {(m.kind, m.tree): m for m in sc.fault_models}
    assert kinds["dropout", "light"].level == 1 and kinds["dropout", "light"].steps == 2
    assert kinds["dropout", "light"].p_at(1) == 0.3
    assert kinds["phantom", "traction"].level == 0
    assert kinds["latency", "light"].p_at(0) == 1.0


@pytest.mark.parametrize(
    ("faults", "line", "message"),
    [
        ("  dropout:\n    light: {probability: 1.5}\n", 11, "expected a probability in [0, 1]"),
        ("  dropout:\n    light: {probability: -0.1}\n", 11, "expected a probability in [0, 1]"),
        ("  misclassification:\n    light: {probability: 0.1, level: colour}\n", 11,
         'tree "light" has no level \'colour\''),
        ("  dropout:\n    light: {probability: 0.1, to: 7}\n", 11, "has no level 7"),
        ("  phantom:\n    light: {probability: 0.1, level: light_hue}\n", 11,
         "did you mean"),
        ("  misclassification:\n    traction: {probability: 0.1}\n", 11,
         "nothing to mistake it for"),
        ("  dropout:\n    light: {probability: 0.1, step: 2}\n", 11, 'unknown key "step"'),
        ("  flicker:\n    light: {probability: 0.1}\n", 10, 'unknown fault "flicker"'),
        ("  dropout:\n    lamp: {probability: 0.1}\n", 11, 'unknown tree "lamp"'),
        ("  dropout:\n    light: {steps: 2}\n", 11, 'missing required key "probability"'),
    ],
)
def test_bad_fault_models_are_one_located_error(tmp_path: Path, faults: str, line: int,
                                                message: str) -> None:
    p = _scenario(tmp_path, faults)
    r = CliRunner().invoke(main, ["simulate", str(p)])
    assert r.exit_code == 2, r.output
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"Error: {p}:{line}:"), r.output
    assert message in lines[0]
    assert "Traceback" not in r.output


def _simulate(p: Path, *args: str) -> dict:
    r = CliRunner().invoke(main, ["simulate", str(p), "--json", *args])
    assert r.exit_code == 0, r.output
    return json.loads(r.output)


def test_the_monitor_counts_what_broke_and_hold_finishes_more(tmp_path: Path) -> None:
    p = _scenario(tmp_path)
    err = _simulate(p)["faults"]
    hold = _simulate(p, "--on-violation", "hold")["faults"]
    assert err["injected"]["misclassification"] > 0 and err["injected"]["dropout"] > 0
    assert err["finished"] < err["trials"] == 60
    assert sum(err["violations"].values()) >= err["trials"] - err["finished"]
    assert any("persistence" in k for k in err["violations"])
    assert err["first_stop"]["step"] >= 1 and err["first_stop"]["broken"]
    assert err["held"] == 0 and hold["held"] > 0
    assert hold["finished"] > err["finished"]
    # the same draws: the faults injected do not depend on the policy up to the first stop
    assert hold["injected"]["misclassification"] >= err["injected"]["misclassification"]


def test_without_faults_nothing_changes(tmp_path: Path) -> None:
    p = _scenario(tmp_path, "  missed_detection: {light: 0.0}\n")
    assert "faults" not in _simulate(p)


def test_a_fault_rate_is_a_sweep_key(tmp_path: Path) -> None:
    p = _scenario(tmp_path)
    sc = load_scenario(p, overrides={"faults.dropout.light.probability": 0.3})
    m = next(m for m in sc.fault_models if m.kind == "dropout")
    assert m.p_at(0) == 0.3


def test_compare_shows_every_car_under_every_policy(tmp_path: Path) -> None:
    p = _scenario(tmp_path)
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["compare", str(p), "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert "system/policy" in r.output and "incremental/hold" in r.output
    doc = json.loads((out / "results.json").read_text())
    f = doc["events"][0]["faults"]
    assert f["policy"] == "error"
    assert {m["kind"] for m in f["models"]} == {"misclassification", "dropout"}
    rows = f["systems"]
    assert set(rows) == {"baseline/error", "baseline/hold", "incremental/error",
                         "incremental/hold"}
    for v in ("baseline", "incremental"):
        assert rows[f"{v}/hold"]["finished"] >= rows[f"{v}/error"]["finished"]
        assert 0 <= rows[f"{v}/error"]["finished_share"] < 1
    # the paired rows are the error policy's: a stopped trial has no s
    s = doc["events"][0]["systems"]["incremental"]["s"]
    assert len(s) == rows["incremental/error"]["finished"]
    csv_rows = (out / "trials.csv").read_text().splitlines()
    assert any(",," in row for row in csv_rows[1:])  # an empty s of a stopped trial


# --- the fallback: a minimal-risk maneuver, checked to take over anywhere -------------
FALLBACK_OK = """fallback:
  description: never proceed once an intersection is seen, whatever the light
  rules:
    sys_safety:
      - name: fb_stop_for_any_intersection
        formula: "X(intersection) -> X(!proceed)"
      - name: fb_go_when_clear
        formula: "X(!intersection) -> X(proceed)"
    sys_prog:
      - name: fb_proceed_often
        formula: "proceed"
"""
# holding a slow stop at c1 cannot take over from a car that brakes hard there
FALLBACK_CANNOT = """fallback:
  rules:
    sys_safety:
      - name: fb_slow_at_c1
        formula: "X(intersection@1) -> X(stop_in_4)"
      - name: fb_hold_it
        formula: "intersection@1 -> stop_in_4"
    sys_prog:
      - name: fb_proceed_often
        formula: "proceed"
"""


def _with_fallback(tmp_path: Path, block: str) -> tuple[Path, Path, int]:
    text = Path("specs/traffic_light.yaml").read_text()
    spec = tmp_path / "tl.yaml"
    spec.write_text(text + block)
    sc = tmp_path / "sc.yaml"
    sc.write_text(FAULTY.format(spec="tl.yaml", faults=DEFAULT_FAULTS))
    return spec, sc, len(text.splitlines()) + 1


def test_a_fallback_that_cannot_take_over_is_refused_with_its_state(tmp_path: Path) -> None:
    spec, sc, line = _with_fallback(tmp_path, FALLBACK_CANNOT)
    r = CliRunner().invoke(main, ["simulate", str(sc), "--on-violation", "fallback"])
    assert r.exit_code == 2, r.output
    assert r.output.strip().splitlines() == [
        f"Error: {spec}:{line}: fallback: the fallback cannot take over from the incremental "
        "controller at {light=yellow_light@c1, traction=none, do=hard_stop}"]
    out = tmp_path / "o"
    assert CliRunner().invoke(main, ["synth", str(spec), "--out", str(out), "-q"]).exit_code == 0
    r = CliRunner().invoke(main, ["verify", str(spec), "--out", str(out)])
    assert r.exit_code == 1
    assert "fallback        FAILED: it cannot take over at {light=yellow_light@c1" in r.output


def test_verify_accepts_a_fallback_that_takes_over_everywhere(tmp_path: Path) -> None:
    spec, _, _ = _with_fallback(tmp_path, FALLBACK_OK)
    out = tmp_path / "o"
    assert CliRunner().invoke(main, ["synth", str(spec), "--out", str(out), "-q"]).exit_code == 0
    r = CliRunner().invoke(main, ["verify", str(spec), "--out", str(out), "--json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    assert doc["results"][0]["fallback"] == {"takes_over": True, "state": None}


def test_the_takeover_check_is_the_strategy_answering_every_admitted_perception(
        tmp_path: Path) -> None:
    """Brute force on the concrete states: the symbolic check's refusal is a state the
    primary reaches where no goal counter lets the fallback answer some admitted input."""
    from incsym.assess import controller_of
    from incsym.assess.fallback import fallback_controller, primary_reachable, takeover_set
    from incsym.translate.gr1 import translate

    spec_file, _, _ = _with_fallback(tmp_path, FALLBACK_CANNOT)
    spec = load_spec(spec_file)
    primary = controller_of(translate(spec, "incremental"), "p", cache=False)
    fb = fallback_controller(spec, "incremental", cache=False)
    names = [*primary.game.env_vars, *primary.game.sys_vars]
    reach = list(primary.game.space.pick_iter(primary_reachable(primary), names))
    take = takeover_set(fb)
    fsp = fb.game.space
    outside = [st for st in reach if fsp.let(st, take) == fsp.false]
    assert outside and len(outside) < len(reach)
    for st in outside:  # intersection at c1 and not stop_in_4: fb_hold_it breaks at once
        cell = fb.gr1.variables["light_cell"].show(int(st["light_cell"]))
        assert cell == "c1" and not st["stop_in_4"]


@pytest.mark.parametrize(
    ("block", "message"),
    [
        ('fallback:\n  rules:\n    sys_safety:\n      - name: fb\n        formula: '
         '"X(intersection) -> X(brake_hard)"\n', 'unknown symbol "brake_hard"'),
        ("fallback: stop\n", "fallback is a mapping with keys description, rules"),
        ("fallback:\n  description: x\n", 'missing required key "rules"'),
        ("fallback:\n  rules: {}\n  when: always\n", 'unknown key "when"'),
    ],
)
def test_a_bad_fallback_block_is_one_located_error(tmp_path: Path, block: str,
                                                   message: str) -> None:
    spec, _, line = _with_fallback(tmp_path, block)
    r = CliRunner().invoke(main, ["synth", str(spec), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: {spec}:"), r.output
    assert int(lines[0].split(":")[2]) >= line
    assert message in lines[0]
    assert not (tmp_path / "o").exists()


def test_compare_runs_the_fallback_beside_error_and_hold(tmp_path: Path) -> None:
    _, sc, _ = _with_fallback(tmp_path, FALLBACK_OK)
    r = CliRunner().invoke(main, ["compare", str(sc), "--json"])
    assert r.exit_code == 0, r.output
    rows = json.loads(r.output)["events"][0]["faults"]["systems"]
    for v in ("baseline", "incremental"):
        fb, hold = rows[f"{v}/fallback"], rows[f"{v}/hold"]
        assert fb["fallback_trials"] > 0 and hold["fallback_trials"] == 0
        assert fb["finished"] >= rows[f"{v}/error"]["finished"]
    r = CliRunner().invoke(main, ["simulate", str(sc), "--on-violation", "fallback"])
    assert r.exit_code == 0, r.output


def test_fallback_needs_a_fallback_block(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["simulate", str(_scenario(tmp_path)), "--on-violation",
                                  "fallback"])
    assert r.exit_code == 2
    assert "needs a fallback: block in the spec" in r.output


def test_a_sweep_over_a_fault_rate_reports_the_finished_share(tmp_path: Path) -> None:
    p = _scenario(tmp_path)
    out = tmp_path / "sw"
    key = "faults.dropout.light.probability"
    shares = {}
    for policy in ("error", "hold"):
        r = CliRunner().invoke(main, ["sweep", str(p), "--param", f"{key}=0,0.4", "--trials",
                                      "40", "-j", "1", "--on-violation", policy,
                                      "--out", str(out), "--json"])
        assert r.exit_code == 0, r.output
        doc = json.loads(r.output[r.output.index("{"):])
        assert doc["on_violation"] == policy
        shares[policy] = [pt["systems"]["incremental"]["finished_share"]
                          for pt in doc["points"]]
        assert all("bad_actions" in pt["systems"]["baseline"] for pt in doc["points"])
        assert (out / f"sweep-{key}-faults.png").exists()
    # more dropout: fewer trials finish under error; hold finishes at least as many
    assert shares["error"][1] < shares["error"][0]
    assert all(h >= e for h, e in zip(shares["hold"], shares["error"], strict=True))


FLICKER = """description: the stop sign flickers out for one frame, one cell before the line
steps:
  - {}
  - {}
  - {sign: sign_present@c5}
  - {sign: sign_red@c4}
  - {sign: sign_hexagonal@c3}
  - {sign: stop_sign@c2}
  - {}
  - {sign: stop_sign@c0}
  - {sign: stop_sign@c0}
  - {}
"""


def test_play_holds_a_flicker_and_stops_at_the_line(tmp_path: Path) -> None:
    trace = tmp_path / "flicker.yaml"
    trace.write_text(FLICKER)
    r = CliRunner().invoke(main, ["play", "specs/stop_sign.yaml", "--trace", str(trace)])
    assert r.exit_code == 1
    assert "Error: step 6: perception {sign=none}" in r.output
    r = CliRunner().invoke(main, ["play", "specs/stop_sign.yaml", "--trace", str(trace),
                                  "--on-violation", "hold", "--json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    assert doc["violation"] is None
    held = [s for s in doc["steps"] if s.get("held")]
    assert [(s["step"], s["perception"]["sign"], s["actions"]) for s in held] == [
        (6, "stop_sign@c1", ["prepare_to_stop"])]
    assert doc["steps"][7]["actions"] == ["stop"]  # it still stops at the line


def test_play_hold_cannot_invent_what_the_spec_guarantees(tmp_path: Path) -> None:
    """A dropout at c3, where the spec guarantees the shape: the held sign_red@c3 is not
    admitted either, so the play stops with the step's own violation."""
    trace = tmp_path / "t.yaml"
    trace.write_text(FLICKER.replace("{sign: sign_hexagonal@c3}", "{}"))
    r = CliRunner().invoke(main, ["play", "specs/stop_sign.yaml", "--trace", str(trace),
                                  "--on-violation", "hold"])
    assert r.exit_code == 1
    assert "Error: step 4: perception {sign=none} after {sign=sign_red@c4" in r.output
