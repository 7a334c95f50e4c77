"""Find the specs and scenarios of a batch, telling them apart by their content.

A YAML file whose top level is a mapping with ``trees`` is a spec, one with
``ground_truth`` or ``spec`` a scenario, one with ``steps`` a trace (skipped:
traces belong to `incsym play`). gr1c and slugs files (``.spc``,
``.slugsin``, ``.structuredslugs``) are specs. A YAML file that cannot be
parsed counts as a spec, so its error fails the batch instead of hiding it;
other YAML files (a CI configuration, say) are skipped and listed as such.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import yaml

from incsym.errors import IncsymError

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

    try:
        with open(path, "rb") as fh:
            raw = fh.read(limits.current().max_input_bytes + 1)
        doc = yaml.safe_load(raw)
    except (OSError, yaml.YAMLError, ValueError, RecursionError):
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


def _files(folder: Path) -> list[Path]:
    out = []
    for dirpath, dirnames, filenames in os.walk(folder, followlinks=True):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        for f in sorted(filenames):
            if f.startswith("."):
                continue
            if f.endswith(YAML_SUFFIXES) or f.endswith(FOREIGN_SUFFIXES):
                out.append(Path(dirpath) / f)
    return out


def default_paths() -> list[Path]:
    """``specs/`` and ``scenarios/`` when present in the working folder, else the shipped
    examples."""
    here = [Path(p) for p in ("specs", "scenarios") if Path(p).is_dir()]
    if here:
        return here
    from incsym.examples import root

    return [root() / "specs", root() / "scenarios"]


def discover(paths: list[Path]) -> tuple[list[Item], list[Skipped]]:
    """The items under `paths` (files or folders), sorted by shown path, each once.

    A file named explicitly must be a spec or a scenario (`IncsymError`, exit 2,
    otherwise); files found in folders that are neither are `Skipped`.
    """
    items: dict[str, Item] = {}
    skipped: list[Skipped] = []
    for p in paths:
        if not p.exists():
            from incsym.examples import missing_hint

            raise IncsymError(f"{p}: no such file or folder (give spec or scenario files, "
                              f"or folders that hold them){missing_hint(p)}")
        explicit = not p.is_dir()
        for f in [p] if explicit else _files(p):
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
