"""`incsym batch`: discovery, expectations, parallel items, timeouts, JUnit XML and JSON."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from click.testing import CliRunner

from incsym.batch import discover
from incsym.cli import main
from incsym.errors import ScenarioError
from incsym.examples import root
from incsym.scenario import load_scenario

SPECS = root() / "specs"
SCENARIOS = root() / "scenarios"


def _yield_folder(tmp: Path, trials: int, expect: str = "", name: str = "sc.yaml") -> Path:
    """A folder with the yield-sign spec and a scenario of `trials` trials naming it."""
    tmp.mkdir(parents=True, exist_ok=True)
    if not (tmp / "yield_sign.yaml").exists():
        shutil.copy(SPECS / "yield_sign.yaml", tmp / "yield_sign.yaml")
    text = (SCENARIOS / "yield_sign.yaml").read_text()
    text = text.replace("../specs/yield_sign.yaml", "yield_sign.yaml")
    text = text.replace("trials: 100", f"trials: {trials}")
    (tmp / name).write_text(text + expect)
    return tmp / name


def test_batch_over_the_shipped_examples_in_parallel_writes_junit_and_json(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # no specs/ here: the shipped examples
    r = CliRunner().invoke(main, ["batch", "--jobs", "2", "--junit", "out/report.xml",
                                  "--json", "out/batch.json"])
    assert r.exit_code == 0, r.output
    progress = [ln for ln in r.stderr.splitlines() if ln.startswith("[")]
    assert len(progress) == 18 and all(" ok  " in ln for ln in progress)
    assert r.stdout.splitlines()[-3] == "43 of 43 testcases as expected (18 of 18 items)"
    top = ET.parse(tmp_path / "out" / "report.xml").getroot()
    assert top.tag == "testsuites"
    assert (top.get("tests"), top.get("failures"), top.get("errors")) == ("43", "0", "0")
    cases = top.findall("testsuite/testcase")
    names = sorted((Path(c.get("classname", "")).name, c.get("name")) for c in cases)
    assert names.count(("yield_sign.yaml", "compare")) == 1
    assert ("stop_sign_contradiction.yaml", "baseline") in names
    assert {n for _, n in names} == {"incremental", "baseline", "compare"}
    assert not any(c.find("failure") is not None or c.find("error") is not None for c in cases)
    data = json.loads((tmp_path / "out" / "batch.json").read_text())
    assert data["ok"] and data["summary"]["testcases"] == 43
    tl = next(i for i in data["items"] if i["path"].endswith("scenarios/traffic_light.yaml"))
    # the scenario's own 100 trials and seed: the default compare numbers
    assert (tl["stats"]["trials"], tl["stats"]["seed"]) == (100, 2023)
    assert tl["stats"]["incremental"]["mean_s"] == pytest.approx(3.79, abs=0.005)
    assert "mean_wait" not in tl["stats"]["incremental"]  # a world that does not change
    # the three worlds that change: their waits are checked against their expect:
    for name in ("pedestrian_crossing", "traffic_light_cycle", "railway_crossing"):
        item = next(i for i in data["items"] if i["path"].endswith(f"scenarios/{name}.yaml"))
        compare = next(t for t in item["testcases"] if t["name"] == "compare")
        assert item["ok"] and "mean steps waited at the line <=" in compare["expected"]
    cycle = next(i for i in data["items"] if i["path"].endswith("traffic_light_cycle.yaml")
                 and i["kind"] == "scenario")
    assert cycle["stats"]["incremental"]["mean_wait"] == pytest.approx(2.74, abs=0.005)


def test_a_failing_expectation_fails_the_batch_with_its_reason(tmp_path: Path) -> None:
    _yield_folder(tmp_path, 40, "expect:\n  min_mean_s: {incremental: 3.5, baseline: 0.5}\n"
                  "  max_count: {baseline: {infeasible: 5}}\n  min_paired_difference: 1\n")
    spec = (SPECS / "stop_sign.yaml").read_text()
    (tmp_path / "stop.yaml").write_text(spec + "expect: unrealizable\n")
    line = spec.count("\n") + 1
    r = CliRunner().invoke(main, ["batch", str(tmp_path), "--junit",
                                  str(tmp_path / "j.xml")])
    assert r.exit_code == 1, r.output
    sc = tmp_path / "sc.yaml"
    n = sc.read_text().count("\n")
    why = (f"min_mean_s.incremental at {sc}:{n - 2}: expected incremental mean s >= 3.5, got "
           f"3.325 (95% CI [3.07, 3.58]); max_count.baseline.infeasible at {sc}:{n - 1}: "
           "expected baseline count of infeasible <= 5, got 12 (40 trials, seed 2023)")
    assert f"      because {why}\n" in r.stdout
    stop = tmp_path / "stop.yaml"
    why_stop = (f"expected unrealizable (expect: at {stop}:{line}), got realizable: a "
                "controller exists")
    assert f"      because {why_stop}\n" in r.stdout
    assert r.stderr.splitlines()[-1] == (
        f"Error: 2 of 3 items did not meet their expectations: {sc} (compare), {stop} "
        "(incremental, baseline)")
    top = ET.parse(tmp_path / "j.xml").getroot()
    assert (top.get("tests"), top.get("failures"), top.get("errors")) == ("7", "3", "0")
    failed = {(Path(c.get("classname", "")).name, c.get("name")): c.find("failure")
              for c in top.iter("testcase") if c.find("failure") is not None}
    assert set(failed) == {("sc.yaml", "compare"), ("stop.yaml", "incremental"),
                           ("stop.yaml", "baseline")}
    f = failed[("sc.yaml", "compare")]
    assert f is not None and f.get("message") == why


def test_an_unexpectedly_unrealizable_spec_names_its_minimal_core(tmp_path: Path) -> None:
    shutil.copy(SPECS / "unrealizable" / "stop_sign_contradiction.yaml", tmp_path / "c.yaml")
    r = CliRunner().invoke(main, ["batch", str(tmp_path / "c.yaml"), "--json", "-"])
    assert r.exit_code == 1
    item = json.loads(r.stdout)["items"][0]
    case = item["testcases"][0]
    assert case["got"] == "unrealizable"
    assert case["reason"].startswith("expected realizable (the default for a spec), got "
                                     "unrealizable: no controller meets the guarantees; "
                                     f"minimal core: {tmp_path / 'c.yaml'}:")
    assert case["detail"].startswith("minimal unrealizable core:\n  ")


def test_a_hanging_item_is_stopped_by_timeout_while_the_others_pass(tmp_path: Path) -> None:
    _yield_folder(tmp_path, 1_000_000, name="huge.yaml")  # hours of trials
    _yield_folder(tmp_path, 30, name="small.yaml")
    t0 = time.monotonic()
    r = CliRunner().invoke(main, ["batch", str(tmp_path), "--timeout", "3", "--jobs", "2",
                                  "--json", str(tmp_path / "b.json")])
    assert time.monotonic() - t0 < 30
    assert r.exit_code == 1, r.output
    data = json.loads((tmp_path / "b.json").read_text())
    by = {Path(i["path"]).name: i for i in data["items"]}
    assert by["small.yaml"]["ok"] and by["yield_sign.yaml"]["ok"]
    huge = by["huge.yaml"]["testcases"]
    assert [c["got"] for c in huge] == ["timed out"] * 3
    assert {c["reason"] for c in huge} == {"timed out: stopped after 3 s (--timeout)"}
    assert {c["kind"] for c in huge} == {"error"}


def test_discovery_tells_specs_scenarios_and_other_yaml_apart(tmp_path: Path) -> None:
    _yield_folder(tmp_path, 30)
    (tmp_path / "traces").mkdir()
    shutil.copy(SPECS / "traces" / "stop_sign_approach.yaml", tmp_path / "traces" / "t.yaml")
    (tmp_path / "ci.yml").write_text("stages: [test]\n")
    (tmp_path / "broken.yaml").write_text("trees: [\n")
    items, skipped = discover([tmp_path])
    assert [(i.kind, i.path.name) for i in items] == [("spec", "broken.yaml"),
                                                       ("scenario", "sc.yaml"),
                                                       ("spec", "yield_sign.yaml")]
    assert sorted(Path(s.shown).name for s in skipped) == ["ci.yml", "t.yaml"]


def test_symbolic_link_cycles_are_searched_once(tmp_path: Path) -> None:
    """Issue 23, row 3: two `ln -s . x` links made discovery exponential (os.walk followed
    every path x/y/x/... down to the kernel's link limit)."""
    import subprocess
    import sys

    shutil.copy(SPECS / "yield_sign.yaml", tmp_path / "yield_sign.yaml")
    (tmp_path / "sub").mkdir()
    (tmp_path / "x").symlink_to(".")
    (tmp_path / "y").symlink_to(".")
    (tmp_path / "sub" / "up").symlink_to("..")
    code = ("import sys; from pathlib import Path; from incsym.batch import discover; "
            "items, skipped = discover([Path(sys.argv[1])]); "
            "print(len(items), sorted(Path(s.shown).name for s in skipped))")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True,
                       text=True, timeout=60, check=True)
    assert r.stdout == "1 ['up', 'x', 'y']\n"
    _items, skipped = discover([tmp_path])
    assert {s.why for s in skipped} == {"a symbolic link to a folder searched already (a "
                                        "cycle, or a second way to it)"}


