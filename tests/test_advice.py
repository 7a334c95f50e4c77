"""Multi-input commands, the advice the CLI prints, play up to a violation, origins.

Every "run `incsym ...`" the CLI prints is extracted from its message and run
exactly as printed (from the folder the first command ran in): it must work.
"""

from __future__ import annotations

import json
import re
import shlex
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner, Result

from helpers import ROOT
from incsym.cli import main, worst

CONTRA = "specs/unrealizable/stop_sign_contradiction.yaml"
BAD = "name: x\nfoo: 1\n"
BAD_LINE = ('Error: bad.yaml:2: foo: unknown key "foo"; valid keys: name, description, trees, '
            "perception, layout, actions, define, rules, synthesis, expect")


@pytest.fixture
def here(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A folder with the shipped specs, scenarios and a bad spec, as the current folder."""
    for d in ("specs", "scenarios", "schemas"):
        shutil.copytree(ROOT / "incsym" / "examples" / d, tmp_path / d)
    (tmp_path / "bad.yaml").write_text(BAD)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def run(*args: str) -> Result:
    return CliRunner().invoke(main, list(args))


def advice(r: Result) -> list[str]:
    """The `incsym ...` commands quoted in a command's messages."""
    return re.findall(r"`(incsym [^`]+)`", r.output)


def run_advice(line: str) -> Result:
    argv = shlex.split(line)
    assert argv[0] == "incsym"
    return run(*argv[1:])


# --- several inputs: every one processed, the worst outcome ---------------------------
def test_worst_orders_internal_error_bad_input_negative_answer_success() -> None:
    assert worst([]) == 0
    assert worst([1, 2]) == 2 and worst([2, 3, 1]) == 3 and worst([1, 1]) == 1


def test_synth_goes_on_after_a_bad_spec(here: Path) -> None:
    r = run("synth", "bad.yaml", "specs/work_zone.yaml")
    assert r.exit_code == 2
    assert r.stderr == BAD_LINE + "\n"
    assert "spec        work_zone (incremental)  specs/work_zone.yaml" in r.stdout
    assert (here / "incsym-out" / "work_zone.incremental.controller.json").is_file()


def test_synth_exits_with_the_worst_outcome(here: Path) -> None:
    r = run("synth", CONTRA, "specs/work_zone.yaml")
    assert r.exit_code == 1
    r = run("synth", CONTRA, "bad.yaml", "specs/work_zone.yaml")
    assert r.exit_code == 2
    assert r.stderr.splitlines() == [
        f"Error: {CONTRA}: unrealizable (incremental): no controller meets the guarantees "
        "against every admissible environment", BAD_LINE]


def test_an_internal_error_in_one_spec_is_3_and_the_others_still_run(
        here: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import incsym.assess

    real = incsym.assess.assess

    def flaky(spec_file: object, *a: object, **k: object) -> object:
        if str(spec_file).endswith("yield_sign.yaml"):
            raise RuntimeError("boom")
        return real(spec_file, *a, **k)  # type: ignore[arg-type]

    monkeypatch.setattr(incsym.assess, "assess", flaky)
    r = run("synth", "specs/yield_sign.yaml", "bad.yaml", "specs/work_zone.yaml")
    assert r.exit_code == 3
    assert r.stderr.splitlines()[0].startswith("Error: internal error (RuntimeError: boom)")
    assert r.stderr.splitlines()[1] == BAD_LINE
    assert "realizable  yes" in r.stdout  # work_zone


def test_synth_json_has_one_entry_per_spec_in_order(here: Path) -> None:
    r = run("synth", "bad.yaml", "specs/work_zone.yaml", "--json")
    assert r.exit_code == 2
    doc = json.loads(r.stdout)
    assert (doc["format_version"], doc["command"]) == (1, "synth")
    first, second = doc["results"]
    assert first == {"file": "bad.yaml", "error": BAD_LINE.removeprefix("Error: "),
                     "exit_code": 2}
    assert second["spec"] == "work_zone" and second["realizable"] is True
    one = run("synth", "bad.yaml", "--json")
    assert one.exit_code == 2, "one spec: the same shape, one entry"
    assert json.loads(one.stdout)["results"] == [first]


def test_verify_checks_every_spec(here: Path) -> None:
    assert run("synth", "specs/work_zone.yaml").exit_code == 0
    r = run("verify", "specs/stop_sign.yaml", "specs/work_zone.yaml")
    assert r.exit_code == 2
    assert r.stdout.splitlines()[-1] == ("verified        incsym-out/work_zone.incremental."
                                         "controller.json satisfies specs/work_zone.yaml "
                                         "(incremental)")
    assert r.stderr == ("Error: incsym-out/stop_sign.incremental.controller.json: no such "
                        "controller; run `incsym synth specs/stop_sign.yaml` first\n")
    both = run("verify", "specs/work_zone.yaml", "specs/work_zone.yaml")
    assert both.exit_code == 0 and "\n\ninit_answer" in both.stdout
    assert run("verify", "specs/work_zone.yaml", "specs/stop_sign.yaml",
               "--controller", "x.json").exit_code == 2


# --- every advice works as printed ------------------------------------------------------
def test_verify_advice_keeps_out_and_the_variant(here: Path) -> None:
    r = run("verify", "specs/stop_sign.yaml", "--baseline", "--out", "my out")
    assert r.exit_code == 2
    assert advice(r) == ["incsym synth specs/stop_sign.yaml --baseline --out 'my out'"]
    assert run_advice(advice(r)[0]).exit_code == 0
    assert run("verify", "specs/stop_sign.yaml", "--baseline", "--out", "my out").exit_code == 0


def test_verify_counter_advice_works(here: Path) -> None:
    r = run("verify", CONTRA, "--counter", "--out", "ce")
    assert r.exit_code == 2
    assert advice(r) == [f"incsym synth {CONTRA} --out ce"]
    assert run_advice(advice(r)[0]).exit_code == 1  # unrealizable: it saves the strategy
    assert run("verify", CONTRA, "--counter", "--out", "ce").exit_code == 0


def test_synth_no_verify_names_the_check_to_run(here: Path) -> None:
    r = run("synth", CONTRA, "--no-verify", "--out", "nv")
    assert r.exit_code == 1
    (cmd,) = [a for a in advice(r) if a.startswith("incsym verify")]
    assert cmd == f"incsym verify {CONTRA} --counter --out nv"
    assert run_advice(cmd).exit_code == 0


def test_play_of_an_unrealizable_spec_points_to_explain(here: Path) -> None:
    r = run("play", CONTRA, "--trace", "specs/traces/stop_sign_approach.yaml")
    assert r.exit_code == 1
    assert r.stderr == (f"Error: {CONTRA}: unrealizable (incremental): there is no controller "
                        f"to play; `incsym explain {CONTRA}` says why\n")
    why = run_advice(advice(r)[0])
    assert why.exit_code == 1 and why.stdout.startswith("minimal unrealizable core")


@pytest.mark.parametrize(("args", "kind", "key", "line"), [
    (["synth", "scenarios/yield_sign.yaml"], "a scenario", "ground_truth", 19),
    (["compare", "specs/work_zone.yaml"], "a spec", "trees", 0),
    (["synth", "specs/traces/stop_sign_approach.yaml"], "a perception trace", "steps", 0),
    (["play", "specs/stop_sign.yaml", "--trace", "specs/work_zone.yaml"], "a spec", "trees", 0),
])
def test_a_file_of_another_kind_is_named_with_its_command(here: Path, args: list[str],
                                                          kind: str, key: str,
                                                          line: int) -> None:
    r = run(*args)
    assert r.exit_code == 2
    (err,) = r.stderr.splitlines()
    assert f': this is {kind} (it has "{key}"), not ' in err
    assert "unknown key" not in err
    if line:
        assert err.startswith(f"Error: {args[1]}:{line}: ")
    (cmd,) = advice(r)
    done = run_advice(cmd.replace("SPEC", "specs/stop_sign.yaml"))
    assert done.exit_code == 0, (cmd, done.output)


def test_synth_of_the_yield_scenario_says_compare(here: Path) -> None:
    r = run("synth", "scenarios/yield_sign.yaml")
    assert r.stderr == ('Error: scenarios/yield_sign.yaml:19: this is a scenario (it has '
                        '"ground_truth"), not a spec: run it with `incsym compare '
                        'scenarios/yield_sign.yaml`\n')


def test_examples_next_step_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    r = run("examples", "rb")
    m = re.search(r"next: cd (\S+) && (incsym .*)", r.stdout)
    assert m is not None, r.stdout
    monkeypatch.chdir(tmp_path / m.group(1))
    assert run_advice(m.group(2)).exit_code == 0


# --- play shows the steps before a violation -------------------------------------------
VIOLATION = ("Error: step 5: perception {sign=stop_sign@c2} after {sign=none, do=move} violates "
             "the environment assumption perception sign: new objects appear only at the "
             "horizon edge (or where still unseen) (specs/stop_sign.yaml:20)")


def test_play_prints_the_steps_up_to_the_violation() -> None:
    r = run("play", "specs/stop_sign.yaml", "--trace", "specs/traces/stop_sign_baseline.yaml")
    assert r.exit_code == 1
    assert r.stdout == "".join(f"{line}\n" for line in [
        "step  sign  actions", *(f"{i}     none  move" for i in range(5))])
    assert r.stderr == VIOLATION + "\n"


def test_play_json_prints_the_steps_up_to_the_violation() -> None:
    r = run("play", "specs/stop_sign.yaml", "--trace", "specs/traces/stop_sign_baseline.yaml",
            "--json")
    assert r.exit_code == 1
    out = json.loads(r.stdout)
    steps = out["steps"]
    assert [s["step"] for s in steps] == [0, 1, 2, 3, 4]
    assert all(s["perception"] == {"sign": "none"} for s in steps)
    assert out["violation"]["step"] == 5
    assert out["violation"]["message"] == VIOLATION.removeprefix("Error: ")
    assert r.stderr == VIOLATION + "\n"


# --- origins point at the line that made each formula ----------------------------------
def _line_of(path: str, text: str) -> int:
    return next(i for i, line in enumerate((ROOT / path).read_text().splitlines(), 1)
                if line.strip().startswith(text))


def test_a_trees_own_resolution_is_the_origin_of_its_formulas() -> None:
    out = run("spec", "specs/traffic_light.yaml").stdout
    own = _line_of("specs/traffic_light.yaml", "resolution: {4: 0}")
    shared = _line_of("specs/traffic_light.yaml", "resolution: {4: intersection")
    spec = "specs/traffic_light.yaml"
    assert f"-- perception traction: resolution at c4 (distance 4) ({spec}:{own})" in out
    assert ("-- perception traction: new objects appear only at the horizon edge (or where still "
            f"unseen) (specs/traffic_light.yaml:{own})") in out
    assert f"-- perception light: resolution at c4 (distance 4) ({spec}:{shared})" in out
    perception = _line_of("specs/traffic_light.yaml", "perception:")
    assert ("-- perception light: initially nothing perceived (specs/traffic_light.yaml:"
            f"{perception})") in out


def test_compare_reports_every_bad_scenario_and_runs_nothing(here: Path) -> None:
    (here / "bad_scenario.yaml").write_text("name: s\n")
    r = run("compare", "bad.yaml", "scenarios/yield_sign.yaml", "bad_scenario.yaml",
            "--out", "res")
    assert r.exit_code == 2
    assert r.stderr.splitlines() == [
        'Error: bad.yaml:2: foo: unknown key "foo"; valid keys: name, description, spec, '
        "event, trials, seed, ground_truth, resolution, faults, placement, bad_actions, "
        "coupling, expect, drive, dynamics",
        'Error: bad_scenario.yaml:1: spec: missing required key "spec"']
    assert not (here / "res").exists()


@pytest.mark.parametrize("command", [
    ["verify", "specs/stop_sign.yaml"],
    ["play", "specs/stop_sign.yaml", "--trace", "specs/traces/stop_sign_approach.yaml"],
])
def test_a_controller_of_another_spec_names_the_synth_that_remakes_it(
        here: Path, command: list[str]) -> None:
    assert run("synth", "specs/work_zone.yaml", "--out", "w").exit_code == 0
    r = run(*command, "--controller", "w/work_zone.incremental.controller.json")
    assert r.exit_code == 2
    assert r.stderr == ("Error: w/work_zone.incremental.controller.json: was synthesized for a "
                        "different spec or variant (work_zone, incremental); run `incsym synth "
                        "specs/stop_sign.yaml --out w` again\n")
    assert run_advice(advice(r)[0]).exit_code == 0
    again = run(*command, "--controller", "w/stop_sign.incremental.controller.json")
    assert again.exit_code == 0, again.output


def test_verify_of_an_unrealizable_spec_points_to_its_counter_strategy(here: Path) -> None:
    assert run("synth", CONTRA, "--out", "ctl 2", "-q").exit_code == 1
    r = run("verify", CONTRA, "--out", "ctl 2")
    assert r.exit_code == 2
    assert r.stderr == (
        "Error: ctl 2/stop_sign_contradiction.incremental.controller.json: no such controller: "
        "the spec is unrealizable (incremental) and ctl 2/stop_sign_contradiction.incremental."
        "counterstrategy.json holds the environment's counter-strategy; check it with "
        f"`incsym verify {CONTRA} --counter --out 'ctl 2'`\n")
    [line] = advice(r)
    checked = run_advice(line)
    assert checked.exit_code == 0, checked.output
    assert "certified" in checked.stdout
