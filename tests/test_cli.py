"""The command line as a user meets it: help, lazy imports, spec/tree/synth outputs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from helpers import ROOT, SPECS
from incsym.cli import main

COMMANDS = ["synth", "spec", "tree", "play", "compare", "simulate", "verify", "explain",
            "batch", "table", "analyze", "examples", "schema"]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help(command: str) -> None:
    r = CliRunner().invoke(main, [command, "--help"])
    assert r.exit_code == 0
    doc = r.stdout.split("Options:")[0]
    assert len(doc.split("\n", 2)[-1].strip()) > 20, "a sentence of help text"


def test_help_lists_every_command() -> None:
    r = CliRunner().invoke(main, ["--help"])
    for c in COMMANDS:
        assert f"  {c} " in r.stdout


def test_cli_start_imports_no_heavy_modules() -> None:
    code = ("import sys, incsym.cli; "
            "print(sorted(m for m in ('omega', 'tulip', 'dd', 'matplotlib', 'lark') "
            "if m in sys.modules))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       check=True)
    assert p.stdout.strip() == "[]"
    assert p.stderr == ""


def test_synth_takes_several_specs(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", *map(str, SPECS), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert r.stdout.count("realizable  yes") == len(SPECS)
    r = CliRunner().invoke(main, ["synth", *map(str, SPECS), "--json", "--out", str(tmp_path)])
    assert [d["spec"] for d in json.loads(r.stdout)["results"]] == [p.stem for p in SPECS]


def test_synth_exit_code_is_the_worst_of_several(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", "specs/stop_sign.yaml",
                                  "specs/unrealizable/stop_sign_short_horizon.yaml",
                                  "--out", str(tmp_path)])
    assert r.exit_code == 1
    assert r.stdout.count("realizable  yes") == 1 and "realizable  no" in r.stdout


def test_mealy_export_of_a_small_controller(tmp_path: Path) -> None:
    out = tmp_path / "m.dot"
    r = CliRunner().invoke(main, ["synth", "specs/stop_sign.yaml", "--mealy", str(out),
                                  "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    text = out.read_text()
    assert text.startswith('digraph "stop_sign_incremental_mealy"')
    assert 'label="sign=stop_sign@c0\\nstop"' in text
    assert "mealy       8 states" in r.stdout


def test_mealy_export_refuses_large_machines(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["synth", "specs/traffic_signs.yaml", "--mealy",
                                  str(tmp_path / "m.dot"), "--max-states", "20",
                                  "--out", str(tmp_path)])
    assert r.exit_code == 2
    assert "more than 20 states; keep the controller symbolic" in r.stderr
    assert not (tmp_path / "m.dot").exists()


def test_spec_json_lists_every_formula_with_origin() -> None:
    r = CliRunner().invoke(main, ["spec", "specs/stop_sign.yaml", "--to", "json"])
    d = json.loads(r.stdout)
    assert d["settings"] == {"moore": False, "plus_one": False, "qinit": "\\A \\E"}
    rules = [f for f in d["formulas"] if f["origin"]["kind"] == "rule"]
    assert {f["origin"]["name"] for f in rules} >= {"stop_at_the_line", "go_after_stopping"}
    assert all(f["origin"]["line"] for f in rules)


def test_spec_text_matches_golden() -> None:
    r = CliRunner().invoke(main, ["spec", "specs/stop_sign.yaml"])
    assert r.stdout == (ROOT / "tests/golden/stop_sign.incremental.txt").read_text()


def test_tree_dot_and_files(tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["tree", "specs/traffic_signs.yaml"])
    assert r.exit_code == 0
    assert '"regulatory_sign" -> "blue_square";' in r.stdout
    for ext, magic in (("svg", b"<?xml"), ("png", b"\x89PNG"), ("dot", b"digraph")):
        out = tmp_path / f"t.{ext}"
        r = CliRunner().invoke(main, ["tree", "specs/traffic_signs.yaml", "-o", str(out)])
        assert r.exit_code == 0, r.output
        assert out.read_bytes().startswith(magic)
    r = CliRunner().invoke(main, ["tree", "specs/stop_sign.yaml", "-o", str(tmp_path / "t.gif")])
    assert r.exit_code == 2 and 'unknown output type ".gif"' in r.stderr


def test_tree_probabilities_from_a_scenario() -> None:
    r = CliRunner().invoke(main, ["tree", "specs/yield_sign.yaml", "--probabilities",
                                  "scenarios/yield_sign.yaml"])
    assert r.exit_code == 0, r.output
    assert 'label="red_white_sign\\nP=0.75"' in r.stdout
    assert 'label="sign_present\\nP=1"' in r.stdout


def test_a_car_that_never_passes_is_a_located_simulation_error(tmp_path: Path) -> None:
    """The simulator's step limit: a light that is red in every world and never changes
    keeps the car at the line until the limit, and `simulate` says so (exit 1)."""
    text = (ROOT / "scenarios" / "traffic_light_cycle.yaml").read_text()
    text = text.replace("spec: ../specs/", f"spec: {ROOT / 'specs'}/")
    text = text[:text.index("dynamics:")] + text[text.index("bad_actions:"):text.index("expect:")]
    lines = [ln for ln in text.splitlines() if not ln.startswith("  light: {red_light: 0.45")]
    sc = tmp_path / "forever_red.yaml"
    red = "ground_truth:\n  light: {red_light: 1.0}"
    sc.write_text("\n".join(lines).replace("ground_truth:", red) + "\n")
    r = CliRunner().invoke(main, ["simulate", str(sc), "--trials", "2", "--no-cache"])
    assert (r.exit_code, r.stdout) == (1, "")
    assert r.stderr == (f"Error: {sc}: trial 0: the incremental car did not pass the target "
                        "within 28 steps (it stands still)\n")
