"""The `layout:` section of a spec: a straight road or a weighted cell graph."""

from __future__ import annotations

from typing import cast

from incsym.errors import Location, SpecError
from incsym.model.spec import (
    CellGraph,
    Layout,
    straight_layout,
)
from incsym.model.validate import (
    check_keys,
    got,
    integer,
    missing,
    name_of,
    number,
    sequence,
)
from incsym.model.yamlsrc import (
    Node,
)


# --- layout -----------------------------------------------------------------
def read_layout(node: Node | None, loc: Location, horizon: float) -> Layout:
    if node is None:
        if not float(horizon).is_integer():
            raise SpecError(loc, "the default straight layout needs an integer horizon")
        return Layout(straight_layout(int(horizon)), "c0", True, loc)
    check_keys(node, ("straight", "cells", "edges", "target"))
    st = node.get("straight")
    if st is not None:
        if node.get("cells") is not None or node.get("edges") is not None:
            raise SpecError(st.loc, "give either straight: N or cells/edges/target, not both")
        n = integer(st, "straight", 1, 1000)
        if n < horizon:
            raise SpecError(st.loc, f"straight: {n} is shorter than the horizon {horizon:g}: "
                            f"cells at distance {n + 1}..{horizon:g} would not exist; use "
                            f"straight: {horizon:g} (or more) or a smaller horizon")
        return Layout(straight_layout(n), "c0", True, node.loc)
    for key in ("cells", "edges", "target"):
        if node.get(key) is None:
            missing(node, key, "a layout needs cells, edges and target, or straight: N")
    cells = [name_of(x, "cell name") for x in sequence(cast(Node, node.get("cells")), "cell names")]
    dup = {c for c in cells if cells.count(c) > 1}
    if dup:
        raise SpecError(cast(Node, node.get("cells")).loc, f'duplicate cell "{sorted(dup)[0]}"; '
                        "cell names must be distinct")
    known = set(cells)
    weights: dict[tuple[str, str], float] = {}
    edge_locs: dict[tuple[str, str], Location] = {}
    for e in sequence(cast(Node, node.get("edges")), "edges"):
        if e.is_seq() and len(e.value) in (2, 3):
            parts = e.value
            src, dst = name_of(parts[0], "cell"), name_of(parts[1], "cell")
            w = number(parts[2], "a weight", True) if len(parts) == 3 else 1.0
        elif e.is_map():
            check_keys(e, ("from", "to", "weight"), ("from", "to"))
            src = name_of(cast(Node, e.get("from")), "cell")
            dst = name_of(cast(Node, e.get("to")), "cell")
            wn = e.get("weight")
            w = number(wn, "a weight", True) if wn is not None else 1.0
        else:
            raise SpecError(e.loc, f"an edge is [from, to] or [from, to, weight] or "
                            f"{{from, to, weight}}; got {got(e)}")
        for c in (src, dst):
            if c not in known:
                raise SpecError(e.loc, f'unknown cell "{c}"; cells: {", ".join(cells)}')
        if src == dst:
            raise SpecError(e.loc, f'self-loop on "{src}": standing still is the stationary '
                            "action, not an edge")
        if (src, dst) in weights:
            raise SpecError(e.loc, f"duplicate edge {src} -> {dst} (weight "
                            f"{weights[src, dst]:g} already given); list each edge once")
        weights[src, dst] = w
        edge_locs.setdefault((src, dst), e.loc)
    tnode = cast(Node, node.get("target"))
    target = name_of(tnode, "target cell")
    if target not in known:
        raise SpecError(tnode.loc, f'unknown target cell "{target}"; cells: {", ".join(cells)}')
    g = CellGraph(tuple(cells), tuple((s, d, w) for (s, d), w in weights.items()))
    for dst in g.succ[target]:
        raise SpecError(edge_locs[(target, dst)], f'edge {target} -> {dst} leaves the target '
                        f'"{target}"; the target must have no outgoing edges (the object is '
                        "passed when the car moves on from it)")
    lay = Layout(g, target, False, node.loc)
    dist = lay.distance
    for c, c_node in zip(cells, cast(Node, node.get("cells")).value, strict=True):
        if c not in dist:
            raise SpecError(c_node.loc, f'cell "{c}" has no path to the target "{target}"; every '
                            "cell needs a chain of edges that ends at the target")
    within = lay.cells_within(horizon)  # farthest first: the message names a fixed cell
    inside = set(within)
    for c in within:
        if c != target and not any(s in inside for s in g.succ[c]):
            raise SpecError(node.loc, f'cell "{c}" is in the horizon but all its successors '
                            "lie outside it")
    return lay
