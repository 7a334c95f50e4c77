"""Run the commands a document shows and compare their output with what it shows.

One helper for every document (docs/tutorial.md, README.md, docs/*.md), so a
shown output that drifts from the real command fails the tests. The markup,
all of it plain Markdown that renders as usual:

* A ```` ```console ```` block holds one or more ``$ incsym ...`` lines, each
  followed by its expected output (stdout and stderr, as the terminal shows
  them). A ``$`` line that is not an incsym command is refused. A shell
  comment on a ``$`` line is ignored (``# exit N`` gives the expected exit
  code, see below).
* ``<!-- file: NAME -->`` right before a ```` ```yaml ```` block writes the
  block to NAME (later blocks of the same name replace it).
* ``<!-- $ incsym ... -->`` on a line of its own (outside a block) is a
  hidden set-up command: run where it stands, its output not compared, its
  exit code 0 or 1.
* ``<!-- setup: NAME -->`` on a line of its own calls the set-up NAME that
  the test passes in (e.g. one that writes a deliberately corrupted
  controller).
* ``<!-- slow -->`` on a line of its own marks the next ```` ```console ````
  block as slow: its commands run only in the slow suite (they must not set
  up anything later blocks need).

Expected output matches exactly, line by line, after these normalizations
(the only ones):

* a line ``...`` stands for any number of lines (also none); there may be
  several;
* every duration (a number with a decimal point followed by ``s``, as in
  ``0.012s``) matches any duration, since timings vary from run to run;
* the checkout's own folder, when a command prints it (an absolute path of
  the shipped examples when run from another folder), is dropped, so paths
  read as they do when run from the checkout.

Exit codes: a command whose shown output has no ``Error:`` line must exit 0.
One whose output has one must exit 2 (bad input), or the code named by a
``# exit N`` comment on its ``$`` line. ``INCSYM_UPDATE_GOLDEN=1`` rewrites the
shown outputs that differ from a run (keeping the head before the first ``...``
and the tail after the last).
"""

from __future__ import annotations

import os
import re
import shlex
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from click.testing import CliRunner

from helpers import ROOT
from incsym.cli import main

BLOCK = re.compile(
    r"(?:<!-- file: (?P<file>[^ ]+) -->\n)?```(?P<lang>\w*)\n(?P<body>.*?)```"
    r"|^<!-- \$ (?P<hidden>incsym [^\n]*?) -->$"
    r"|^<!-- setup: (?P<setup>[\w.-]+) -->$"
    r"|^<!-- (?P<slow>slow) -->$", re.S | re.M)
DURATION = re.compile(r"\d+\.\d+s\b")
EXIT = re.compile(r"#.*\bexit (\d+)\b")


@dataclass
class Command:
    line: str  # the ``$ `` line as shown
    args: list[str]
    expected: list[str] = field(default_factory=list)
    start: int = 0  # offset of the ``$`` line in the document
    end: int = 0  # offset after its last output line
    exit_code: int | None = None  # from ``# exit N``


@dataclass
class Step:
    kind: str  # "file", "run", "hidden", "setup"
    name: str = ""  # file name or set-up name
    body: str = ""  # file content
    command: Command | None = None
    slow: bool = False  # in a block after <!-- slow -->


def incsym_args(line: str) -> list[str]:
    """The arguments of the incsym command on a ``$ `` line; any other command is refused."""
    argv = shlex.split(line.removeprefix("$ "), comments=True)
    if not argv or argv[0] != "incsym":
        raise AssertionError(f"only incsym commands are run, and shown: {line!r}")
    return argv[1:]


def steps(text: str) -> list[Step]:
    """The document's files, commands and set-ups, in document order."""
    out: list[Step] = []
    slow = False
    for m in BLOCK.finditer(text):
        if m.group("slow"):
            slow = True
        elif m.group("hidden"):
            out.append(Step("hidden", command=Command(m.group("hidden"),
                                                      incsym_args(m.group("hidden")))))
        elif m.group("setup"):
            out.append(Step("setup", name=m.group("setup")))
        elif m.group("file"):
            assert m.group("lang") == "yaml", m.group("file")
            out.append(Step("file", name=m.group("file"), body=m.group("body")))
        elif m.group("lang") == "console":
            lines = m.group("body").splitlines()
            assert lines and lines[0].startswith("$ "), f"no command first: {lines[:1]}"
            offset = m.start("body")
            cmds: list[Command] = []
            for line in lines:
                if line.startswith("$ "):
                    code = EXIT.search(line)
                    cmds.append(Command(line, incsym_args(line), [], offset, offset,
                                        int(code.group(1)) if code else None))
                else:
                    cmds[-1].expected.append(line)
                offset += len(line) + 1
                cmds[-1].end = offset
            out += [Step("run", command=c, slow=slow) for c in cmds]
            slow = False
    return out


