"""Drawings of refinement trees: DOT text, or SVG/PNG through matplotlib."""

from __future__ import annotations

from pathlib import Path

from incsym.atomic import atomic_path
from incsym.errors import Location, SpecError
from incsym.model.spec import Spec, Tree


def _label(n: str, probs: dict[str, float] | None) -> str:
    return n if probs is None else f"{n}\\nP={probs.get(n, 0.0):.3g}"


def tree_dot(spec: Spec, probs: dict[str, float] | None = None) -> str:
    """DOT source with one cluster per tree; with `probs`, P(node) on each node."""
    lines = [f'digraph "{spec.name}" {{', "  rankdir=TB;", "  node [shape=box, style=rounded];"]
    for t in spec.trees:
        lines.append(f'  subgraph "cluster_{t.name}" {{')
        lines.append(f'    label="{t.name} (max_objects={t.max_objects})";')
        for n in t.nodes:
            shape = "ellipse" if t.is_leaf(n) else "box"
            lines.append(f'    "{n}" [shape={shape}, label="{_label(n, probs)}", '
                         f'tooltip="{t.levels[t.depth[n]]}"];')
        for n in t.nodes:
            for c in t.children[n]:
                lines.append(f'    "{n}" -> "{c}";')
        lines.append("  }")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _positions(t: Tree) -> dict[str, tuple[float, float]]:
    pos: dict[str, tuple[float, float]] = {}
    counter = [0.0]

    def place(n: str) -> float:
        kids = t.children[n]
        if not kids:
            x = counter[0]
            counter[0] += 1.0
        else:
            xs = [place(c) for c in kids]
            x = sum(xs) / len(xs)
        pos[n] = (x, -float(t.depth[n]))
        return x

    place(t.root)
    return pos


def write_tree(spec: Spec, out: Path, probs: dict[str, float] | None = None) -> None:
    """Write the trees to `out` (.dot, .svg or .png), atomically."""
    ext = out.suffix.lower()
    if ext not in (".dot", ".svg", ".png"):
        raise SpecError(Location(str(out), 0, ""), f'unknown output type "{ext}"; '
                        "use .dot, .svg or .png")
    with atomic_path(out, suffix=ext) as tmp:
        if ext == ".dot":
            tmp.write_text(tree_dot(spec, probs))
        else:
            _draw(spec, tmp, ext[1:], probs)


def _draw(spec: Spec, path: Path, fmt: str, probs: dict[str, float] | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(spec.trees)
    widths = [max(1, len(t.leaves)) for t in spec.trees]
    fig, axes = plt.subplots(1, n, figsize=(max(4.0, 1.6 * sum(widths)), 1.4 + 1.1 *
                                            max(t.height + 1 for t in spec.trees)),
                             squeeze=False)
    for ax, t in zip(axes[0], spec.trees, strict=True):
        pos = _positions(t)
        for a in t.nodes:
            for c in t.children[a]:
                (x0, y0), (x1, y1) = pos[a], pos[c]
                ax.annotate("", xy=(x1, y1 + 0.18), xytext=(x0, y0 - 0.18),
                            arrowprops={"arrowstyle": "->", "color": "0.3"})
        for a, (x, y) in pos.items():
            text = a.replace("_", " ")
            if probs is not None:
                text += f"\nP={probs.get(a, 0.0):.3g}"
            ax.text(x, y, text, ha="center", va="center", fontsize=8,
                    bbox={"boxstyle": "round", "fc": "#dbe9f6" if t.is_leaf(a) else "white",
                          "ec": "0.3"})
        for d, name in enumerate(t.levels):
            ax.text(-0.9, -d, name, ha="right", va="center", fontsize=7, color="0.4")
        ax.set_title(t.name, fontsize=9)
        xs = [p[0] for p in pos.values()]
        ax.set_xlim(min(xs) - 1.6, max(xs) + 0.8)
        ax.set_ylim(-t.height - 0.6, 0.6)
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, format=fmt, metadata={"Date": None} if fmt == "svg" else None)
    plt.close(fig)
