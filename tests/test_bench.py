"""The benchmark: its family is realizable, its report says what it measured."""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from incsym.bench.family import family_name, family_spec, nodes
from incsym.bench.run import Plan, run_bench, targets
from incsym.cli import main
from incsym.model import load_spec_text
from incsym.present.bench import write_outputs
from incsym.synth.controller import synthesize
from incsym.synth.vacuity import check_controller, check_game
from incsym.translate import translate
from incsym.verify.check import verify


@pytest.mark.parametrize(("horizon", "depth", "branching", "objects"),
                         list(itertools.product((1, 2, 4), (0, 1, 2), (1, 2), (1, 2))))
def test_family_members_are_realizable_non_vacuous_and_verified(
        horizon: int, depth: int, branching: int, objects: int) -> None:
    text = family_spec(horizon, depth, branching, objects)
    spec = load_spec_text(text, "<family>")
    assert spec.name == family_name(horizon, depth, branching, objects)
    assert len(spec.trees[0].nodes) == nodes(depth, branching)
    res = synthesize(translate(spec))
    assert res.controller is not None
    assert check_game(res.game) == []
    assert check_controller(res.game, res.controller.impl, res.controller.init) == []
    assert verify(res.controller).ok


def test_generate_writes_ordinary_spec_yaml(tmp_path: Path) -> None:
    out = tmp_path / "p.yaml"
    r = CliRunner().invoke(main, ["bench", "generate", "--horizon", "6", "--depth", "2",
                                  "--branching", "3", "--objects", "2", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert r.stdout == f"wrote {out}\n"
    r = CliRunner().invoke(main, ["synth", str(out), "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    assert "vacuity     no findings" in r.stdout and "verified    yes" in r.stdout
    printed = CliRunner().invoke(main, ["bench", "generate", "-H", "6", "-L", "2", "-b", "3",
                                        "-K", "2"])
    assert printed.stdout == out.read_text()


def test_generate_refuses_bad_sizes() -> None:
    r = CliRunner().invoke(main, ["bench", "generate", "--horizon", "0", "--depth", "1",
                                  "--branching", "2"])
    assert r.exit_code == 2 and "--horizon" in r.stderr
    r = CliRunner().invoke(main, ["bench", "generate", "--horizon", "4", "--depth", "9",
                                  "--branching", "5"])
    assert r.exit_code == 2
    assert r.stderr.startswith("Error: P(4, 9, 5, 1): 2441406 tree nodes, more than 50000")


def _result(**over: Any) -> dict[str, Any]:
    """A results dict shaped like run_bench's, for the target logic."""
    t = {"wall_s": 0.5, "cpu_s": 0.4}
    case = {"name": family_name(128, 5, 4, 1), "cli": t, "peak_rss_mb": 90.0,
            "synthesis": {"wall_s": 0.2, "cpu_s": 0.2}, "checks": {"wall_s": 0.1, "cpu_s": 0.1},
            "slugs": {"wall_s": 0.19, "cpu_s": 0.06}}
    r: dict[str, Any] = {
        "cases": [case], "shipped": [{"spec": "specs/a.yaml", "cli": {"wall_s": 0.3,
                                                                       "cpu_s": 0.2}}],
        "startup": {"help": {"wall_s": 0.05, "cpu_s": 0.04}},
        "h_series": {"rows": [], "exponents": {"load": 0.2, "vacuity": 1.05}},
        "steps": [{"controller": "x", "median_us": 7.0, "p99_us": 20.0}],
        "play": {"steps": 9000, "cli": {"wall_s": 0.6, "cpu_s": 0.5}},
        "compare": {"rows": [{"trials": 10000, "jobs": 2, "cli": {"wall_s": 3.0, "cpu_s": 2.0}}],
                    "identical_for_every_jobs": True, "cached_controllers": 4},
        "tulip": [{"name": "p", "finished": True, "wall_s": 25.0, "ratio": 900.0, "cap_s": 60},
                  {"name": "q", "finished": False, "ratio_at_least": 400.0, "cap_s": 60}],
    }
    for k, v in over.items():
        if k == "cli":
            case["cli"] = v
        else:
            r[k] = v
    return r


def test_targets_say_which_are_met() -> None:
    met = {t["id"]: t["met"] for t in targets(_result())}
    assert met == {"1a": True, "1b": True, "1c": True, "2": True, "3a": True, "3b": True,
                   "4a": True, "4b": True, "5a": True, "5b": True, "6": True, "7": True,
                   "8": True}
    slow = {t["id"]: t for t in targets(_result(cli={"wall_s": 1.4, "cpu_s": 1.1}))}
    assert slow["1a"]["met"] is False and "1.400 s wall, 1.100 s CPU" in slow["1a"]["measured"]
    steep = {t["id"]: t for t in targets(_result(h_series={"rows": [], "exponents": {
        "load": 0.2, "vacuity": 1.4}}))}
    assert steep["3b"]["met"] is False and "max: vacuity" in steep["3b"]["measured"]
    code = {"c_median_ns": 40.0, "c_p99_ns": 50.0, "python_median_us": 0.9,
            "python_p99_us": 1.5}
    steps = [{"controller": "stop_sign (incremental)", "median_us": 3.0, "p99_us": 5.0,
              "code": code},
             {"controller": "traffic_light (incremental)", "median_us": 3.0, "p99_us": 5.0,
              "code": {**code, "c_median_ns": 140.0, "python_median_us": 3.5}},
             {"controller": family_name(32, 4, 3, 1), "median_us": 3.0, "p99_us": 5.0,
              "code": {"error": "too large"}}]
    exported = {t["id"]: t for t in targets(_result(steps=steps))}
    assert exported["4c"]["met"] is False and exported["4d"]["met"] is False
    assert "worst traffic_light (incremental): median 140.0 ns" in exported["4c"]["measured"]
    assert "(Controller.step 3.00 us)" in exported["4d"]["measured"]
    fine = {t["id"]: t["met"] for t in targets(_result(steps=steps[:1]))}
    assert fine["4c"] is True and fine["4d"] is True


def test_the_drive_rows_are_measured_and_the_same_bytes_a_target() -> None:
    drive = {"sumo": "1.28.0", "backend": "libsumo", "episodes": 100,
             "worlds": [{"scenario": "traffic_light.yaml", "steps_per_s_per_core": 41000},
                        {"scenario": "stop_sign.yaml", "steps_per_s_per_core": 39000}],
             "rows": [{"jobs": 1, "cli": {"wall_s": 12.0, "cpu_s": 11.0}},
                      {"jobs": 2, "cli": {"wall_s": 7.5, "cpu_s": 13.0}}],
             "identical_for_every_jobs": True}
    rows = {t["id"]: t for t in targets(_result(drive=drive))}
    assert rows["20a"]["met"] is None and rows["20b"]["met"] is None
    assert rows["20a"]["measured"] == ("traffic_light 41,000, stop_sign 39,000 (slowest "
                                       "stop_sign.yaml)")
    assert rows["20b"]["measured"] == ("--jobs 1 12.00 s wall (11.00 s CPU); --jobs 2 7.50 s "
                                       "wall (13.00 s CPU)")
    assert rows["20c"]["met"] is True
    drive["identical_for_every_jobs"] = False
    assert {t["id"]: t for t in targets(_result(drive=drive))}["20c"]["met"] is False


def _crowded(*pairs: tuple[float, float]) -> dict[str, Any]:
    """A K series whose rows take (incsym CLI CPU, slugs CPU) seconds."""
    rows = [{"name": f"p_k{k}", "params": {"K": k}, "peak_rss_mb": 50.0 * k,
             "cli": {"wall_s": c, "cpu_s": c}, "synthesis": {"wall_s": c / 4, "cpu_s": c / 4},
             "slugs": {"wall_s": sl, "cpu_s": sl}} for k, (c, sl) in enumerate(pairs, 1)]
    return {"family": {"H": 8, "L": 2, "b": 2}, "rows": rows, "fastest_stage": "vacuity",
            "exponents": {"vacuity": 2.5, "slugs": 1.9}}


def test_crowded_targets_compare_with_slugs_process_against_process() -> None:
    ok = {t["id"]: t for t in targets(_result(k_series=[_crowded((0.3, 0.25), (0.6, 0.5))]))}
    assert ok["22-1a"]["met"] is True and "2 of 2 within" in ok["22-1a"]["measured"]
    assert ok["22-1b"]["met"] is True
    assert "vacuity K^2.50 (slugs K^1.90)" in ok["22-1c"]["measured"]
    assert ok["22-4"]["met"] is True
    slow = {t["id"]: t for t in targets(_result(k_series=[_crowded((0.3, 0.1), (7.0, 1.0))]))}
    assert slow["22-1a"]["met"] is False and "p_k2: 7.000 s" in slow["22-1a"]["measured"]
    assert slow["22-1b"]["met"] is False
    assert slow["22-4"]["met"] is True


TINY = Plan(cases=((4, 1, 2, 1),), h_series=(2, 4), l_series=(1, 2), l_family=(4, 2, 1),
            repeats=1, cli_repeats=1, series_repeats=1, tulip_cap=20.0,
            tulip_cases=((2, 0, 1, 1),), step_inputs=40, step_specs=("work_zone.yaml",),
            step_cases=((4, 1, 2, 1),), compare_trials=(12,), compare_repeats=1,
            plain_trials=600, play_steps=20, drive_episodes=2, drive_repeats=1,
            shipped=False, k_series=(((3, 1, 2), (1, 2)),), resilience_cases=((4, 1, 2, 1),),
            resilience_specs=("work_zone.yaml",), resilience_k=1,
            resilience_glitches=("", "persistence"), name="tiny")


@pytest.mark.slow
def test_a_tiny_plan_runs_and_reports_what_it_measured(tmp_path: Path) -> None:
    results = run_bench(TINY)
    paths = write_outputs(results, tmp_path)
    data = json.loads(paths[0].read_text())
    assert data["plan"] == "tiny"
    case = data["cases"][0]
    assert case["name"] == "p_h4_l1_b2_k1" and case["reachable_states"] > 0
    assert set(case["stages"]) == {"load", "translate", "build", "solve", "strategy",
                                   "vacuity", "verify", "save"}
    assert case["cli"]["wall_s"] > 0 and case["peak_rss_mb"] > 0
    assert [r["params"]["H"] for r in data["h_series"]["rows"]] == [2, 4]
    assert "vacuity" in data["h_series"]["exponents"]
    assert data["tulip"][0]["name"] == "p_h2_l0_b1_k1"
    assert {s["controller"] for s in data["steps"]} == {"work_zone (incremental)",
                                                        "p_h4_l1_b2_k1"}
    assert data["trials"]["same_results"] is True
    assert data["compare"]["identical_for_every_jobs"] is True
    res = {s["spec"]: s for s in data["resilience"] if s["glitches"] == "all"}
    assert {s["glitches"] for s in data["resilience"]} == {"all", "persistence"}
    assert [r["k"] for r in res["work_zone (shipped)"]["rows"]] == [0, 1]
    assert all(r["realizable"] and r["strategy_nodes"] > 0
               for r in res["work_zone (shipped)"]["rows"])
    assert res["work_zone (shipped)"]["search"]["every"] is True
    assert res["p_h4_l1_b2_k1"]["rows"][0]["realizable"] is True
    text = paths[1].read_text()
    assert "## Targets (issues 9 and 22)" in text and "p_h4_l1_b2_k1" in text
    assert "## The cost of resilience" in text
    assert paths[2].read_bytes().startswith(b"\x89PNG")
    ids = {t["id"] for t in data["targets"]}
    assert {"1c", "3a", "3b", "4a", "4d", "5b", "6", "20a", "20b", "20c", "22-1c",
            "22-4"} <= ids
    crowded = data["k_series"][0]
    assert [r["params"]["K"] for r in crowded["rows"]] == [1, 2]
    assert crowded["fastest_stage"] in crowded["exponents"]
    assert "## Crowded series P(3, 1, 2, K)" in text
    assert "exponents_in_tree_nodes" in data["l_series"]
    assert all("python_median_us" in s["code"] for s in data["steps"])
    assert "Exported code (`incsym export`)" in text
    d = data["drive"]
    assert [w["scenario"] for w in d["worlds"]] == ["traffic_light.yaml", "yield_sign.yaml",
                                                     "stop_sign.yaml"]
    assert all(w["steps"] > 0 and w["steps_per_s_per_core"] > 0 for w in d["worlds"])
    assert d["identical_for_every_jobs"] is True
    assert "## incsym drive in Eclipse SUMO" in text


def test_bench_commands_have_help_with_examples() -> None:
    assert "  bench " in CliRunner().invoke(main, ["--help"]).stdout
    for args in (["bench", "--help"], ["bench", "generate", "--help"]):
        r = CliRunner().invoke(main, args)
        assert r.exit_code == 0 and "Examples:" in r.stdout
