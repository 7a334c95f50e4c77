"""Drawings of refinement trees: DOT text, or SVG/PNG through graphviz `dot` or matplotlib.

Node labels are the YAML symbols (``stop_sign``), optionally with ``P=...``.
SVG and PNG come from graphviz's `dot` when it is installed (``layout="auto"``)
or asked for (``"dot"``), else from a tidy layout drawn with matplotlib
(``"tidy"``): each subtree is placed as close to its left sibling as the
measured label boxes allow at every depth, and each parent is centred over
its children, halfway between the first and the last (Reingold and Tilford,
"Tidier drawings of trees", IEEE TSE 1981).
"""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from incsym.atomic import atomic_path
from incsym.errors import IncsymError, Location, ScenarioError, SpecError
from incsym.figures import save_figure
from incsym.model.spec import Spec, Tree

Layout = Literal["auto", "dot", "tidy"]
LAYOUTS: tuple[Layout, ...] = ("auto", "dot", "tidy")
FONT_SIZE = 8
GAP = 0.18  # inches between neighbouring label boxes
ROW = 0.42  # inches between the centre lines of two depths, beyond the boxes' height


def node_text(n: str, probs: dict[str, float] | None) -> str:
    """The text drawn in node `n`'s box: its symbol, and P(node) below it (``P=0.125``)."""
    return n if probs is None else f"{n}\nP={probs.get(n, 0.0):.3g}"


def scenario_probabilities(spec: Spec, scenario_file: str | Path) -> dict[str, float]:
    """P(node) of every node of `spec` under the scenario's ground truth (total probability
    over the leaves below it); the scenario's spec must have every symbol of `spec`."""
    from incsym.scenario import load_scenario

    sc = load_scenario(scenario_file)
    probs: dict[str, float] = {}
    for t in sc.spec.trees:
        probs.update(sc.node_probability(t))
    missing = [n for t in spec.trees for n in t.nodes if n not in probs]
    if missing:
        raise ScenarioError(Location(str(scenario_file), 0, "spec"),
                            f'the scenario is for spec "{sc.spec.name}", which lacks '
                            f'symbol "{missing[0]}" of {spec.file}')
    return probs


def tree_dot(spec: Spec, probs: dict[str, float] | None = None) -> str:
    """DOT source with one cluster per tree; with `probs`, P(node) on each node."""
    lines = [f'digraph "{spec.name}" {{', "  rankdir=TB;", "  node [shape=box, style=rounded];"]
    for t in spec.trees:
        lines.append(f'  subgraph "cluster_{t.name}" {{')
        lines.append(f'    label="{t.name} (max_objects={t.max_objects})";')
        for n in t.nodes:
            shape = "ellipse" if t.is_leaf(n) else "box"
            label = node_text(n, probs).replace("\n", "\\n")  # DOT's line break
            lines.append(f'    "{n}" [shape={shape}, label="{label}", '
                         f'tooltip="{t.levels[t.depth[n]]}"];')
        for n in t.nodes:
            for c in t.children[n]:
                lines.append(f'    "{n}" -> "{c}";')
        lines.append("  }")
    lines.append("}")
    return "\n".join(lines) + "\n"


def dot_program() -> str | None:
    """The path of graphviz's `dot` on PATH, or None."""
    return shutil.which("dot")


def write_tree(spec: Spec, out: Path, probs: dict[str, float] | None = None,
               layout: Layout = "auto") -> str:
    """Write the trees to `out` (.dot, .svg, .png or .pdf), atomically; return the layout used.

    The result is ``"dot"`` (DOT text, or drawn by graphviz) or ``"tidy"``.
    """
    ext = out.suffix.lower()
    if ext not in (".dot", ".svg", ".png", ".pdf"):
        raise SpecError(Location(str(out), 0, ""), f'unknown output type "{ext}"; '
                        "use .dot, .svg, .png or .pdf")
    if ext == ".dot":
        with atomic_path(out, suffix=ext) as tmp:
            tmp.write_text(tree_dot(spec, probs))
        return "dot"
    dot = dot_program() if layout in ("auto", "dot") else None
    if layout == "dot" and dot is None:
        raise IncsymError('graphviz "dot" is not on PATH; install graphviz (e.g. apt-get '
                          "install graphviz) or use --layout tidy")
    if dot is not None:
        with atomic_path(out, suffix=ext) as tmp:
            tmp.write_bytes(_run_dot(dot, tree_dot(spec, probs), ext[1:]))
        return "dot"
    import matplotlib.pyplot as plt

    fig, _ = tree_figure(spec, probs)
    try:
        save_figure(fig, out)
    finally:
        plt.close(fig)
    return "tidy"


def _run_dot(dot: str, source: str, fmt: str) -> bytes:
    proc = subprocess.run([dot, f"-T{fmt}"], input=source.encode(), capture_output=True,
                          timeout=120, check=False)
    if proc.returncode != 0 or not proc.stdout:
        why = proc.stderr.decode(errors="replace").strip().splitlines()
        raise IncsymError(f"{dot} -T{fmt} failed (exit {proc.returncode})"
                          + (f": {why[0]}" if why else "") + "; try --layout tidy")
    return proc.stdout


