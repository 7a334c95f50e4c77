"""The shipped examples (specs, traces, scenarios) and their JSON Schemas, as package data.

They live inside the package (``incsym/examples/specs``, ``.../scenarios``,
``.../schemas``), so an installed incsym runs its default comparison from any
folder, and relative ``spec:`` references in the shipped scenarios resolve
inside the package. `copy_examples` puts editable copies into a folder of the
user's, schemas included, so each file's ``# yaml-language-server: $schema=``
line (relative to the file) resolves there too.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import yaml

from incsym.atomic import atomic_write_text
from incsym.errors import IncsymError

#: The default of `incsym compare`: both events of case study II.
DEFAULT_SCENARIOS = ("scenarios/traffic_light.yaml", "scenarios/yield_sign.yaml")


def root() -> Path:
    """The folder holding the shipped ``specs/`` and ``scenarios/``."""
    r = resources.files(__name__)
    if not isinstance(r, Path):  # pragma: no cover - only a zip import gets here
        raise IncsymError("the shipped examples need incsym installed as files (not a zip); "
                          "reinstall it with pip")
    return r


def path(rel: str) -> Path:
    """The shipped file at `rel` (e.g. ``specs/stop_sign.yaml``)."""
    return root() / rel


def missing_hint(given: Path) -> str:
    """For a relative path missing here that names a shipped example (the paths of the
    README and of every command's ``Examples:``): how to get the examples, else ""."""
    if given.is_absolute() or ".." in given.parts or not given.parts:
        return ""
    shipped = path(given.as_posix())
    if not (shipped.is_file() or shipped.is_dir()):
        return ""
    return ("; it names one of incsym's shipped examples, which are not in this folder: "
            "`incsym examples DIR` copies them into DIR, then run the command from inside DIR")


def default_scenarios() -> list[Path]:
    """The scenarios `incsym compare` runs when given none."""
    return [path(rel) for rel in DEFAULT_SCENARIOS]


def shipped_specs() -> Path:
    """The shipped specs folder (what `incsym batch` runs when no ``specs/`` is at hand)."""
    return path("specs")


@dataclass(frozen=True)
class Example:
    """One shipped file: its kind, its path relative to `root()` and what it shows."""

    kind: str  # spec | unrealizable spec | trace | scenario | schema
    rel: str
    about: str


def _kind(rel: str) -> str:
    parts = rel.split("/")
    if parts[0] == "schemas":
        return "schema"
    if parts[0] == "scenarios":
        return "scenario"
    if "traces" in parts:
        return "trace"
    return "unrealizable spec" if "unrealizable" in parts else "spec"


_ABBREV = ("Sec", "Fig", "Eq", "al", "e.g", "i.e", "cf", "vs")


def _first_sentence(words: str) -> str:
    for m in re.finditer(r"[.;](\s+|$)", words):
        head = words[:m.start()]
        if words[m.start()] == "." and head.endswith(_ABBREV):
            continue
        return head.strip()
    return words.strip()


def _about(text: str) -> str:
    """The first sentence of `description:`, else of the leading comment block.

    The ``# yaml-language-server:`` line is not part of the comment block.
    """
    doc = yaml.safe_load(text)
    desc = doc.get("description") if isinstance(doc, dict) else None
    if isinstance(desc, str) and desc.strip():
        return _first_sentence(" ".join(desc.split()))
    lines = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        if not line.startswith("# yaml-language-server:"):
            lines.append(line.lstrip("#").strip())
    return _first_sentence(" ".join(" ".join(lines).split()))


def list_examples() -> list[Example]:
    """Every shipped spec, trace, scenario and schema, in a stable order."""
    base = root()
    out = []
    for p in sorted(base.rglob("*.yaml")):
        rel = p.relative_to(base).as_posix()
        out.append(Example(_kind(rel), rel, _about(p.read_text(encoding="utf-8"))))
    for p in sorted((base / "schemas").glob("*.schema.json")):
        doc = json.loads(p.read_text(encoding="utf-8"))
        out.append(Example("schema", p.relative_to(base).as_posix(),
                           f"JSON Schema of {doc['description']}"))
    order = {"spec": 0, "unrealizable spec": 1, "trace": 2, "scenario": 3, "schema": 4}
    return sorted(out, key=lambda e: (order[e.kind], e.rel))


def _in_the_way(path: Path) -> str | None:
    """What is at `path` if it is neither absent nor a regular file (links followed)."""
    import os

    from incsym.inputs import special_kind

    if not os.path.lexists(path):
        return None
    try:
        return special_kind(os.stat(path).st_mode)
    except OSError:
        return "a dangling symbolic link or a link loop"


def copy_examples(dest: Path, force: bool = False) -> tuple[list[Path], list[Path]]:
    """Copy every shipped file into `dest` (specs/, scenarios/, schemas/); never clobber.

    Returns (written, unchanged). A file already in `dest` with other content
    is an error unless `force`; nothing is written then.
    """
    items = [(root() / e.rel, dest / e.rel) for e in list_examples()]
    for _, d in items:  # even --force replaces regular files only (a FIFO was written into)
        why = _in_the_way(d)
        if why:
            raise IncsymError(f"{d}: {why} is in the way; nothing was copied (remove it, or "
                              "choose an empty folder)")
    clash = [d for s, d in items if d.exists() and (not d.is_file() or
                                                    d.read_bytes() != s.read_bytes())]
    if clash and not force:
        more = f" and {len(clash) - 1} more" if len(clash) > 1 else ""
        raise IncsymError(f"{clash[0]}: already exists with other content{more}; nothing "
                          "was copied (use --force to overwrite, or choose an empty folder)")
    written, unchanged = [], []
    for src, dst in items:
        if dst.is_file() and dst.read_bytes() == src.read_bytes():
            unchanged.append(dst)
            continue
        atomic_write_text(dst, src.read_text(encoding="utf-8"))
        written.append(dst)
    return written, unchanged
