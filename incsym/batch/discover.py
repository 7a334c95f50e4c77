"""Find the specs and scenarios of a batch, telling them apart by their content.

A YAML file whose top level is a mapping with ``trees`` is a spec, one with
``ground_truth`` or ``spec`` a scenario, one with ``steps`` a trace (skipped:
traces belong to `incsym play`). gr1c and slugs files (``.spc``,
``.slugsin``, ``.structuredslugs``) are specs. A YAML file that cannot be
parsed counts as a spec, so its error fails the batch instead of hiding it;
other YAML files (a CI configuration, say) are skipped and listed as such.

Folders are searched through symbolic links, each real folder once: a link
back to a folder already searched (``ln -s . x``, a link to a parent) is
listed as skipped instead of searched again, so discovery is linear in the
folders' entries, and it stops at a deadline (`discover`'s `seconds`, the
batch's ``--timeout``). Nothing found is opened for reading unless it is a
regular file (`incsym.inputs`): a FIFO or device named ``*.yaml`` becomes an
item that fails with the loader's refusal, never a read that blocks.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import yaml

from incsym.errors import IncsymError, TimeLimitReached

Kind = Literal["spec", "scenario"]
YAML_SUFFIXES = (".yaml", ".yml")
FOREIGN_SUFFIXES = (".spc", ".slugsin", ".structuredslugs")
#: The testcases of an item, by kind (JUnit: one per item and variant).
TESTCASES: dict[Kind, tuple[str, ...]] = {
    "spec": ("incremental", "baseline"),
    "scenario": ("incremental", "baseline", "compare"),
}


@dataclass(frozen=True)
class Item:
    """One file of the batch: what it is and how it is shown."""

    kind: Kind
    path: Path
    shown: str  # the path as the user reaches it (relative when below the working folder)

    @property
    def testcases(self) -> tuple[str, ...]:
        return TESTCASES[self.kind]


@dataclass(frozen=True)
class Skipped:
    """A file found under a folder that is neither a spec nor a scenario."""

    shown: str
    why: str


def classify(path: Path) -> tuple[Kind | None, str]:
    """What `path` holds: (`spec` | `scenario` | None, why it is skipped)."""
    if path.suffix in FOREIGN_SUFFIXES:
        return "spec", ""
    from incsym import limits
    from incsym.inputs import InputProblem, read_file

    try:
        doc = yaml.safe_load(read_file(path, limits.current().max_input_bytes))
    except (InputProblem, yaml.YAMLError, ValueError, RecursionError):
        return "spec", ""  # the loader will say what is wrong with it
    if not isinstance(doc, dict):
        return "spec", ""
    if "trees" in doc:
        return "spec", ""
    if "ground_truth" in doc or "spec" in doc:
        return "scenario", ""
    if "steps" in doc:
        return None, "a trace (for incsym play)"
    return None, "not an incsym spec or scenario (no trees:, spec: or ground_truth:)"


def _shown(path: Path) -> str:
    here = os.path.abspath(path)
    rel = os.path.relpath(here, os.getcwd())
    return str(path) if not os.path.isabs(path) else (here if rel.startswith("..") else rel)


def _files(folder: Path, deadline: float | None, seen: set[tuple[int, int]],
           skipped: list[Skipped]) -> list[Path]:
    """The spec-like files under `folder`, each real folder searched once (see the module)."""
    out: list[Path] = []
    stack = [folder]
    while stack:
        if deadline is not None and time.monotonic() > deadline:
            raise TimeLimitReached(f"time limit reached while looking for specs under "
                                   f"{_shown(folder)}: {len(seen)} folders searched "
                                   "(--timeout); give fewer or smaller folders")
        here = stack.pop()
        try:
            st = os.stat(here)
            entries = sorted(os.scandir(here), key=lambda e: e.name)
        except OSError as exc:
            skipped.append(Skipped(_shown(here), f"cannot search the folder: "
                                   f"{exc.strerror or exc}"))
            continue
        key = (st.st_dev, st.st_ino)
        if key in seen:
            skipped.append(Skipped(_shown(here), "a symbolic link to a folder searched "
                                   "already (a cycle, or a second way to it)"))
            continue
        seen.add(key)
        subdirs = []
        for e in entries:
            if e.name.startswith("."):
                continue
            try:
                e.name.encode("utf-8")
            except UnicodeEncodeError:  # reached the UTF-8 report as UnicodeEncodeError
                shown = os.fsencode(_shown(Path(e.path))).decode("utf-8", "backslashreplace")
                skipped.append(Skipped(shown, "the name is not valid UTF-8; incsym writes "
                                       "item names into UTF-8 reports: rename it"))
                continue
            try:
                is_dir = e.is_dir()  # follows links
            except OSError:
                is_dir = False
            if is_dir:
                subdirs.append(Path(e.path))
            elif e.name.endswith(YAML_SUFFIXES) or e.name.endswith(FOREIGN_SUFFIXES):
                out.append(Path(e.path))
        stack.extend(reversed(subdirs))  # depth first, in name order
    return out


def default_paths() -> list[Path]:
    """``specs/`` and ``scenarios/`` when present in the working folder, else the shipped
    examples."""
    here = [Path(p) for p in ("specs", "scenarios") if Path(p).is_dir()]
    if here:
        return here
    from incsym.examples import root

    return [root() / "specs", root() / "scenarios"]


def discover(paths: list[Path], seconds: float | None = None
             ) -> tuple[list[Item], list[Skipped]]:
    """The items under `paths` (files or folders), sorted by shown path, each once.

    A file named explicitly must be a spec or a scenario (`IncsymError`, exit 2,
    otherwise: also a FIFO, socket or device); files found in folders that are
    neither are `Skipped`. With `seconds`, a search that takes longer raises
    `TimeLimitReached`.
    """
    from incsym.inputs import InputProblem, check_file

    deadline = None if seconds is None else time.monotonic() + seconds
    items: dict[str, Item] = {}
    skipped: list[Skipped] = []
    seen: set[tuple[int, int]] = set()
    for p in paths:
        if not os.path.lexists(p):
            from incsym.examples import missing_hint

            raise IncsymError(f"{p}: no such file or folder (give spec or scenario files, "
                              f"or folders that hold them){missing_hint(p)}")
        explicit = not p.is_dir()
        if explicit:
            try:
                check_file(p)
            except InputProblem as exc:
                raise IncsymError(f"{_shown(p)}: {exc.detail}; give a spec or a scenario "
                                  "file") from None
        for f in [p] if explicit else _files(p, deadline, seen, skipped):
            kind, why = classify(f)
            shown = _shown(f)
            if kind is None:
                if explicit:
                    raise IncsymError(f"{shown}: {why}; give a spec or a scenario")
                skipped.append(Skipped(shown, why))
                continue
            key = os.path.realpath(f)
            items.setdefault(key, Item(kind, f, shown))
    return sorted(items.values(), key=lambda i: i.shown), skipped