def test_discovery_is_bounded_by_the_timeout(tmp_path: Path) -> None:
    from incsym.errors import TimeLimitReached

    shutil.copy(SPECS / "yield_sign.yaml", tmp_path / "yield_sign.yaml")
    with pytest.raises(TimeLimitReached, match=r"^time limit reached while looking for specs "
                       r"under .*: 0 folders searched \(--timeout\); give fewer or smaller "
                       r"folders$"):
        discover([tmp_path], seconds=-1.0)
    assert len(discover([tmp_path], seconds=60)[0]) == 1


def test_a_fifo_among_the_items_never_blocks(tmp_path: Path) -> None:
    """Row 4: a `*.yaml` FIFO in a batch folder blocked discovery forever (it was opened
    for reading); named explicitly it is refused, found in a folder it is an item that
    fails with the loader's refusal."""
    import os

    os.mkfifo(tmp_path / "pipe.yaml")
    shutil.copy(SPECS / "yield_sign.yaml", tmp_path / "yield_sign.yaml")
    items, _ = discover([tmp_path])
    assert [(i.kind, i.path.name) for i in items] == [("spec", "pipe.yaml"),
                                                       ("spec", "yield_sign.yaml")]
    r = CliRunner().invoke(main, ["batch", str(tmp_path / "pipe.yaml")])
    assert (r.exit_code, r.stderr) == (2, f"Error: {tmp_path / 'pipe.yaml'}: is a FIFO (named "
                                          "pipe), not a regular file; incsym reads its inputs "
                                          "from regular files only; give a spec or a scenario "
                                          "file\n")


