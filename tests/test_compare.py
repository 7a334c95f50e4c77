"""The paired experiment: scenarios, common random numbers, s, results files."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from incsym.cli import main
from incsym.errors import ScenarioError
from incsym.scenario import load_scenario
from incsym.sim.compare import results_json, run_compare, run_event, trials_csv
from incsym.sim.simulate import draw_worlds

SCENARIOS = [Path("scenarios/traffic_light.yaml"), Path("scenarios/yield_sign.yaml")]


@pytest.fixture(scope="module")
def default_run(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    out = tmp_path_factory.mktemp("cmp")
    events, _written = run_compare(SCENARIOS, out_dir=out)
    return events, out


def test_incremental_never_senses_later_than_baseline(default_run) -> None:  # type: ignore[no-untyped-def]
    events, _ = default_run
    for e in events:
        for inc, base in zip(e.trials["incremental"], e.trials["baseline"], strict=True):
            assert inc.truth == base.truth, "both systems see the same world"
            assert inc.s is not None and base.s is not None
            assert inc.s >= base.s


def test_shipped_case_study_shows_the_incremental_car_ahead(default_run) -> None:  # type: ignore[no-untyped-def]
    _events, out = default_run
    data = json.loads((out / "results.json").read_text())
    for ev in data["events"]:
        inc, base = ev["systems"]["incremental"], ev["systems"]["baseline"]
        assert inc["mean_s"] > base["mean_s"]
        assert inc["ci95_s"][0] > base["ci95_s"][1], "separated confidence intervals"
        assert ev["bad_counts"]["incremental"] < ev["bad_counts"]["baseline"]
    light = next(ev for ev in data["events"] if ev["name"] == "traffic_light")
    # the baseline only reacts once the colour is read: never 3 or 4 cells ahead
    assert set(light["systems"]["baseline"]["chosen"]) <= {"proceed", "stop_in_2",
                                                            "hard_stop", "infeasible"}
    assert light["systems"]["incremental"]["actions"].get("stop_in_4", 0) > 50


def test_results_json_contract(default_run) -> None:  # type: ignore[no-untyped-def]
    _, out = default_run
    data = json.loads((out / "results.json").read_text())
    assert set(data) >= {"incsym_version", "seed", "trials", "events"}
    assert data["trials"] == 100 and data["seed"] == 2023
    assert [e["name"] for e in data["events"]] == ["traffic_light", "yield_sign"]
    for ev in data["events"]:
        assert set(ev) >= {"name", "spec", "scenario", "systems"}
        assert set(ev["systems"]) == {"baseline", "incremental"}
        for sysd in ev["systems"].values():
            assert set(sysd) >= {"actions", "s", "chosen", "mean_s", "median_s", "ci95_s"}
            assert len(sysd["s"]) == len(sysd["chosen"]) == 100
            assert sum(sysd["actions"].values()) == 100
            lo, hi = sysd["ci95_s"]
            assert lo <= sysd["mean_s"] <= hi
            assert all(isinstance(x, float) for x in sysd["s"])


def test_trials_csv_has_one_row_per_trial_and_system(default_run) -> None:  # type: ignore[no-untyped-def]
    _, out = default_run
    rows = list(csv.DictReader(io.StringIO((out / "trials.csv").read_text())))
    assert len(rows) == 2 * 2 * 100
    assert set(rows[0]) == {"event", "trial", "system", "ground_truth", "first_cell", "s",
                            "chosen"}
    data = json.loads((out / "results.json").read_text())
    light = data["events"][0]["systems"]["incremental"]
    inc_rows = [r for r in rows if r["event"] == "traffic_light" and r["system"] == "incremental"]
    assert [float(r["s"]) for r in inc_rows] == light["s"]
    assert [r["chosen"] for r in inc_rows] == light["chosen"]


def test_figures_are_written(default_run) -> None:  # type: ignore[no-untyped-def]
    _, out = default_run
    for name in ("traffic_light", "yield_sign"):
        assert (out / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert "<svg" in (out / f"{name}.svg").read_text()


def test_same_seed_gives_byte_identical_files(tmp_path: Path) -> None:
    a, b = tmp_path / "a", tmp_path / "b"
    run_compare(SCENARIOS, trials=30, seed=11, out_dir=a, figures=False)
    run_compare(SCENARIOS, trials=30, seed=11, out_dir=b, figures=False)
    for f in ("results.json", "trials.csv"):
        assert (a / f).read_bytes() == (b / f).read_bytes()
    run_compare(SCENARIOS, trials=30, seed=12, out_dir=tmp_path / "c", figures=False)
    assert (a / "trials.csv").read_bytes() != (tmp_path / "c" / "trials.csv").read_bytes()


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**32), st.sampled_from(SCENARIOS))
def test_paired_property_over_seeds(seed: int, path: Path) -> None:
    sc = load_scenario(path, trials=10, seed=seed)
    e = run_event(sc)
    for inc, base in zip(e.trials["incremental"], e.trials["baseline"], strict=True):
        assert inc.s is not None and base.s is not None and inc.s >= base.s


def test_derived_probabilities_by_total_probability() -> None:
    sc = load_scenario("scenarios/traffic_light.yaml")
    light = sc.spec.trees[0]
    p = sc.node_probability(light)
    assert p["traffic_light"] == pytest.approx(0.45 + 0.05 + 0.40)
    assert p["intersection"] == pytest.approx(1.0)


def test_worlds_follow_the_ground_truth_distribution() -> None:
    sc = load_scenario("scenarios/yield_sign.yaml", trials=4000, seed=1)
    worlds = draw_worlds(sc)
    share = sum(w.truth["sign"] == "yield_sign" for w in worlds) / len(worlds)
    assert abs(share - 0.60) < 0.03


def test_cli_compare_report_and_files(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["compare", "--trials", "20", "--seed", "3", "--out",
                                  str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "== traffic_light  (20 paired trials, seed 3" in r.stdout
    assert "paired difference (incremental - baseline)" in r.stdout
    assert "hard_stop / infeasible: baseline" in r.stdout
    assert (tmp_path / "results.json").exists()
    r = CliRunner().invoke(main, ["compare", "--trials", "5", "--seed", "3", "--json",
                                  "--out", str(tmp_path)])
    assert json.loads(r.stdout)["trials"] == 5


def _write_scenario(tmp_path: Path, body: str) -> Path:
    p = tmp_path / "sc.yaml"
    spec = Path("specs/yield_sign.yaml").absolute()
    p.write_text(f"name: t\nspec: {spec}\n" + body)
    return p


GT = "ground_truth:\n  sign: {yield_sign: 1.0}\n"


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("ground_truth:\n  sign: {yield_sign: 0.5}\n", "probabilities of sign sum to 0.5"),
        ("ground_truth:\n  sign: {octagon: 1.0}\n", '"octagon" is a derived symbol'),
        ("ground_truth:\n  sign: {yield: 1.0}\n", 'unknown ground symbol "yield"'),
        ("ground_truth:\n  sign: {yield_sign: 0.5, absent: 0.5}\n",
         "must have its object in every trial"),
        (GT + "resolution:\n  sign:\n    sign_present: {4: 0.9, 3: 0.5}\n",
         "must not fall as the car gets closer"),
        (GT + "resolution:\n  sign:\n    sign_present: {4: 0.5}\n    sign_type: {4: 0.9}\n",
         "more likely resolved than sign_present"),
        (GT + "resolution:\n  sign:\n    colour: {4: 0.5}\n", 'unknown level "colour"'),
        (GT + "trials: 0\n", "expected an integer 1..1000000"),
        (GT + "colour: 3\n", 'unknown key "colour"'),
    ],
)
def test_bad_scenarios_exit_2_with_location(tmp_path: Path, body: str, message: str) -> None:
    p = _write_scenario(tmp_path, body)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(p)
    r = CliRunner().invoke(main, ["compare", str(p), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2
    assert r.stderr.startswith(f"Error: {p}:") and message in r.stderr
    assert "Traceback" not in r.output


def test_perception_the_spec_forbids_is_a_scenario_error(tmp_path: Path) -> None:
    # the spec cannot resolve the exact sign 3 cells ahead; this scenario does
    body = GT + ("resolution:\n  sign:\n    sign_present: {4: 1.0}\n    sign_type: {3: 1.0}\n"
                 "    sign_shape: {3: 1.0}\n    exact_sign: {3: 1.0}\n")
    p = _write_scenario(tmp_path, body)
    r = CliRunner().invoke(main, ["compare", str(p), "--trials", "3", "--out",
                                  str(tmp_path / "o")])
    assert r.exit_code == 2
    assert r.stderr.startswith(f"Error: {p}:9: resolution.sign.sign_shape: ")
    assert ("P(sign_shape resolved by distance 3) = 1, but the spec (specs/yield_sign.yaml) "
            "cannot resolve sign_shape at distance 3; it must be 0 there") in r.stderr


def test_guaranteed_levels_must_be_certain_in_the_scenario(tmp_path: Path) -> None:
    body = GT + ("resolution:\n  sign:\n    sign_present: {1: 1.0}\n    sign_type: {1: 1.0}\n"
                 "    sign_shape: {1: 1.0}\n    exact_sign: {1: 0.7, 0: 0.9}\n")
    p = _write_scenario(tmp_path, body)
    with pytest.raises(ScenarioError, match="guarantees exact_sign at distance 0; it must be 1"):
        load_scenario(p)


@pytest.mark.parametrize(("name", "message"), [("../escaped", "name must be an identifier"),
                                              ("''", "name must be an identifier")])
def test_scenario_names_are_identifiers(tmp_path: Path, name: str, message: str) -> None:
    p = tmp_path / "sc.yaml"
    spec = Path("specs/yield_sign.yaml").absolute()
    p.write_text(f"name: {name}\nspec: {spec}\n" + GT)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(p)


def test_results_json_is_stable_for_a_given_run(default_run) -> None:  # type: ignore[no-untyped-def]
    events, out = default_run
    assert results_json(events, None, None) == (out / "results.json").read_text()
    assert trials_csv(events) == (out / "trials.csv").read_text()


def test_listed_resolution_probabilities_are_marginals() -> None:
    from incsym.sim.compare import controller_for
    from incsym.sim.simulate import Simulator

    sc = load_scenario("scenarios/yield_sign.yaml", trials=4000, seed=5)
    sim = Simulator(sc, controller_for(sc, "incremental"))
    tree = sc.spec.trees[0]
    worlds = draw_worlds(sc)
    for level, distance, listed in (("sign_type", 3, 0.55), ("sign_shape", 2, 0.50),
                                    ("exact_sign", 1, 0.70)):
        depth = tree.levels.index(level)
        hits = 0
        for w in worlds:
            node = sim._knowledge(w, "sign", distance)
            hits += node is not None and tree.depth[node] >= min(depth, tree.depth[
                w.truth["sign"]])
        assert abs(hits / len(worlds) - listed) < 0.03, level


def test_missed_detections_hide_the_object_until_the_spec_forces_it(tmp_path: Path) -> None:
    p = _write_scenario(tmp_path, GT + "faults: {missed_detection: {sign: 0.5}}\n")
    sc = load_scenario(p, trials=200, seed=4)
    e = run_event(sc)
    worlds = draw_worlds(sc)
    missed = [w.missed["sign"] for w in worlds]
    assert 0.4 < sum(missed) / len(missed) < 0.6
    for w, inc, base in zip(worlds, e.trials["incremental"], e.trials["baseline"], strict=True):
        assert inc.s is not None and base.s is not None and inc.s >= base.s
        if w.missed["sign"]:
            # yield_sign guarantees the sign only at the sign itself
            assert inc.s == base.s == 0 and inc.chosen == "infeasible"


def test_placement_puts_objects_one_behind_the_other(tmp_path: Path) -> None:
    spec = Path("specs/traffic_light.yaml").absolute()
    p = tmp_path / "sc.yaml"
    p.write_text(f"name: later_traction\nspec: {spec}\nevent: light\n"
                 "ground_truth:\n  light: {red_light: 1.0}\n  traction: {reduced_traction: 1.0}\n"
                 "placement: {traction: 3}\n")
    sc = load_scenario(p, trials=3)
    from incsym.sim.compare import controller_for
    from incsym.sim.simulate import Simulator

    sim = Simulator(sc, controller_for(sc, "incremental"))
    res = sim.run(0, draw_worlds(sc)[0], keep_steps=True)
    cells = [(s["perception"]["light"], s["perception"]["traction"]) for s in res.steps]
    assert ("red_light@c1", "reduced_traction@c4") in cells
    assert res.first_cell == "c4" and res.chosen == "stop_in_4"


def test_a_scenario_may_embed_its_spec(tmp_path: Path) -> None:
    import yaml

    spec = yaml.safe_load(Path("specs/yield_sign.yaml").read_text())
    doc = {"name": "embedded", "spec": spec,
           "ground_truth": {"sign": {"yield_sign": 1.0}}}
    p = tmp_path / "sc.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    sc = load_scenario(p, trials=5)
    assert sc.spec.name == "yield_sign" and sc.spec.file == str(p)
    assert all(t.s == 1.0 for t in run_event(sc).trials["baseline"])
    bad = dict(doc, spec={**spec, "actions": {"names": ["go"]}})
    p.write_text(yaml.safe_dump(bad, sort_keys=False))
    with pytest.raises(ScenarioError.__mro__[1],
                       match=r'spec\.actions: missing required key "stationary"'):
        load_scenario(p)
