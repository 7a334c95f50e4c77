"""The `trees:` section of a spec: refinement trees, checked for shape and cycles."""

from __future__ import annotations

from dataclasses import replace
from typing import cast

from incsym.errors import Location, SpecError
from incsym.model.perception import depth_table
from incsym.model.spec import (
    Tree,
)
from incsym.model.validate import (
    check_ident,
    check_keys,
    got,
    integer,
    name_of,
    sequence,
)
from incsym.model.yamlsrc import (
    Node,
)

# --- trees ------------------------------------------------------------------
TREE_KEYS = ("name", "root", "children", "levels", "max_objects", "resolution", "guaranteed",
             "dynamic")


def read_trees(node: Node) -> tuple[Tree, ...]:
    items = sequence(node, "trees")
    if not items:
        raise SpecError(node.loc, "at least one refinement tree is needed")
    out: list[Tree] = []
    seen: set[str] = set()
    for item in items:
        check_keys(item, TREE_KEYS, ("name", "root"))
        tname = name_of(cast(Node, item.get("name")), "tree name")
        if tname in seen:
            raise SpecError(item.child_loc("name"), f'duplicate tree name "{tname}"')
        seen.add(tname)
        out.append(_tree(item, tname))
    return tuple(out)


def _tree(item: Node, tname: str) -> Tree:
    root = name_of(cast(Node, item.get("root")), "root symbol")
    kids: dict[str, tuple[str, ...]] = {}
    kids_loc: dict[str, Location] = {}
    cnode = item.get("children")
    if cnode is not None:
        if not cnode.is_map():
            raise SpecError(cnode.loc, "children must map each symbol to the list of its "
                            f"refinements; got {got(cnode)}")
        for pname, lst in cnode.items():
            ploc = cnode.child_loc(pname)
            check_ident(pname, ploc, "symbol")
            if lst.kind == "scalar" and lst.value is None:
                names: list[str] = []
            else:
                names = [name_of(x, "symbol") for x in sequence(lst, "symbols")]
            listed: set[str] = set()  # a scan of names[:i] was quadratic
            for i, n in enumerate(names):
                if n in listed:
                    raise SpecError(lst.value[i].loc, f'duplicate child "{n}" under "{pname}"; '
                                    "list each refinement once")
                listed.add(n)
            kids[pname] = tuple(names)
            kids_loc[pname] = ploc
    # walk from the root: detect cycles, second parents, unreachable parents
    parent: dict[str, str | None] = {root: None}
    order: list[str] = []
    children: dict[str, tuple[str, ...]] = {}

    # pre-order, without recursion (a deep tree hit Python's recursion limit) and with
    # the path from the root as a set (a scan of the chain list was quadratic)
    path: list[str] = []  # the ancestors of the node being entered
    on_path: set[str] = set()
    todo: list[tuple[str, bool]] = [(root, False)]
    while todo:
        n, leaving = todo.pop()
        if leaving:
            on_path.discard(path.pop())
            continue
        order.append(n)
        cs = kids.get(n, ())
        for c in cs:
            if c in on_path or c == n:
                cyc = " -> ".join([*path[path.index(c):], n, c]) if c in on_path \
                    else f"{n} -> {c}"
                raise SpecError(kids_loc[n], f"cycle in refinement tree: {cyc}")
            if c in parent:
                raise SpecError(kids_loc[n], f'symbol "{c}" has two parents: "{parent[c]}" and '
                                f'"{n}"; a refinement tree gives each symbol one parent')
            parent[c] = n
        children[n] = cs
        path.append(n)
        on_path.add(n)
        todo.append((n, True))
        todo.extend((c, False) for c in reversed(cs))
    for p, ploc in kids_loc.items():
        if p not in parent:
            # either an orphan or part of a cycle disconnected from the root
            chain = _find_cycle(kids, p)
            if chain:
                raise SpecError(ploc, f"cycle in refinement tree: {' -> '.join(chain)}")
            raise SpecError(ploc, f'symbol "{p}" is not reachable from the root "{root}"; '
                            f"known symbols: {', '.join(order)}")
    height = 0
    depth: dict[str, int] = {root: 0}
    for n in order[1:]:
        up = parent[n]
        assert up is not None
        depth[n] = depth[up] + 1
        height = max(height, depth[n])
    lnode = item.get("levels")
    if lnode is not None:
        levels = tuple(name_of(x, "level name") for x in sequence(lnode, "level names"))
        if len(levels) != height + 1:
            raise SpecError(lnode.loc, f"{len(levels)} level names ({', '.join(levels)}) but the "
                            f"tree has {height + 1} depths (0..{height}); give one name per "
                            "depth, root first")
        if len(set(levels)) != len(levels):
            dup = next(lv for i, lv in enumerate(levels) if lv in levels[:i])
            raise SpecError(lnode.loc, f'duplicate level name "{dup}"; level names must be '
                            "distinct")
    else:
        levels = tuple(f"depth{i}" for i in range(height + 1))
    mo = item.get("max_objects")
    max_objects = integer(mo, "max_objects", 1, 8) if mo is not None else 1
    tree = Tree(tname, tuple(order), parent, children, levels, max_objects, item.loc)
    res = item.get("resolution")
    gua = item.get("guaranteed")
    if res is not None or gua is not None:
        r = depth_table(res, (tree,)) if res is not None else None
        g = depth_table(gua, (tree,)) if gua is not None else r
        table = item.child_loc("resolution" if res is not None else "guaranteed")
        tree = Tree(tname, tuple(order), parent, children, levels, max_objects, item.loc, r, g,
                    table)
    dyn = item.get("dynamic")
    if dyn is not None:
        from incsym.model.dynamic import parse_dynamic  # only specs that declare one

        tree = replace(tree, dynamic=parse_dynamic(dyn, tree))
    return tree


def _find_cycle(kids: dict[str, tuple[str, ...]], start: str) -> list[str] | None:
    import networkx as nx  # an error path only: loading a good spec never imports it

    g = nx.DiGraph([(p, c) for p, cs in kids.items() for c in cs])
    try:
        cyc = nx.find_cycle(g, start)
    except nx.NetworkXNoCycle:
        return None
    return [e[0] for e in cyc] + [cyc[0][0]]
