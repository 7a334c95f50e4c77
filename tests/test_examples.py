"""Shipped examples are package data: listed, copied, and the defaults run from any folder."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from click.testing import CliRunner

from helpers import ROOT
from incsym.cli import main
from incsym.examples import copy_examples, default_scenarios, list_examples, root

EXAMPLES = ROOT / "incsym" / "examples"
SHIPPED = sorted(p.relative_to(EXAMPLES).as_posix()
                 for p in [*EXAMPLES.rglob("*.yaml"), *EXAMPLES.glob("schemas/*.json")])


def test_the_examples_live_in_the_package_and_the_checkout_links_to_them() -> None:
    assert root() == ROOT / "incsym" / "examples"
    assert (ROOT / "specs").resolve() == root() / "specs"
    assert (ROOT / "scenarios").resolve() == root() / "scenarios"
    assert (ROOT / "schemas").resolve() == root() / "schemas"
    assert [e.rel for e in sorted(list_examples(), key=lambda e: e.rel)] == SHIPPED
    assert len(SHIPPED) == 27
    assert [p.name for p in default_scenarios()] == ["traffic_light.yaml", "yield_sign.yaml"]


def test_examples_lists_kind_path_and_what_each_shows() -> None:
    r = CliRunner().invoke(main, ["examples"])
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    stop = next(line for line in lines if "specs/stop_sign.yaml" in line)
    assert stop.split()[:2] == ["spec", "specs/stop_sign.yaml"]
    assert stop.endswith("Approach a stop sign with incremental perception: attention "
                             "on presence, slow down for red, prepare to stop for the hexagon, "
                             "stop at the line, go")
    kinds = [line.split("  ")[0].strip() for line in lines[:-1]]
    assert kinds == (["spec"] * 9 + ["unrealizable spec"] * 2 + ["trace"] * 6 + ["scenario"] * 7
                     + ["schema"] * 3)
    paper = next(line for line in lines if "stop_sign_paper.yaml" in line)
    assert paper.endswith("The stop sign of case study 1 on the paper's five cells, the sign in "
                          "the last one: presence, colour, shape, then the exact sign one cell "
                          "before the line")
    schema = next(line for line in lines if "schemas/spec.schema.json" in line)
    assert schema.split(None, 2)[2] == ("JSON Schema of an incsym spec: refinement trees of "
                                        "perception, a perception horizon, a cell layout, "
                                        "actions and rules of the road")
    # a spec without description shows its leading comment, not the schema line
    short = next(line for line in lines if "stop_sign_short_horizon.yaml" in line)
    assert short.endswith("Unrealizable on purpose: the stop-sign rules of specs/stop_sign.yaml "
                          "with a horizon of one cell")
    trace = next(line for line in lines if "stop_sign_baseline.yaml" in line)
    assert trace.endswith("The same approach seen by the baseline: nothing until the exact "
                          "sign is resolvable 2 cells ahead")
    assert lines[-1] == (f"shipped in {root()}; `incsym examples DIR` copies them into DIR")
    js = json.loads(CliRunner().invoke(main, ["examples", "--json"]).stdout)
    assert sorted(e["path"] for e in js["examples"]) == SHIPPED


def test_examples_dir_copies_everything_and_never_clobbers(tmp_path: Path) -> None:
    dest = tmp_path / "rb"
    r = CliRunner().invoke(main, ["examples", str(dest)])
    assert r.exit_code == 0, r.output
    assert r.stdout.splitlines() == [f"copied 27 files into {dest}",
                                     f"next: cd {dest} && incsym synth specs/stop_sign.yaml"]
    for rel in SHIPPED:
        assert (dest / rel).read_bytes() == (root() / rel).read_bytes()
    # the help and the docstring name every folder that DIR gets
    folders = sorted({rel.split("/")[0] for rel in SHIPPED})
    assert folders == ["scenarios", "schemas", "specs"]
    helped = CliRunner().invoke(main, ["examples", "--help"]).stdout
    for folder in folders:
        assert f"{folder}/" in helped and f"{folder}/" in (copy_examples.__doc__ or "")
    r = CliRunner().invoke(main, ["examples", str(dest)])
    assert r.stdout.splitlines()[0] == f"copied 0 files into {dest} (27 already there, unchanged)"
    edited = dest / "specs" / "stop_sign.yaml"
    edited.write_text(edited.read_text() + "# my edit\n")
    other = dest / "scenarios" / "yield_sign.yaml"
    other.unlink()
    r = CliRunner().invoke(main, ["examples", str(dest)])
    assert r.exit_code == 2
    assert r.stderr == (f"Error: {edited}: already exists with other content; nothing was "
                        "copied (use --force to overwrite, or choose an empty folder)\n")
    assert edited.read_text().endswith("# my edit\n") and not other.exists()
    r = CliRunner().invoke(main, ["examples", str(dest), "--force", "--json"])
    assert r.exit_code == 0
    assert sorted(json.loads(r.stdout)["written"]) == sorted([str(edited), str(other)])
    assert edited.read_bytes() == (root() / "specs/stop_sign.yaml").read_bytes()


def test_readme_commands_run_on_the_copies(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                           ) -> None:
    CliRunner().invoke(main, ["examples", str(tmp_path)])
    monkeypatch.chdir(tmp_path)
    # the copied spec prints exactly the golden text (same relative path, same lines)
    r = CliRunner().invoke(main, ["spec", "specs/stop_sign.yaml"])
    assert r.stdout == (ROOT / "tests/golden/stop_sign.incremental.txt").read_text()
    r = CliRunner().invoke(main, ["play", "specs/stop_sign.yaml", "--trace",
                                  "specs/traces/stop_sign_approach.yaml"])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(main, ["simulate", "scenarios/yield_sign.yaml", "--trials", "5"])
    assert r.exit_code == 0, r.output
    assert r.stdout.startswith("yield_sign (incremental): 5 trials, seed 2023\n")


def test_compare_and_batch_defaults_run_from_an_empty_folder(tmp_path: Path,
                                                              monkeypatch: pytest.MonkeyPatch
                                                              ) -> None:
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(main, ["compare", "--trials", "4", "--out", "out", "--quiet"])
    assert r.exit_code == 0, r.output
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    assert [e["name"] for e in res["events"]] == ["traffic_light", "yield_sign"]
    # relative `spec:` references of the shipped scenarios resolve inside the package
    assert res["events"][0]["spec"] == str(root() / "specs" / "traffic_light.yaml")
    assert res["events"][1]["scenario"] == str(root() / "scenarios" / "yield_sign.yaml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    r = CliRunner().invoke(main, ["batch", "--json", "-"])
    assert r.exit_code == 0, r.output
    items = json.loads(r.stdout)["items"]
    assert len(items) == 18 and all(item["ok"] for item in items)
    assert sum(len(item["testcases"]) for item in items) == 43
    assert {Path(item["path"]).parent for item in items} == {
        root() / "specs", root() / "specs" / "unrealizable", root() / "scenarios"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_the_wheel_carries_every_shipped_file(tmp_path: Path) -> None:
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(ROOT / "incsym", src / "incsym",
                    ignore=shutil.ignore_patterns("__pycache__"))
    # pip refuses --build-constraint (the Makefile exports it) with --no-build-isolation
    env = {k: v for k, v in os.environ.items() if k != "PIP_BUILD_CONSTRAINT"}
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                        "--no-build-isolation", "-w", str(tmp_path / "dist"), str(src)],
                       capture_output=True, text=True, timeout=300, env=env, check=False)
    assert r.returncode == 0, r.stderr
    (wheel,) = (tmp_path / "dist").glob("incsym-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for rel in SHIPPED:
        assert f"incsym/examples/{rel}" in names
    assert "incsym/expr/grammar.lark" in names and "incsym/py.typed" in names


# --- the help's example paths outside a checkout ------------------------------------------
HINT = ("; it names one of incsym's shipped examples, which are not in this folder: "
        "`incsym examples DIR` copies them into DIR, then run the command from inside DIR")


def test_every_example_path_of_the_helps_is_shipped() -> None:
    """The paths the `Examples:` sections use are the shipped ones, so the hint below
    covers each of them when it is run outside a checkout (after a pip install)."""
    from test_cli_vocabulary import _argv, commands, examples_of, help_of

    from incsym.examples import missing_hint

    paths = set()
    for name in ["", *commands()]:
        for line in examples_of(help_of(name)):
            for arg in _argv(line) or []:
                if arg.split("/")[0] in ("specs", "scenarios") and not arg.startswith("-"):
                    paths.add(arg)
    assert {"specs/stop_sign.yaml", "scenarios/yield_sign.yaml"} <= paths
    assert [p for p in sorted(paths) if missing_hint(Path(p)) != HINT] == []


@pytest.mark.parametrize("args", [
    ["synth", "specs/stop_sign.yaml", "--out", "o"],
    ["compare", "scenarios/yield_sign.yaml", "--trials", "2", "--out", "o"],
    ["play", "specs/stop_sign.yaml", "--trace", "specs/traces/stop_sign_approach.yaml"],
    ["explain", "specs/unrealizable/stop_sign_contradiction.yaml", "--out", "o"],
    ["batch", "specs"],
])
def test_an_example_path_outside_a_checkout_points_at_incsym_examples(
        args: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(main, args)
    assert (r.exit_code, r.stdout) == (2, "")
    assert r.stderr.startswith(f"Error: {args[1]}: no such file")
    assert r.stderr.endswith(f"{HINT}\n") and r.stderr.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_a_missing_path_that_names_no_example_gets_no_hint(tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    for rel in ("specs/my_spec.yaml", "../specs/stop_sign.yaml", "stop_sign.yaml"):
        r = CliRunner().invoke(main, ["synth", rel, "--out", "o"])
        assert (r.exit_code, r.stderr) == (2, f"Error: {rel}: no such file\n")
