"""Every command output that README.md and docs/*.md show is the real command's output.

Each document runs in a fresh folder holding the shipped examples (what
`incsym examples DIR` copies: specs/, scenarios/, schemas/), so its relative
paths resolve as they do from a checkout. The markup and the normalizations
(``...`` for any lines, any duration for a duration, the checkout's folder
dropped) are those of `doccheck`, shared with docs/tutorial.md. A shown
output that drifts from the command fails here; ``INCSYM_UPDATE_GOLDEN=1``
rewrites the documents from a run.
"""

from __future__ import annotations

import re
import shlex
import shutil
from pathlib import Path
from typing import Any

import pytest
from doccheck import Command, expected_exit, incsym_args, matches, report, run_document, steps

from helpers import PEER_SPECS, ROOT
from incsym.examples import copy_examples

DOCS = [ROOT / "README.md", ROOT / "docs" / "guide.md", ROOT / "docs" / "json.md",
        ROOT / "docs" / "semantics.md", ROOT / "docs" / "architecture.md",
        ROOT / "docs" / "yaml-reference.md", ROOT / "docs" / "deploy.md", ROOT / "DEVELOPERS.md"]
TRIVIAL_UN = PEER_SPECS / "gr1c" / "tests" / "specs" / "trivial_un.spc"


def _corrupted_controller(workdir: Path) -> None:
    """The stop-sign controller answering `move` one step before the line (as test_verify)."""
    from incsym.model import load_spec
    from incsym.synth.controller import Controller, synthesize
    from incsym.translate import translate

    ctrl = synthesize(translate(load_spec(workdir / "specs" / "stop_sign.yaml"))).controller
    assert ctrl is not None
    aut = ctrl.aut
    acts = ["move", "attention", "slow_down", "prepare_to_stop", "stop"]

    def cube(values: dict[str, Any], primed: bool = False) -> Any:
        parts = []
        for k, v in values.items():
            n = k + ("'" if primed else "")
            parts.append((n if v else f"~ {n}") if aut.vars[k]["type"] == "bool"
                         else f"({n} = {v})")
        return aut.add_expr(" /\\ ".join(parts))

    before = {"sign": 4, "sign_cell": 5, **{a: a == "prepare_to_stop" for a in acts},
              "_goal": 0}
    here = cube(before) & cube({"sign": 4, "sign_cell": 6}, True)
    wrong = cube({**{a: a == "move" for a in acts}, "_goal": 0}, True)
    Controller(ctrl.game, (ctrl.impl & ~here) | (here & wrong), ctrl.init).save(
        Path("corrupted.controller.json"))


def _trivial_un(workdir: Path) -> None:
    if TRIVIAL_UN.is_file():
        shutil.copy(TRIVIAL_UN, workdir / "trivial_un.spc")


SETUPS = {"corrupted-controller": _corrupted_controller, "trivial_un.spc": _trivial_un}


