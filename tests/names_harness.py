"""A tiny spec whose every name can be replaced, and every command run on it.

`write_case(folder, names)` writes the spec, a trace, a scenario, an
unrealizable twin and a batch folder; `run_all(folder)` runs every command
that takes a spec (synth with --cross-check, --engine tulip, verify, play,
explain on both twins, table, analyze, tree, compare, simulate, batch) and
returns, per command, what must not depend on the names: the exit code and a
few numbers. The spec has 6 state bits, so gr1py decides it in about a second.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from click.testing import CliRunner

from incsym.cli import main

CANONICAL: dict[str, str] = {
    "spec": "tiny", "tree": "obj", "root": "seen", "leaf": "known", "lv0": "coarse",
    "lv1": "fine", "far": "far", "near": "near", "go": "go", "halt": "halt", "here": "here",
    "r1": "r1", "r2": "r2", "r3": "r3", "r4": "r4", "r5": "r5", "scenario": "tinysc",
}
ROLES = tuple(CANONICAL)


def spec_doc(n: dict[str, str], unrealizable: bool = False) -> dict[str, Any]:
    """The tiny spec (realizable, not vacuous) with the names `n`."""
    safety = [
        {"name": n["r2"], "formula": f"X({n['here']}) & !{n['here']} -> X({n['halt']})"},
        {"name": n["r3"], "formula": f"{n['here']} & {n['halt']} -> X({n['go']})"},
        {"name": n["r5"], "formula": f"X(!{n['here']}) -> X({n['go']})"},
    ]
    if unrealizable:  # the car may never halt at the object, but must
        safety.append({"name": n["r1"] + "_never", "formula": f"X({n['here']}) -> X({n['go']})"})
    return {
        "name": n["spec"],
        "trees": [{"name": n["tree"], "root": n["root"], "levels": [n["lv0"], n["lv1"]],
                   "children": {n["root"]: [n["leaf"]]}}],
        "perception": {"horizon": 1, "resolution": {1: n["lv0"], 0: n["lv1"]}},
        "layout": {"cells": [n["far"], n["near"]], "edges": [[n["far"], n["near"]]],
                   "target": n["near"]},
        "actions": {"names": [n["go"], n["halt"]], "exclusive": "exactly_one",
                    "stationary": n["halt"]},
        "define": {n["here"]: f"{n['leaf']}@0"},
        "rules": {"env_prog": [{"name": n["r1"], "formula": f"!{n['root']}"}],
                  "sys_safety": safety,
                  "sys_prog": [{"name": n["r4"], "formula": n["go"]}]},
    }


def _dump(path: Path, doc: Any) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True), encoding="utf-8")
    return path


@dataclass(frozen=True)
class Case:
    folder: Path
    spec: Path
    unreal: Path
    trace: Path
    scenario: Path
    batch: Path


def write_case(folder: Path, n: dict[str, str]) -> Case:
    spec = _dump(folder / "spec.yaml", spec_doc(n))
    unreal = _dump(folder / "unrealizable" / "spec.yaml", spec_doc(n, unrealizable=True))
    trace = _dump(folder / "trace.yaml", {"steps": [{}, {}, {n["tree"]: f"{n['root']}@{n['far']}"},
                                                    {n["tree"]: f"{n['leaf']}@{n['near']}"}]})
    scenario = _dump(folder / "scenario.yaml", {
        "name": n["scenario"], "spec": "spec.yaml", "trials": 3, "seed": 1,
        "ground_truth": {n["tree"]: {n["leaf"]: 1.0}}})
    batch = folder / "batch"
    _dump(batch / "spec.yaml", spec_doc(n))
    _dump(batch / "unrealizable" / "spec.yaml", spec_doc(n, unrealizable=True))
    return Case(folder, spec, unreal, trace, scenario, batch)


def invoke(args: list[str]) -> Any:
    """Run one command in-process; no exception may escape the CLI."""
    r = CliRunner().invoke(main, args)
    assert r.exception is None or isinstance(r.exception, SystemExit), (args, repr(r.exception))
    check_output(args, r.exit_code, r.output)
    return r


def check_output(args: list[str], code: int, output: str) -> None:
    """No traceback, no internal error; at most one `Error:` line, and it comes last."""
    assert "Traceback" not in output, (args, output)
    assert code not in (3,), (args, output)
    errors = [ln for ln in output.splitlines() if ln.startswith("Error:")]
    assert len(errors) <= 1, (args, output)
    if errors:
        assert output.rstrip("\n").splitlines()[-1] == errors[0], (args, output)
    if code != 0 and args[0] not in ("batch", "explain"):
        assert errors, (args, code, output)


def _num(pattern: str, text: str) -> str | None:
    m = re.search(pattern, text)
    return m.group(1) if m else None


def run_all(c: Case) -> dict[str, Any]:
    """Every command on the case; the name-independent part of each outcome."""
    out = c.folder / "out"
    got: dict[str, Any] = {}
    r = invoke(["spec", str(c.spec), "--to", "json"])
    got["spec"] = (r.exit_code, len(json.loads(r.stdout)["formulas"]) if r.exit_code == 0
                   else None)
    for variant in ([], ["--baseline"]):
        key = "".join(variant)
        r = invoke(["synth", str(c.spec), "--cross-check", "--out", str(out), *variant])
        got[f"synth{key}"] = (r.exit_code, _num(r"strategy\s+(\d+) BDD nodes", r.stdout),
                              _num(r"cross-check (.*)", r.stdout))
        r = invoke(["verify", str(c.spec), "--out", str(out), *variant])
        got[f"verify{key}"] = (r.exit_code, _num(r"reachable\s+(\d+)", r.stdout))
    r = invoke(["synth", str(c.spec), "--engine", "tulip", "--out", str(out)])
    got["tulip"] = (r.exit_code, _num(r"realizable\s+(\w+)", r.stdout))
    actions = yaml.safe_load(c.spec.read_text(encoding="utf-8"))["actions"]["names"]
    r = invoke(["play", str(c.spec), "--trace", str(c.trace), "--json"])
    got["play"] = (r.exit_code, [[actions.index(a) for a in s["actions"]]
                                 for s in json.loads(r.stdout)["steps"]]
                      if r.exit_code == 0 else None)
    r = invoke(["play", str(c.spec), "--trace", str(c.trace), "--controller",
                str(out / f"{spec_name(c)}.incremental.controller.json")])
    got["play_saved"] = r.exit_code
    r = invoke(["explain", str(c.spec), "--out", str(out)])
    got["explain"] = r.exit_code
    r = invoke(["explain", str(c.unreal), "--out", str(out)])
    got["explain_unreal"] = (r.exit_code, _num(r"core \((\d+ of \d+)", r.stdout))
    r = invoke(["synth", str(c.unreal), "--cross-check", "--out", str(out)])
    got["synth_unreal"] = (r.exit_code, _num(r"cross-check (.*)", r.stdout))
    counterplay = out / f"{spec_name(c)}.incremental.counterplay.yaml"
    if counterplay.exists():
        got["play_counterplay"] = invoke(["play", str(c.spec), "--trace",
                                          str(counterplay)]).exit_code
    r = invoke(["table", str(c.spec), "--json"])
    got["table"] = (r.exit_code, len(json.loads(r.stdout)) if r.exit_code == 0 else None)
    r = invoke(["analyze", str(c.spec), "--json"])
    got["analyze"] = (r.exit_code, [(a["outcome"], a["min_horizon"])
                                    for a in json.loads(r.stdout)["results"]]
                      if r.exit_code == 0 else None)
    got["tree"] = invoke(["tree", str(c.spec), "-o", str(c.folder / "tree.svg")]).exit_code
    r = invoke(["compare", str(c.scenario), "--json", "--out", str(out)])
    got["compare"] = (r.exit_code, [e["systems"]["incremental"]["mean_s"]
                                    for e in json.loads(r.stdout)["events"]]
                      if r.exit_code == 0 else None)
    got["simulate"] = invoke(["simulate", str(c.scenario)]).exit_code
    r = invoke(["batch", str(c.batch), "--json", "-", "--jobs", "1"])
    got["batch"] = (r.exit_code, [(case["name"], case["got"])
                                  for item in json.loads(r.stdout)["items"]
                                  for case in item["testcases"]])
    return got


def _run_all_in(folder: str, names: dict[str, str]) -> dict[str, Any]:
    return run_all(write_case(Path(folder), names))


def isolated(fn: Any, *args: Any) -> Any:
    """`fn(*args)` in a forked child process, so the BDD managers it makes (which
    incsym keeps for the life of a process: about 600 MB for one `run_all`) go
    when the child ends. Exceptions (failed asserts) come back to the caller."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    ctx = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
        return pool.submit(fn, *args).result()


def run_all_isolated(folder: Path, names: dict[str, str]) -> dict[str, Any]:
    """`run_all` on `write_case(folder, names)`, in a forked child (`isolated`)."""
    return isolated(_run_all_in, str(folder), names)


def spec_name(c: Case) -> str:
    return str(yaml.safe_load(c.spec.read_text(encoding="utf-8"))["name"])