def normal(line: str) -> str:
    return DURATION.sub("Ts", line.replace(f"{ROOT}/", ""))


def matches(expected: list[str], got: list[str]) -> bool:
    """Whether `got` is `expected`, each ``...`` line standing for any lines."""
    if "..." not in expected:
        return [normal(x) for x in expected] == [normal(x) for x in got]
    i = expected.index("...")
    head, rest = expected[:i], expected[i + 1:]
    if len(got) < len(head) or not matches(head, got[:len(head)]):
        return False
    return any(matches(rest, got[j:]) for j in range(len(head), len(got) + 1))


def shown(expected: list[str], got: list[str]) -> list[str]:
    """`got` as the document shows it.

    Cut where it has ``...`` (before the first, after the last); a line that
    matches the shown one after normalization keeps the shown text.
    """
    got = [x.replace(f"{ROOT}/", "") for x in got]
    if "..." in expected:
        head = expected.index("...")
        tail = expected[::-1].index("...")
        return [*shown(expected[:head], got[:head]), "...",
                *(shown(expected[len(expected) - tail:], got[len(got) - tail:]) if tail else [])]
    return [e if i < len(expected) and normal(e := expected[i]) == normal(x) else x
            for i, x in enumerate(got)]


def expected_exit(cmd: Command) -> int:
    if cmd.exit_code is not None:
        return cmd.exit_code
    return 2 if any(x.startswith("Error:") for x in cmd.expected) else 0


@dataclass
class Failure:
    line: str
    why: str
    expected: list[str]
    got: list[str]


def run_document(doc: Path, workdir: Path,
                 setups: Mapping[str, Callable[[Path], None]] | None = None,
                 skip: Callable[[Command], str | None] | None = None,
                 slow: bool = True) -> list[Failure]:
    """Run every step of `doc` in `workdir` (the current folder); the failures.

    `skip(cmd)` may return a reason to leave one shown command out (a file the
    machine lacks); the caller reports it. With `slow` False, the blocks
    marked slow are left out.
    """
    text = doc.read_text()
    update = os.environ.get("INCSYM_UPDATE_GOLDEN") == "1"
    edits: list[tuple[int, int, str]] = []
    failures: list[Failure] = []
    assert Path.cwd() == workdir
    for step in steps(text):
        if step.kind == "file":
            Path(step.name).write_text(step.body)
            continue
        if step.kind == "setup":
            assert setups and step.name in setups, f"{doc.name}: no set-up {step.name!r}"
            setups[step.name](workdir)
            continue
        cmd = step.command
        assert cmd is not None
        if (skip is not None and skip(cmd) is not None) or (step.slow and not slow):
            continue
        r = CliRunner().invoke(main, cmd.args)
        got = r.output.splitlines()
        if step.kind == "hidden":
            if r.exit_code not in (0, 1):
                failures.append(Failure(cmd.line, f"set-up exit {r.exit_code}", [], got))
            continue
        if r.exit_code != expected_exit(cmd):
            failures.append(Failure(cmd.line, f"exit {r.exit_code}, documented "
                                    f"{expected_exit(cmd)}", cmd.expected, got))
        if update and not matches(cmd.expected, got):  # pragma: no cover - maintenance
            edits.append((cmd.start, cmd.end, cmd.line + "\n" + "".join(
                f"{x}\n" for x in shown(cmd.expected, got))))
        elif not matches(cmd.expected, got):
            failures.append(Failure(cmd.line, "output differs", cmd.expected, got))
    if update:  # pragma: no cover - maintenance
        for start, end, new in sorted(edits, reverse=True):
            text = text[:start] + new + text[end:]
        doc.write_text(text)
    return failures


def report(failures: list[Failure]) -> str:
    """The failures, readable in a pytest message: each command, why, and both outputs."""
    parts = []
    for f in failures:
        parts.append(f"\n{f.line}\n  {f.why}\n  --- documented\n"
                     + "".join(f"  {x}\n" for x in f.expected)
                     + "  --- printed\n" + "".join(f"  {x}\n" for x in f.got))
    return "".join(parts)