# --- the tidy layout ----------------------------------------------------------
@dataclass
class _Sub:
    """A placed subtree: x of every node relative to the subtree's root, and its contour."""

    x: dict[str, float]
    left: list[float]  # per depth below the root (0 = the root), the leftmost box edge
    right: list[float]


def _place(t: Tree, n: str, width: dict[str, float]) -> _Sub:
    kids = [_place(t, c, width) for c in t.children[n]]
    half = width[n] / 2
    if not kids:
        return _Sub({n: 0.0}, [-half], [half])
    offsets = [0.0]
    left, right = list(kids[0].left), list(kids[0].right)
    for k in kids[1:]:
        shared = range(min(len(right), len(k.left)))
        off = max(right[d] - k.left[d] + GAP for d in shared)
        offsets.append(off)
        for d in range(len(k.left)):
            if d < len(right):
                right[d] = k.right[d] + off
            else:
                left.append(k.left[d] + off)
                right.append(k.right[d] + off)
    centre = (offsets[0] + offsets[-1]) / 2
    xs = {n: 0.0}
    for k, off in zip(kids, offsets, strict=True):
        for m, x in k.x.items():
            xs[m] = x + off - centre
    return _Sub(xs, [-half, *(v - centre for v in left)], [half, *(v - centre for v in right)])


def tree_figure(spec: Spec, probs: dict[str, float] | None = None) -> tuple[Any, dict[str, Any]]:
    """A matplotlib Figure of the trees (tidy layout) and each node's Text artist by symbol.

    One unit of the axes is one inch, so the measured label boxes set the
    spacing. Each Text's bbox patch is the node's box; level names stand to
    the left of each tree, its name above it.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(1.0, 1.0), dpi=100)
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    box = {"boxstyle": "round,pad=0.3", "ec": "0.3"}

    def extent(text: str, size: float, with_box: bool) -> tuple[float, float]:
        t = fig.text(0, 0, text, fontsize=size, ha="center", va="center",
                     bbox=dict(box, fc="white") if with_box else None)
        fig.canvas.draw()
        patch = t.get_bbox_patch() if with_box else t
        assert patch is not None
        bb = patch.get_window_extent(renderer)
        t.remove()
        return bb.width / fig.dpi, bb.height / fig.dpi

    blocks = []
    x0 = 0.0
    height = 0.0
    for t in spec.trees:
        size = {n: extent(node_text(n, probs), FONT_SIZE, True) for n in t.nodes}
        width = {n: w for n, (w, _) in size.items()}
        box_h = max(h for _, h in size.values())
        sub = _place(t, t.root, width)
        level_w = max(extent(lv, FONT_SIZE - 1, False)[0] for lv in t.levels)
        title_w, title_h = extent(t.name, FONT_SIZE + 1, False)
        lo = min(sub.left)
        hi = max(sub.right)
        span = max(hi - lo, title_w)
        root_x = x0 + level_w + GAP + (span - (hi - lo)) / 2 - lo
        row = box_h + ROW
        centre = x0 + level_w + GAP + span / 2
        blocks.append((t, sub, root_x, x0 + level_w, row, title_h, box_h, centre))
        x0 += level_w + GAP + span + 3 * GAP
        height = max(height, title_h + GAP + t.height * row + box_h)
    fig_w, fig_h = x0 - GAP, height + 2 * GAP
    fig.set_size_inches(fig_w, fig_h)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_xlim(-GAP, fig_w - GAP)
    ax.set_ylim(-(fig_h - GAP), GAP)
    ax.axis("off")
    artists: dict[str, Any] = {}
    for t, sub, root_x, level_x, row, title_h, box_h, centre in blocks:
        top = -(title_h + GAP + box_h / 2)

        def at(n: str, t: Tree = t, sub: _Sub = sub, root_x: float = root_x,
               row: float = row, top: float = top) -> tuple[float, float]:
            return root_x + sub.x[n], top - t.depth[n] * row

        ax.text(centre, -title_h / 2, t.name, ha="center", va="center", fontsize=FONT_SIZE + 1,
                gid=f"title-{t.name}")
        for d, name in enumerate(t.levels):
            ax.text(level_x, top - d * row, name, ha="right", va="center",
                    fontsize=FONT_SIZE - 1, color="0.4", gid=f"level-{t.name}-{d}")
        for a in t.nodes:
            for c in t.children[a]:
                (xa, ya), (xc, yc) = at(a), at(c)
                ax.annotate("", xy=(xc, yc + box_h / 2), xytext=(xa, ya - box_h / 2),
                            arrowprops={"arrowstyle": "->", "color": "0.3",
                                        "shrinkA": 0, "shrinkB": 0})
        for a in t.nodes:
            x, y = at(a)
            artists[a] = ax.text(x, y, node_text(a, probs), ha="center", va="center",
                                 fontsize=FONT_SIZE, gid=f"node-{a}",
                                 bbox=dict(box, fc="#dbe9f6" if t.is_leaf(a) else "white"))
    return fig, artists