def test_bad_invocations_exit_2_with_one_error_line(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["batch", str(tmp_path / "nope")])
    assert r.exit_code == 2
    assert r.stderr == (f"Error: {tmp_path / 'nope'}: no such file or folder (give spec or "
                        "scenario files, or folders that hold them)\n")
    (tmp_path / "t.yaml").write_text("steps: []\n")
    r = CliRunner().invoke(main, ["batch", str(tmp_path / "t.yaml")])
    assert r.exit_code == 2
    assert r.stderr == (f"Error: {tmp_path / 't.yaml'}: a trace (for incsym play); give a "
                        "spec or a scenario\n")
    r = CliRunner().invoke(main, ["batch", "--jobs", "0"])
    assert r.exit_code == 2 and "Invalid value for '--jobs'" in r.stderr


@pytest.mark.parametrize(("expect", "message"), [
    ("expect: {min_mean: {incremental: 1}}",
     'expect.min_mean: unknown expectation "min_mean" (did you mean "min_mean_s"?); valid: '
     "min_mean_s, max_mean_s, min_paired_difference, max_count, min_count, "
     "min_mean_wait, max_mean_wait"),
    ("expect: {min_mean_s: {incremntal: 1}}",
     'expect.min_mean_s.incremntal: unknown system "incremntal" (did you mean '
     '"incremental"?); systems: baseline, incremental'),
    ("expect: {max_count: {baseline: {stop: 1}}}",
     'expect.max_count.baseline.stop: unknown action "stop"; actions: proceed, yield_in_4, '
     "yield_in_3, yield_in_2, yield_in_1, infeasible"),
    ("expect: {min_paired_difference: lots}",
     "expect.min_paired_difference: expected a number; got 'lots'"),
    ("coupling: loose",
     "coupling: expected nested or independent, or a mapping {tree: nested|independent}; got "
     "'loose'"),
])
def test_scenario_expect_and_coupling_are_checked_at_load(tmp_path: Path, expect: str,
                                                          message: str) -> None:
    sc = _yield_folder(tmp_path, 30, expect + "\n")
    line = sc.read_text().count("\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(sc)
    assert str(info.value) == f"{sc}:{line}: {message}"


def test_a_crashing_item_fails_alone_and_an_internal_error_exits_3(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import os
    import signal

    import incsym.batch.run as batch_run

    _yield_folder(tmp_path, 30, name="crash.yaml")
    _yield_folder(tmp_path, 30, name="bug.yaml")
    real = batch_run.run_item

    def run_item(item, cache=True):  # type: ignore[no-untyped-def]
        if item.path.name == "crash.yaml":  # as the kernel's OOM killer would
            os.kill(os.getpid(), signal.SIGKILL)
        if item.path.name == "bug.yaml" and os.environ.get("BUG"):
            raise RuntimeError("boom")
        return real(item, cache)

    monkeypatch.setattr(batch_run, "run_item", run_item)  # the forked children inherit it
    r = CliRunner().invoke(main, ["batch", str(tmp_path), "--json", "-"])
    assert r.exit_code == 1, r.output
    by = {Path(i["path"]).name: i for i in json.loads(r.stdout)["items"]}
    assert by["bug.yaml"]["ok"] and by["yield_sign.yaml"]["ok"]
    crash = by["crash.yaml"]["testcases"]
    assert {(c["got"], c["reason"], c["kind"]) for c in crash} == {
        ("crashed", "crashed: the process running it was killed by SIGKILL", "error")}
    monkeypatch.setenv("BUG", "1")
    r = CliRunner().invoke(main, ["batch", str(tmp_path / "bug.yaml"), "--junit",
                                  str(tmp_path / "j.xml"), "-q"])
    assert r.exit_code == 3
    assert r.stderr.splitlines()[-1] == (
        f"Error: internal error in 1 of 1 items ({tmp_path / 'bug.yaml'}); this is a bug in "
        "incsym 0.1.0: please report it with the files (-v shows the traceback)")
    err = ET.parse(tmp_path / "j.xml").getroot().find("testsuite/testcase/error")
    assert err is not None
    assert err.get("message") == ("internal error (RuntimeError: boom); this is a bug in "
                                  "incsym, please report it")


def test_the_parent_imports_what_each_forked_item_needs() -> None:
    """Children fork from a warm parent: an item imports none of incsym's modules again."""
    code = """
import sys
from pathlib import Path
from incsym.batch.discover import discover
from incsym.batch.item import run_item
from incsym.batch.run import warm_up
found = discover([Path("specs/stop_sign.yaml"), Path("specs/unrealizable"),
                  Path("scenarios/traffic_light.yaml")])
items, _ = found
warm_up(items)
before = set(sys.modules)
for it in items:
    run_item(it, cache=False)
print(sorted(m for m in set(sys.modules) - before if m.startswith(("incsym", "dd", "yaml"))))
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert p.stdout.strip() == "[]", p.stdout


def test_a_file_that_fails_to_load_is_a_junit_error_with_its_own_exit_code(
        tmp_path: Path) -> None:
    """A broken file is bad input (exit 2, JUnit <error>), not a negative verdict (exit 1)."""
    shutil.copy(SPECS / "stop_sign.yaml", tmp_path / "stop.yaml")
    (tmp_path / "broken.yaml").write_text("name: broken\ntrees: [{name: t, root: a}]\n"
                                          "perception: {horizon: 4, no_such_key: 1}\n")
    r = CliRunner().invoke(main, ["batch", str(tmp_path), "--junit", str(tmp_path / "j.xml"),
                                  "--json", str(tmp_path / "b.json")])
    assert r.exit_code == 2, r.output
    assert r.stderr.splitlines()[-1].startswith("Error: 1 of 2 items could not be used (bad "
                                                f"input: {tmp_path / 'broken.yaml'})")
    top = ET.parse(tmp_path / "j.xml").getroot()
    assert (top.get("failures"), top.get("errors")) == ("0", "2")
    broken = [c for c in top.iter("testcase") if c.get("classname", "").endswith("broken.yaml")]
    assert len(broken) == 2
    assert all(c.find("failure") is None for c in broken)
    errors = [c.find("error") for c in broken]
    assert all(e is not None and e.get("type") == "bad input" for e in errors)
    assert "missing required top-level key" in (errors[0].get("message") or "")  # type: ignore[union-attr]
    data = json.loads((tmp_path / "b.json").read_text())
    got = {(Path(i["path"]).name, c["got"], c["kind"]) for i in data["items"]
           for c in i["testcases"] if not c["ok"]}
    assert got == {("broken.yaml", "bad input", "error")}
    # a negative verdict beside it is still a <failure>, and bad input still wins: exit 2
    (tmp_path / "stop.yaml").write_text((SPECS / "stop_sign.yaml").read_text()
                                        + "expect: unrealizable\n")
    r = CliRunner().invoke(main, ["batch", str(tmp_path), "--junit", str(tmp_path / "j.xml")])
    assert r.exit_code == 2
    top = ET.parse(tmp_path / "j.xml").getroot()
    assert (top.get("failures"), top.get("errors")) == ("2", "2")
    (tmp_path / "broken.yaml").unlink()
    assert CliRunner().invoke(main, ["batch", str(tmp_path)]).exit_code == 1
