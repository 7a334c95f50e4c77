"""docs/tutorial.md, run end to end: its files are written and its commands run, in order.

The markup and the matching rules (exact output; ``...`` for any lines;
durations and the checkout's folder normalized; exit 0, or 2 when an
``Error:`` line is shown) are those of `doccheck`, shared with README.md and
the other documents (tests/test_docs.py). The counts quoted under "Where to
go next" are measured too. ``INCSYM_UPDATE_GOLDEN=1`` rewrites the outputs in
the document from a run.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from doccheck import incsym_args, report, run_document, steps

from helpers import ROOT
from incsym.cli import main

DOC = ROOT / "docs" / "tutorial.md"


def test_the_tutorial_runs_as_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert sum(s.kind == "run" for s in steps(DOC.read_text())) >= 10
    monkeypatch.chdir(tmp_path)
    failures = run_document(DOC, tmp_path)
    assert failures == [], report(failures)
    # the files it wrote are the ones the tutorial says it writes
    for name in ("crosswalk.yaml", "crosswalk_scenario.yaml", "approach.yaml",
                 "spec.schema.json", "results/results.json", "results/crosswalk.png",
                 "crosswalk_tree.png", "incsym-out/crosswalk.incremental.controller.json",
                 "crossing.yaml", "wait.yaml", "crossing_scenario.yaml",
                 "crossing_results/results.json",
                 "incsym-out/crossing.incremental.controller.json"):
        assert (tmp_path / name).is_file(), name


def test_only_incsym_commands_are_run_exactly_as_shown() -> None:
    assert incsym_args("$ incsym tree crosswalk.yaml -o 't 1.png'  # exit 0") == [
        "tree", "crosswalk.yaml", "-o", "t 1.png"]
    for line in ("$ cat crosswalk.yaml", "$ python -m incsym compare", "$ ", "$ incsymx a"):
        with pytest.raises(AssertionError, match="only incsym commands"):
            incsym_args(line)
    with pytest.raises(AssertionError, match="only incsym commands"):
        steps("```console\n$ incsym schema spec\n$ cat spec.schema.json\n```\n")


def test_the_counts_quoted_under_where_to_go_next_hold(tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    import json

    text = DOC.read_text()
    files = {s.name: s.body for s in steps(text) if s.kind == "file"}
    spec, scenario = files["crosswalk.yaml"], files["crosswalk_scenario.yaml"]
    bullet = text[text.index("## Where to go next"):].split("\n* ")[1].replace("\n", " ")
    assert bullet.startswith("Drop `perception.guaranteed`") and "scenario's `resolution`" in bullet
    every = re.search(r"the incremental car then slows gently in all (\d+) trials", bullet)
    hard = re.search(r"the baseline still brakes hard in (\d+)", bullet)
    assert every and hard, bullet
    # the variant the bullet describes: no guaranteed table, no scenario resolution
    exact = re.sub(r"\n  guaranteed: .*\n", "\n", spec)
    loose = re.sub(r"\nresolution:\n(  .*\n)+", "\n", scenario)
    assert "guaranteed" not in exact and "resolution" not in loose
    assert exact != spec and loose != scenario
    monkeypatch.chdir(tmp_path)
    Path("crosswalk.yaml").write_text(exact)
    Path("crosswalk_scenario.yaml").write_text(loose)
    r = CliRunner().invoke(main, ["compare", "crosswalk_scenario.yaml", "--out", "exact"])
    assert r.exit_code == 0, r.output
    (ev,) = json.loads(Path("exact/results.json").read_text())["events"]
    assert ev["trials"] == int(every.group(1))
    assert ev["systems"]["incremental"]["actions"] == {"slow_gently": int(every.group(1))}
    assert ev["systems"]["baseline"]["actions"]["brake_hard"] == int(hard.group(1))
