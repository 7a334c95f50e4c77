"""Every JSON document has `format_version` and `command` first, one shape per command, and
its keys documented in docs/json.md (the section of its command)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from helpers import ROOT
from incsym.cli import main
from incsym.examples import copy_examples
from incsym.jsondoc import FORMAT_VERSION

DOC = (ROOT / "docs" / "json.md").read_text()
STOP = "specs/stop_sign.yaml"
CONTRA = "specs/unrealizable/stop_sign_contradiction.yaml"
YIELD = "scenarios/yield_sign.yaml"

#: command -> the arguments of a cheap run that prints its JSON on stdout
RUNS: dict[str, list[list[str]]] = {
    "synth": [["synth", STOP, "--json", "--out", "o"], ["synth", CONTRA, "--json", "--out", "o"]],
    "export": [["export", STOP, "--to", "python", "--out", "x", "--json"]],
    "verify": [["verify", STOP, "--json", "--out", "o"],
               ["verify", CONTRA, "--counter", "--json", "--out", "o"],
               ["verify", STOP, "--code", "x/stop_sign.py", "--json"]],
    "explain": [["explain", CONTRA, "--json", "--out", "o"]],
    "play": [["play", STOP, "--trace", "specs/traces/stop_sign_approach.yaml", "--json"]],
    "table": [["table", "specs/work_zone.yaml", "--json"]],
    "analyze": [["analyze", "specs/work_zone.yaml", "--json"]],
    "spec": [["spec", "specs/work_zone.yaml", "--json"]],
    "examples": [["examples", "--json"], ["examples", "copied", "--json"]],
    "simulate": [["simulate", YIELD, "--json", "--trials", "3"]],
    "compare": [["compare", YIELD, "--json", "--trials", "3", "--out", "c"]],
    "batch": [["batch", "specs/work_zone.yaml", "--json", "-"]],
    "sweep": [["sweep", YIELD, "--param", "resolution.sign.sign_present.4=0.2", "--trials",
               "3", "--json", "--out", "sw"]],
}


def section(command: str) -> str:
    """The text of docs/json.md's section `## command`."""
    m = re.search(rf"^## {command}\n(.*?)(?=^## |\Z)", DOC, re.M | re.S)
    assert m is not None, f"docs/json.md has no section for {command}"
    return m.group(1)


def keys(doc: dict[str, Any]) -> set[str]:
    """The top-level keys, and those of each `results` entry."""
    out = set(doc)
    for entry in doc.get("results", []) if isinstance(doc.get("results"), list) else []:
        if isinstance(entry, dict):
            out |= set(entry)
    return out


@pytest.fixture(scope="module")
def outputs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[dict[str, Any]]]:
    import os

    where = tmp_path_factory.mktemp("json-docs")
    copy_examples(where)
    old = Path.cwd()
    os.chdir(where)
    try:
        CliRunner().invoke(main, ["synth", CONTRA, "--out", "o", "-q"])  # for verify --counter
        got: dict[str, list[dict[str, Any]]] = {}
        for command, runs in RUNS.items():
            for args in runs:
                r = CliRunner().invoke(main, args)
                assert r.exit_code in (0, 1), (args, r.output)
                assert r.stdout.startswith("{"), (args, r.output)
                got.setdefault(command, []).append(json.loads(r.stdout))
        return got
    finally:
        os.chdir(old)


@pytest.mark.parametrize("command", list(RUNS))
def test_every_document_is_versioned_and_documented(
        command: str, outputs: dict[str, list[dict[str, Any]]]) -> None:
    text = section(command)
    for doc in outputs[command]:
        assert list(doc)[:2] == ["format_version", "command"]
        assert (doc["format_version"], doc["command"]) == (FORMAT_VERSION, command)
        missing = sorted(k for k in keys(doc) if not re.search(rf"\b{k}\b", text))
        assert missing == [], f"docs/json.md, ## {command}, does not name {missing}"


def test_the_checked_commands_are_every_command_with_json() -> None:
    from incsym.cli.reference import commands

    takes = {name for name, cmd in commands().items()
             if any("--json" in getattr(p, "opts", []) for p in cmd.params)}
    # bench takes minutes and drive needs SUMO: their sections name their keys
    assert takes - set(RUNS) == {"bench", "drive"}
    for command in ("bench", "drive"):
        assert re.search(rf"format_version, command: \"{command}\"", section(command))


def test_several_inputs_give_the_shape_of_one(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    copy_examples(tmp_path)
    monkeypatch.chdir(tmp_path)
    for command in ("synth", "verify"):
        if command == "verify":
            CliRunner().invoke(main, ["synth", STOP, "specs/yield_sign.yaml", "-q"])
        one = json.loads(CliRunner().invoke(main, [command, STOP, "--json"]).stdout)
        two = json.loads(CliRunner().invoke(main, [command, STOP, "specs/yield_sign.yaml",
                                                   "--json"]).stdout)
        assert list(one) == list(two) == ["format_version", "command", "results"]
        assert len(one["results"]) == 1 and len(two["results"]) == 2
        assert set(one["results"][0]) == set(two["results"][1])
        bad = CliRunner().invoke(main, [command, "nosuch.yaml", "--json"])
        assert bad.exit_code == 2
        assert json.loads(bad.stdout)["results"][0]["exit_code"] == 2


def test_simulate_output_file_is_versioned(tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    copy_examples(tmp_path)
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(main, ["simulate", YIELD, "--trials", "2", "-o", "t.json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(Path("t.json").read_text())
    assert list(doc)[:2] == ["format_version", "command"]
    assert len(doc["trials"]) == 2 and "steps" in doc["trials"][0]
    assert "trials: [{trial, ground_truth, first_cell, s,\nchosen, steps}]" in section("simulate")