def _skip_without_peer_file(cmd: Command) -> str | None:
    if "trivial_un.spc" in cmd.args and not Path("trivial_un.spc").is_file():
        return f"{TRIVIAL_UN} is absent"  # the peers' suite is not on this machine
    return None


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_shown_output_is_the_commands(doc: Path, tmp_path: Path,
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    """The fast suite: every block but those marked <!-- slow -->."""
    copy_examples(tmp_path)
    monkeypatch.chdir(tmp_path)
    failures = run_document(doc, tmp_path, SETUPS, _skip_without_peer_file, slow=False)
    assert failures == [], report(failures)


@pytest.mark.slow
@pytest.mark.parametrize("doc", [d for d in DOCS if "<!-- slow -->" in d.read_text()],
                         ids=lambda p: p.name)
def test_every_shown_output_with_the_slow_blocks(doc: Path, tmp_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    copy_examples(tmp_path)
    monkeypatch.chdir(tmp_path)
    failures = run_document(doc, tmp_path, SETUPS, _skip_without_peer_file)
    assert failures == [], report(failures)


@pytest.mark.parametrize("doc", [*DOCS, ROOT / "docs" / "tutorial.md"], ids=lambda p: p.name)
def test_every_block_says_what_it_is(doc: Path) -> None:
    """An untagged block could be an output nobody checks: every fence names its language."""
    text = doc.read_text()
    untagged = [text.count("\n", 0, m.start()) + 1
                for i, m in enumerate(re.finditer(r"^```(\w*)$", text, re.M))
                if i % 2 == 0 and not m.group(1)]
    assert untagged == [], f"{doc.name}: untagged blocks at lines {untagged}"


def test_the_readme_and_the_guide_show_the_outputs_they_promise() -> None:
    runs = [s.command.line for doc in ("README.md", "docs/guide.md")
            for s in steps((ROOT / doc).read_text()) if s.kind == "run" and s.command]
    for needle in ("$ incsym play ", "$ incsym compare --out incsym-out",
                   "$ incsym simulate ", "$ incsym explain ", "$ incsym table ",
                   "$ incsym analyze specs/stop_sign.yaml -v", "$ incsym batch",
                   "$ incsym verify specs/stop_sign.yaml --controller corrupted"):
        assert any(r.startswith(needle) for r in runs), needle


# --- the checker itself fails on drift -------------------------------------------------
def test_the_matcher_takes_only_the_documented_liberties() -> None:
    assert matches(["a", "...", "c", "...", "e"], ["a", "b", "c", "d", "d", "e"])
    assert matches(["a", "...", "c"], ["a", "c"])
    assert not matches(["a", "...", "c", "...", "e"], ["a", "b", "d", "e"])
    assert matches(["time  load 0.028s  (18 states, 0.001s)"],
                   ["time  load 1.500s  (18 states, 12.25s)"])
    assert not matches(["reachable  18 states"], ["reachable  19 states"])
    assert not matches(["mean s 3.79"], ["mean s 3.80"])
    assert matches(["spec incsym/examples/specs/a.yaml"],
                   [f"spec {ROOT}/incsym/examples/specs/a.yaml"])
    assert not matches(["a", "b"], ["a", "b", "c"])


def test_exit_codes_follow_the_shown_error_or_the_comment() -> None:
    (s1, s2, s3) = [s.command for s in steps(
        "```console\n$ incsym table x.yaml\nrow\n$ incsym spec y.yaml\nError: y.yaml: bad\n"
        "$ incsym explain z.yaml   # exit 1\n...\nError: z.yaml: unrealizable\n```\n")]
    assert s1 and s2 and s3
    assert [expected_exit(c) for c in (s1, s2, s3)] == [0, 2, 1]
    assert s3.args == ["explain", "z.yaml"]
    with pytest.raises(AssertionError, match="only incsym commands"):
        incsym_args("$ ls specs")
    hidden = steps("<!-- $ incsym synth a.yaml -->\n<!-- setup: corrupted-controller -->\n")
    assert [(s.kind, s.name) for s in hidden] == [("hidden", ""), ("setup",
                                                                    "corrupted-controller")]


def test_a_drifted_output_is_reported(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    copy_examples(tmp_path)
    monkeypatch.chdir(tmp_path)
    doc = tmp_path / "doc.md"
    doc.write_text("```console\n$ incsym table specs/work_zone.yaml\n"
                   "zone          always allowed  in some contexts\n"
                   "none          -               move_slow\n...\n```\n"
                   "```console\n$ incsym table specs/stop_sign.yaml --limit 2   # exit 1\n"
                   "...\n```\n")
    failures = run_document(doc, tmp_path)
    assert [(f.line.split("$ incsym ")[1], f.why) for f in failures] == [
        ("table specs/work_zone.yaml", "output differs"),
        ("table specs/stop_sign.yaml --limit 2   # exit 1", "exit 2, documented 1")]


@pytest.mark.parametrize("doc", [*DOCS, ROOT / "docs" / "tutorial.md"], ids=lambda p: p.name)
def test_every_incsym_line_of_a_shell_block_parses(doc: Path, tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """Commands shown without output (```sh blocks, e.g. the Quickstart) use today's options."""
    from test_cli_vocabulary import _argv, _parses

    copy_examples(tmp_path)
    monkeypatch.chdir(tmp_path)
    lines = [line for m in re.finditer(r"^```sh\n(.*?)```", doc.read_text(), re.M | re.S)
             for line in m.group(1).splitlines()]
    shown = [args for line in lines
             if (args := _argv(shlex.join(shlex.split(line, comments=True)))) is not None]
    for args in shown:
        _parses(args)
    assert "Note:" not in capsys.readouterr().err
    if doc.name == "README.md":
        assert len(shown) >= 15
