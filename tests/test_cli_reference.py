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
