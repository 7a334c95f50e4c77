"""Fast paths change nothing: compiled steps, simulator memos, parallel trials."""

from __future__ import annotations

import hashlib
import random
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from helpers import SPECS
from incsym.bench.measure import distinct_inputs
from incsym.cli import main
from incsym.errors import AssumptionViolation, IncsymError
from incsym.model import load_spec
from incsym.scenario import load_scenario
from incsym.sim import simulate
from incsym.sim.compare import controller_for, results_json, run_compare, trials_csv
from incsym.sim.simulate import Simulator, draw_worlds, run_trials
from incsym.synth.controller import Controller, synthesize
from incsym.translate import translate

SCENARIOS = [Path("scenarios/traffic_light.yaml"), Path("scenarios/yield_sign.yaml")]


def _outcome(f: Any, *args: Any) -> Any:
    try:
        return f(*args)
    except IncsymError as exc:
        return (type(exc), str(exc))


def _ctrl(path: Path, variant: str) -> Controller:
    ctrl = synthesize(translate(load_spec(path), variant)).controller  # type: ignore[arg-type]
    assert ctrl is not None
    return ctrl


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
@pytest.mark.parametrize("variant", ["incremental", "baseline"])
def test_compiled_steps_equal_the_bdd_steps_on_distinct_inputs(path: Path, variant: str) -> None:
    ctrl = _ctrl(path, variant)
    pairs = distinct_inputs(ctrl, 150, seed=2)
    assert pairs
    for state, env in pairs:
        assert ctrl.step(state, env) == ctrl.step_slow(state, env)
    # and anywhere: random states and perceptions, admissible or not
    rng = random.Random(path.stem)
    gr1 = ctrl.gr1
    for _ in range(300):
        state: dict[str, Any] = {v: rng.randint(0, gr1.variables[v].hi) for v in gr1.env_vars}
        state |= {a: rng.random() < 0.5 for a in gr1.sys_vars}
        state["_goal"] = 0
        env = {v: rng.randint(0, gr1.variables[v].hi) for v in gr1.env_vars}
        assert _outcome(ctrl.step, state, env) == _outcome(ctrl.step_slow, state, env)
    for env in {tuple(sorted(e.items())): e for _, e in pairs}.values():
        try:
            slow = ctrl.initial_slow(env)
        except AssumptionViolation as exc:
            with pytest.raises(AssumptionViolation, match=str(exc)[:40]):
                ctrl.initial(env)
        else:
            assert ctrl.initial(env) == slow


def test_a_violation_is_named_the_same_on_the_fast_path() -> None:
    ctrl = _ctrl(Path("specs/stop_sign.yaml"), "incremental")
    state = ctrl.initial({"sign": 0, "sign_cell": 0})
    bad = {"sign": 4, "sign_cell": 4}  # the exact sign may not appear at c2
    with pytest.raises(AssumptionViolation) as fast:
        ctrl.step(state, bad)
    with pytest.raises(AssumptionViolation) as slow:
        ctrl.step_slow(state, bad)
    assert str(fast.value) == str(slow.value)
    assert "appear only at the horizon edge" in str(fast.value)


def test_a_reloaded_controller_steps_identically(tmp_path: Path) -> None:
    gr1 = translate(load_spec("specs/traffic_light.yaml"))
    ctrl = synthesize(gr1).controller
    assert ctrl is not None
    ctrl.save(tmp_path / "c.json")
    again = Controller.load(tmp_path / "c.json", translate(load_spec("specs/traffic_light.yaml")))
    for state, env in distinct_inputs(ctrl, 200, seed=5):
        assert again.step(state, env) == ctrl.step(state, env)


def _runs(sc: Any, memo: bool, jobs: int = 1, **kw: Any) -> dict[str, list[Any]]:
    sims = {v: Simulator(sc, controller_for(sc, v, cache=False), memo=memo)
            for v in ("baseline", "incremental")}
    return run_trials(sims, draw_worlds(sc), kw.pop("keep", False), jobs, **kw)


@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda p: p.stem)
def test_simulator_memos_are_exact(scenario: Path) -> None:
    sc = load_scenario(scenario, trials=400, seed=9)
    plain, memo = _runs(sc, False, keep=True), _runs(sc, True, keep=True)
    assert plain == memo
    assert any(t.steps for t in memo["incremental"])


def test_parallel_trials_come_back_in_trial_order() -> None:
    sc = load_scenario(SCENARIOS[0], trials=1600, seed=3)
    one = _runs(sc, True)
    two = _runs(sc, True, jobs=2, parallel_seconds=0.0)  # force the forked workers
    assert one == two
    assert [t.trial for t in two["baseline"]] == list(range(1600))


def test_a_failing_trial_in_a_worker_raises_what_one_process_raises(monkeypatch: Any) -> None:
    sc = load_scenario(SCENARIOS[1], trials=1200, seed=1)
    real = Simulator.run

    def failing(self: Simulator, trial: int, world: Any, keep: bool = False) -> Any:
        if trial == 777:
            raise AssumptionViolation(f"trial {trial} fails on purpose")
        return real(self, trial, world, keep)

    monkeypatch.setattr(Simulator, "run", failing)
    with pytest.raises(AssumptionViolation, match="trial 777 fails on purpose"):
        _runs(sc, True, jobs=2, parallel_seconds=0.0)


def test_compare_files_do_not_depend_on_jobs(tmp_path: Path, monkeypatch: Any) -> None:
    monkeypatch.setattr(simulate, "PARALLEL_SECONDS", 0.0)
    out = {}
    for jobs in (1, 2):
        events, _ = run_compare(SCENARIOS, trials=1100, seed=4, out_dir=tmp_path / str(jobs),
                                figures=False, jobs=jobs)
        out[jobs] = (results_json(events, 4, 1100), trials_csv(events))
        assert (tmp_path / str(jobs) / "results.json").read_text() == out[jobs][0]
    assert out[1] == out[2]


def test_cli_compare_jobs_option_keeps_results_identical(tmp_path: Path) -> None:
    digests = set()
    for jobs in ("1", "2"):
        r = CliRunner().invoke(main, ["compare", "--trials", "30", "--jobs", jobs, "--out",
                                      str(tmp_path / jobs), "-q"])
        assert r.exit_code == 0, r.output
        digests.add(hashlib.sha256((tmp_path / jobs / "results.json").read_bytes()).digest())
    assert len(digests) == 1
    r = CliRunner().invoke(main, ["compare", "--jobs", "0"])
    assert r.exit_code == 2 and "--jobs" in r.stderr
