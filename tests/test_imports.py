"""The import graph of incsym/: no circles, and every import runs down the layers.

The graph is read from the source with `ast` (no import runs): every
``import`` and ``from ... import`` of an incsym module, at module level or
inside a function, and also under ``if TYPE_CHECKING:``. A package's
``__init__`` is a module of its own. docs/architecture.md ("Layers") draws
the same layers; a new package must be placed in `LAYERS` here and there.
"""

from __future__ import annotations

import ast
import os
from collections import defaultdict
from pathlib import Path

import pytest

from helpers import ROOT

PKG = ROOT / "incsym"

#: The layers, bottom first. A unit (a top-level module or a subpackage of incsym) may
#: import units of its own layer or of lower ones; never a unit of a higher layer.
LAYERS: tuple[tuple[str, frozenset[str]], ...] = tuple((n, frozenset(u.split())) for n, u in (
    ("shared", "incsym errors names quiet lazyimport columns processes atomic cache expr inputs "
               "jsondoc "
               "limits figures"),
    ("model", "model symbolic"),
    ("translate", "translate"),
    ("synth", "synth"),
    ("read, play, verify, export", "interchange play verify export"),
    ("certify", "certify"),
    ("explain", "explain"),
    ("assess", "assess"),
    ("experiment", "analyze scenario examples"),
    ("simulate", "sim schema drive"),
    ("jobs", "batch sweep bench"),
    ("present", "present"),
    ("cli", "cli"),
))

#: Imports that run up the layers on purpose, each with its reason (docs/architecture.md).
#: Entry points (``__main__.py``: ``python -m incsym``, ``python -m incsym.bench``) run the
#: command line and are outside the layers.
BACK_ARROWS: dict[tuple[str, str], str] = {}


def modules(root: Path = PKG) -> dict[str, Path]:
    """Every module of the package under `root`, by dotted name."""
    out = {}
    for f in sorted(root.rglob("*.py")):
        parts = list(f.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = f
    return out


def import_graph(mods: dict[str, Path]) -> dict[str, set[str]]:
    """module -> the incsym modules it imports (module level and inside functions)."""
    def resolve(name: str) -> str | None:
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    edges: dict[str, set[str]] = defaultdict(set)
    for m, f in mods.items():
        pkg = m if f.name == "__init__.py" else m.rpartition(".")[0]
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = pkg.split(".")[:len(pkg.split(".")) - node.level + 1]
                    base = ".".join([*up, *([node.module] if node.module else [])])
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base
                           for a in node.names]
            for t in targets:
                if t.split(".")[0] == "incsym" and (r := resolve(t)) and r != m:
                    edges[m].add(r)
    return edges


def circles(edges: dict[str, set[str]], nodes: list[str]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in nodes:
        if v not in index:
            visit(v)
    return out


def unit(module: str) -> str:
    """The layered unit of a module: ``incsym.synth.game`` -> ``synth``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "incsym"


def layer_of(u: str) -> int:
    return next(i for i, (_, units) in enumerate(LAYERS) if u in units)


def back_arrows(edges: dict[str, set[str]]) -> list[tuple[str, str]]:
    """(module, imported module) pairs whose import runs up the layers."""
    out = []
    for a, bs in sorted(edges.items()):
        if a.endswith(".__main__") or a == "incsym.__main__":
            continue
        for b in sorted(bs):
            if layer_of(unit(b)) > layer_of(unit(a)):
                out.append((a, b))
    return out


@pytest.fixture(scope="module")
def graph() -> tuple[dict[str, Path], dict[str, set[str]]]:
    mods = modules()
    return mods, import_graph(mods)


def test_there_is_no_import_circle(graph: tuple[dict[str, Path], dict[str, set[str]]]) -> None:
    mods, edges = graph
    assert circles(edges, list(mods)) == []


def test_every_unit_has_a_layer(graph: tuple[dict[str, Path], dict[str, set[str]]]) -> None:
    placed = {u for _, units in LAYERS for u in units}
    assert {unit(m) for m in graph[0]} - {"__main__"} == placed


def test_imports_run_down_the_layers_but_the_documented_ones(
        graph: tuple[dict[str, Path], dict[str, set[str]]]) -> None:
    arrows = back_arrows(graph[1])
    assert {(unit(a), unit(b)) for a, b in arrows} <= set(BACK_ARROWS), arrows
    assert len(BACK_ARROWS) <= 1
    doc = (ROOT / "docs" / "architecture.md").read_text()
    for (a, b), why in BACK_ARROWS.items():
        assert f"`incsym.{a}` -> `incsym.{b}`" in doc, why


def test_the_checks_catch_a_circle_and_a_back_arrow(tmp_path: Path) -> None:
    pkg = tmp_path / "incsym"
    (pkg / "synth").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "errors.py").write_text("def f():\n    from incsym.synth import run\n")
    (pkg / "synth" / "__init__.py").write_text("from incsym.synth.run import x\n")
    (pkg / "synth" / "run.py").write_text("from . import game\nx = 1\n")
    (pkg / "synth" / "game.py").write_text("from incsym.synth.run import x\n")
    mods = modules(pkg)
    edges = import_graph(mods)
    assert circles(edges, list(mods)) == [["incsym.synth.game", "incsym.synth.run"]]
    assert back_arrows(edges) == [("incsym.errors", "incsym.synth.run")]


def layers_text() -> str:
    """The layers as docs/architecture.md lists them (top first, as a reader looks down)."""
    lines = ["```text"]
    for name, units in reversed(LAYERS):
        lines.append(f"{name:<20} {', '.join(sorted(units))}")
    return "\n".join([*lines, "```"]) + "\n"


def test_the_documented_layers_are_the_checked_ones() -> None:
    doc = ROOT / "docs" / "architecture.md"
    text = doc.read_text()
    head = "<!-- layers: generated from tests/test_imports.py -->\n"
    assert head in text
    start = text.index(head) + len(head)
    end = text.index("```\n", text.index("```text", start) + 1) + 4
    if os.environ.get("INCSYM_UPDATE_GOLDEN") == "1":  # pragma: no cover - maintenance
        doc.write_text(text[:start] + layers_text() + text[end:])
        return
    assert text[start:end] == layers_text()


#: The size a module may reach before it is split along its sections (issue 17: cli.py had
#: 1,745 lines, model/loader.py 940).
MAX_LINES = 600


def test_no_module_is_over_the_size_limit(graph: tuple[dict[str, Path], dict[str, set[str]]]
                                          ) -> None:
    sizes = {m: f.read_text().count("\n") for m, f in graph[0].items()}
    assert {m: n for m, n in sizes.items() if n > MAX_LINES} == {}


def test_commands_call_the_outcome_path_not_the_solver(
        graph: tuple[dict[str, Path], dict[str, set[str]]]) -> None:
    """Verdicts and controllers come from `incsym.assess`: no command, job or experiment
    runs the vacuity checks itself (they did in 8 places)."""
    _, edges = graph
    solver = {"incsym.synth.vacuity"}
    by_hand = sorted(m for m, targets in edges.items()
                     if targets & solver and unit(m) in
                     {"cli", "batch", "bench", "sweep", "sim", "analyze"})
    assert by_hand == []
