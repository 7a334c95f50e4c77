"""docs/tutorial.md, run end to end: its files are written and its commands run, in order.

A ```` ```yaml ```` block right after ``<!-- file: NAME -->`` is written to NAME
in an empty folder (later blocks of the same name replace it). Each line
``$ incsym ...`` of a ```` ```console ```` block is run there exactly as
written (a ``$`` line that is not an incsym command fails the test), and the
lines after it are its expected output (stdout and stderr): exactly, except
that a line ``...`` stands for any lines and the durations on ``time`` lines
may differ. A command whose output starts with ``Error:`` must exit 2, any
other 0. The counts quoted under "Where to go next" are measured too.
``INCSYM_UPDATE_GOLDEN=1`` rewrites the outputs in the document from a run.
"""

from __future__ import annotations

import os
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest
from click.testing import CliRunner

from helpers import ROOT
from incsym.cli import main

DOC = ROOT / "docs" / "tutorial.md"
FENCE = re.compile(r"(?:<!-- file: (?P<file>[^ ]+) -->\n)?```(?P<lang>\w+)\n(?P<body>.*?)```",
                   re.S)
TIME = re.compile(r"\d+\.\d+s")


@dataclass
class Command:
    args: list[str]
    expected: list[str]
    start: int  # offset of the block's body in the document
    end: int


def _steps(text: str) -> list[tuple[str, object]]:
    """("file", (name, content)) and ("run", Command) in document order."""
    out: list[tuple[str, object]] = []
    for m in FENCE.finditer(text):
        if m.group("file"):
            assert m.group("lang") == "yaml", m.group("file")
            out.append(("file", (m.group("file"), m.group("body"))))
        elif m.group("lang") == "console":
            lines = m.group("body").splitlines()
            assert lines and lines[0].startswith("$ "), f"no command first: {lines[:1]}"
            offset = m.start("body")
            cmds: list[Command] = []
            for line in lines:
                if line.startswith("$ "):
                    cmds.append(Command(_incsym_args(line), [], offset, offset))
                else:
                    cmds[-1].expected.append(line)
                offset += len(line) + 1
                cmds[-1].end = offset
            out += [("run", c) for c in cmds]
    return out


def _incsym_args(line: str) -> list[str]:
    """The arguments of the incsym command on a ``$ `` line; any other command is refused."""
    argv = shlex.split(line.removeprefix("$ "))
    if not argv or argv[0] != "incsym":
        raise AssertionError(f"only incsym commands are run, and shown: {line!r}")
    return argv[1:]


def _normal(line: str) -> str:
    return TIME.sub("Ts", line) if line.startswith(("time", "  time")) else line


def _matches(expected: list[str], got: list[str]) -> bool:
    if "..." in expected:
        i = expected.index("...")
        head, tail = expected[:i], expected[i + 1:]
        return (len(got) >= len(head) + len(tail) and _matches(head, got[:len(head)])
                and _matches(tail, got[len(got) - len(tail):]))
    return [_normal(x) for x in expected] == [_normal(x) for x in got]


def _shown(expected: list[str], got: list[str]) -> list[str]:
    """`got` as the document shows it: cut where the document has ``...``."""
    if "..." not in expected:
        return got
    i = expected.index("...")
    tail = len(expected) - i - 1
    return [*got[:i], "...", *got[len(got) - tail:]] if tail else [*got[:i], "..."]


def test_the_tutorial_runs_as_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    text = DOC.read_text()
    steps = _steps(text)
    assert sum(kind == "run" for kind, _ in steps) >= 10
    monkeypatch.chdir(tmp_path)
    update = os.environ.get("INCSYM_UPDATE_GOLDEN") == "1"
    edits: list[tuple[int, int, str]] = []
    failures = []
    for kind, step in steps:
        if kind == "file":
            name, body = step  # type: ignore[misc]
            Path(name).write_text(body)
            continue
        assert isinstance(step, Command)
        r = CliRunner().invoke(main, step.args)
        got = r.output.splitlines()
        want_error = bool(step.expected) and step.expected[0].startswith("Error:")
        assert r.exit_code == (2 if want_error else 0), (step.args, r.output)
        if update:  # pragma: no cover - maintenance
            line = text[step.start:text.index("\n", step.start) + 1]
            edits.append((step.start, step.end, line + "".join(
                f"{x}\n" for x in _shown(step.expected, got))))
        elif not _matches(step.expected, got):
            failures.append((step.args, step.expected, got))
    if update:  # pragma: no cover - maintenance
        for start, end, new in sorted(edits, reverse=True):
            text = text[:start] + new + text[end:]
        DOC.write_text(text)
    assert failures == []
    # the files it wrote are the ones the tutorial says it writes
    for name in ("crosswalk.yaml", "crosswalk_scenario.yaml", "approach.yaml",
                 "spec.schema.json", "results/results.json", "results/crosswalk.png",
                 "crosswalk_tree.png", "incsym-out/crosswalk.incremental.controller.json"):
        assert (tmp_path / name).is_file(), name


def test_only_incsym_commands_are_run_exactly_as_shown() -> None:
    assert _incsym_args("$ incsym tree crosswalk.yaml -o 't 1.png'") == [
        "tree", "crosswalk.yaml", "-o", "t 1.png"]
    for line in ("$ cat crosswalk.yaml", "$ python -m incsym compare", "$ ", "$ incsymx a"):
        with pytest.raises(AssertionError, match="only incsym commands"):
            _incsym_args(line)
    with pytest.raises(AssertionError, match="only incsym commands"):
        _steps("```console\n$ incsym schema spec\n$ cat spec.schema.json\n```\n")


def test_the_counts_quoted_under_where_to_go_next_hold(tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    import json

    text = DOC.read_text()
    files: dict[str, str] = {}
    for kind, step in _steps(text):
        if kind == "file":
            name, body = step  # type: ignore[misc]
            files[name] = body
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
