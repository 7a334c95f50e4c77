"""docs/cli.md is generated from the click commands, and README.md lists every command once.

``INCSYM_UPDATE_GOLDEN=1`` (or ``python -m incsym.cli.reference > docs/cli.md``)
rewrites docs/cli.md after a change to a command.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import click
import pytest

from helpers import ROOT
from incsym.cli import main
from incsym.cli import reference as ref

CLI_MD = ROOT / "docs" / "cli.md"
README = ROOT / "README.md"


def test_docs_cli_md_is_the_commands_reference() -> None:
    want = ref.reference()
    if os.environ.get("INCSYM_UPDATE_GOLDEN") == "1":  # pragma: no cover - maintenance
        CLI_MD.write_text(want)
        return
    assert CLI_MD.read_text() == want, ("docs/cli.md drifted from the commands; rewrite it "
                                        "with python -m incsym.cli.reference > docs/cli.md")


def test_the_reference_changes_when_a_command_does(monkeypatch: pytest.MonkeyPatch) -> None:
    """The check above would fail on drift: a changed help or a new option shows."""
    before = ref.reference()
    synth = main.commands["synth"]
    monkeypatch.setattr(synth, "help", (synth.help or "") + "\n\nOne more sentence.")
    assert ref.reference() != before
    monkeypatch.undo()
    opt = click.Option(["--brand-new"], is_flag=True, help="A new option.")
    monkeypatch.setattr(synth, "params", [*synth.params, opt])
    text = ref.reference()
    assert "--brand-new" in text and "| `--brand-new` | A new option | synth |" in text


def test_every_command_has_its_section_and_full_help() -> None:
    text = CLI_MD.read_text()
    for name in ref.commands():
        assert f"\n## incsym {name}\n" in text, name
        assert ref.help_text(name).rstrip("\n") in text, name
    assert "| 124 | time limit reached (--timeout) |" in text


def test_the_readme_is_one_page_with_one_line_per_command() -> None:
    text = README.read_text()
    assert text.count("\n") <= 300
    listed = re.findall(r"^\| \[`(\w+(?: \w+)?)`\]\(docs/cli\.md#[\w-]+\) \| [^|\n]+ \|$",
                        text, re.M)
    assert listed == [n for n in ref.commands() if " " not in n]
    assert "docs/cli.md" in text and "docs/json.md" in text


def test_the_readme_commands_table_is_generated() -> None:
    text = README.read_text()
    head = "<!-- commands: generated from the commands by incsym/cli/reference.py -->\n"
    assert head in text
    start = text.index(head) + len(head)
    end = text.index("\n\n", start) + 1
    assert text[start:end] == ref.readme_table()


def test_shell_completion_works_as_the_readme_says() -> None:
    text = README.read_text()
    for shell in ("bash", "zsh", "fish"):
        assert f"_INCSYM_COMPLETE={shell}_source incsym" in text
    exe = Path(sys.executable).with_name("incsym")
    src = subprocess.run([str(exe)], env={**os.environ, "_INCSYM_COMPLETE": "bash_source"},
                         capture_output=True, text=True, timeout=60, check=True).stdout
    assert "_incsym_completion()" in src and "complete " in src
    words = subprocess.run([str(exe)], env={**os.environ, "_INCSYM_COMPLETE": "bash_complete",
                                            "COMP_WORDS": "incsym sy", "COMP_CWORD": "1"},
                           capture_output=True, text=True, timeout=60, check=True).stdout
    assert words.split() == ["plain,synth"]


def _quickstart() -> list[str]:
    text = README.read_text()
    block = text.split("## Quickstart", 1)[1].split("```sh\n", 1)[1].split("```", 1)[0]
    import shlex

    return [shlex.join(shlex.split(line, comments=True)) for line in block.splitlines()
            if line.strip()]


def test_the_quickstart_leaves_the_checkout_first() -> None:
    lines = _quickstart()
    first = next(i for i, line in enumerate(lines) if "incsym" in line.split())
    assert lines[first] == "cd '$(mktemp -d)' '&&' incsym examples ."
    # every later output goes into the scratch folder's out/ or the current (scratch) folder
    for line in lines[first + 1:]:
        args = line.split()
        for flag in ("--out", "-o", "--junit", "--mealy"):
            if flag in args:
                target = args[args.index(flag) + 1]
                assert target == "out" or target.startswith("out/"), line


@pytest.mark.slow  # about 12 s: a dozen incsym processes
def test_the_quickstart_runs_in_a_scratch_folder(tmp_path: Path) -> None:
    """The cheap Quickstart commands, in order, in a folder `incsym examples .` filled: all
    work, and the only new top-level entry is out/ (the slow ones write there too)."""
    import shlex

    exe = Path(sys.executable).with_name("incsym")
    subprocess.run([str(exe), "examples", "."], cwd=tmp_path, check=True, capture_output=True,
                   timeout=120)
    before = {p.name for p in tmp_path.iterdir()}
    slow = ("compare", "batch", "sweep", "analyze", "simulate")
    for line in _quickstart():
        args = shlex.split(line)
        if args[0] != "incsym" or args[1] in slow:
            continue
        r = subprocess.run([str(exe), *args[1:]], cwd=tmp_path, capture_output=True,
                           text=True, timeout=300, env={**os.environ, "INCSYM_CACHE_DIR": ""})
        assert r.returncode == (1 if args[1] == "explain" else 0), (line, r.stderr)
    new = {p.name for p in tmp_path.iterdir()} - before
    assert new == {"out"}, new
    assert (tmp_path / "out" / "tree.svg").is_file() and (tmp_path / "out" / "spec.schema.json"
                                                           ).is_file()
