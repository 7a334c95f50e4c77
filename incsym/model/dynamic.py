"""Read and check a tree's `dynamic:` key: the leaves whose value the world changes.

The YAML::

    dynamic:
      level: light_color          # or symbols: [red_light, green_light] (sibling leaves)
      changes: ["red_light -> green_light -> yellow_light -> red_light"]
      eventually: green_light     # optional fairness: a member, none, or a list
      dwell: 2                    # optional: at most one change every 2 steps

Every fault is a located `SpecError` (``FILE:LINE: trees[i].dynamic.KEY: ...``).
The semantics are in docs/semantics.md, section 3.1.
"""

from __future__ import annotations

import itertools
from typing import cast

from incsym.errors import Location, SpecError
from incsym.model.spec import Dynamic, Symbol, Tree
from incsym.model.validate import check_keys, got, integer, name_of, sequence
from incsym.model.yamlsrc import Node

KEYS = ("level", "symbols", "changes", "eventually", "dwell")
NONE = "none"  # a change's target when the object leaves
MAX_DWELL = 64


def parse_dynamic(node: Node, tree: Tree) -> Dynamic:
    """The validated `Dynamic` of `tree` from its `dynamic:` mapping `node`."""

    check_keys(node, KEYS)
    level_node, symbols_node = node.get("level"), node.get("symbols")
    if (level_node is None) == (symbols_node is None):
        raise SpecError(node.head(), 'give either "level: NAME" (every node of one level, '
                        'all leaves) or "symbols: [LEAF, ...]" (sibling leaves)')
    level: str | None = None
    if level_node is not None:
        level = name_of(level_node, "level name")
        members = _level_members(tree, level, level_node.loc)
    else:
        assert symbols_node is not None
        items = sequence(symbols_node, "sibling leaves")
        members = tuple(name_of(x, "symbol") for x in items)
        _check_siblings(tree, members, items)
    changes = _changes(node, tree, members)
    eventually: tuple[Symbol | None, ...] = ()
    ev_node = node.get("eventually")
    if ev_node is not None:
        eventually = _eventually(ev_node, members, changes)
    dwell_node = node.get("dwell")
    dwell = integer(dwell_node, "dwell (the least number of steps between two changes)", 1,
                 MAX_DWELL) if dwell_node is not None else 1
    return Dynamic(members, changes, eventually, dwell, node.head(), level,
                   node.child_loc("eventually") if ev_node is not None else None,
                   node.child_loc("dwell") if dwell_node is not None else None)


def _level_members(tree: Tree, level: str, loc: Location) -> tuple[Symbol, ...]:
    if level not in tree.levels:
        raise SpecError(loc, f'unknown level "{level}" for tree "{tree.name}"; its levels: '
                        f"{', '.join(tree.levels)}")
    depth = tree.levels.index(level)
    members = tuple(n for n in tree.nodes if tree.depth[n] == depth)
    inner = [n for n in members if not tree.is_leaf(n)]
    if inner:
        leaves = [n for n in members if tree.is_leaf(n)]
        hint = (f"; declare its leaves instead: symbols: [{', '.join(leaves)}]" if leaves
                else "")
        raise SpecError(loc, f'level "{level}" has symbols with refinements ({", ".join(inner)})'
                        f"; a dynamic level holds leaves only (ground symbols the world "
                        f"changes){hint}")
    return members


def _check_siblings(tree: Tree, members: tuple[Symbol, ...], items: list[Node]) -> None:
    if not members:
        raise SpecError(items[0].loc if items else tree.loc, "list at least one leaf")
    for i, (sym, item) in enumerate(zip(members, items, strict=True)):
        if sym not in tree.parent:
            raise SpecError(item.loc, f'unknown symbol "{sym}" in tree "{tree.name}"; its '
                            f"leaves: {', '.join(tree.leaves)}")
        if not tree.is_leaf(sym):
            raise SpecError(item.loc, f'"{sym}" has refinements ({", ".join(tree.children[sym])})'
                            "; dynamic symbols are leaves (ground symbols the world changes)")
        if sym in members[:i]:
            raise SpecError(item.loc, f'"{sym}" is listed twice; list each leaf once')
        first = members[0]
        if tree.parent[sym] != tree.parent[first]:
            raise SpecError(item.loc, f'"{sym}" is not a sibling of "{first}" (their parents are '
                            f'"{tree.parent[sym]}" and "{tree.parent[first]}"); dynamic symbols '
                            "share one parent (or declare a whole level with level: NAME)")


def _valid_targets(members: tuple[Symbol, ...]) -> str:
    return f"{', '.join(members)} (or {NONE}: the object leaves)"


def _changes(node: Node, tree: Tree, members: tuple[Symbol, ...]
             ) -> tuple[tuple[Symbol, Symbol | None], ...]:

    cnode = node.get("changes")
    example = f'changes: ["{members[0]} -> {members[-1] if len(members) > 1 else NONE}"]'
    if cnode is None:
        raise SpecError(node.head(), f"a dynamic level needs its changes: the ones the world "
                        f"may make between steps, e.g. {example}")
    entries = [cnode] if cnode.kind == "scalar" else cnode.value if cnode.is_seq() else None
    if entries is None or not entries:
        raise SpecError(cnode.loc, f"a dynamic level needs at least one change (a chain "
                        f'"a -> b -> ..."), e.g. {example}; got {got(cnode)}')
    out: list[tuple[Symbol, Symbol | None]] = []
    for entry in cast(list[Node], entries):
        text = entry.value
        if entry.kind != "scalar" or not isinstance(text, str):
            raise SpecError(entry.loc, f'a change is a string "a -> b" (a chain "a -> b -> c" '
                            f"for several); got {got(entry)}")
        names = [w.strip() for w in text.split("->")]
        if len(names) < 2 or any(not w for w in names):
            raise SpecError(entry.loc, f'a change is "a -> b" (a chain "a -> b -> c" for '
                            f'several) over {_valid_targets(members)}; got "{text}"')
        for w in names:
            if w != NONE and w not in members:
                where = (f'is a symbol of tree "{tree.name}" outside the dynamic level'
                         if w in tree.parent else "is not a symbol of the dynamic level")
                raise SpecError(entry.loc, f'"{w}" {where}; its symbols: '
                                f"{_valid_targets(members)}")
        for a, b in itertools.pairwise(names):
            if a == NONE:
                raise SpecError(entry.loc, f'"{NONE} -> {b}": an object that left does not come '
                                "back by a change (new objects appear only as the car moves "
                                f"on); {NONE} may only end a chain")
            if a == b:
                raise SpecError(entry.loc, f'"{a} -> {b}" changes nothing; staying is always '
                                "allowed, list only changes")
            if b != NONE and tree.parent[a] != tree.parent[b]:
                raise SpecError(entry.loc, f'"{a} -> {b}" crosses parents ("{tree.parent[a]}" '
                                f'and "{tree.parent[b]}"); a change stays under one parent, so '
                                "what the car knows coarser stays true")
            change = (a, None if b == NONE else b)
            if change not in out:
                out.append(change)
    return tuple(out)


def _eventually(node: Node, members: tuple[Symbol, ...],
                changes: tuple[tuple[Symbol, Symbol | None], ...]) -> tuple[Symbol | None, ...]:

    items = node.value if node.is_seq() else [node]
    if not items:
        raise SpecError(node.loc, f"eventually needs a member or a list of members: "
                        f"{_valid_targets(members)}; got an empty list")
    chosen: list[Symbol | None] = []
    for item in cast(list[Node], items):
        sym = item.value
        if item.kind != "scalar" or not isinstance(sym, str):
            raise SpecError(item.loc, f"eventually takes a member of the dynamic level or a "
                            f"list of them: {_valid_targets(members)}; got {got(item)}")
        if sym == NONE:
            if not any(b is None for _, b in changes):
                raise SpecError(item.loc, f'{NONE} cannot occur: no change leads to {NONE} '
                                f'(add one, e.g. "{members[0]} -> {NONE}")')
            value: Symbol | None = None
        elif sym not in members:
            raise SpecError(item.loc, f'"{sym}" cannot occur: it is not a symbol of the '
                            f"dynamic level; its symbols: {_valid_targets(members)}")
        else:
            value = sym
        if value not in chosen:
            chosen.append(value)
    if set(members) <= set(chosen):
        raise SpecError(node.loc, f"names every member of the dynamic level ({', '.join(members)}"
                        "), so it assumes nothing; name the states the world always returns "
                        "to, or leave it out")
    stuck = unreachable(members, changes, tuple(chosen))
    if stuck:
        shown = ", ".join(NONE if b is None else b for b in chosen)
        goal = " or ".join(NONE if b is None else b for b in chosen)
        leaves = any(b is None for _, b in changes) and None not in chosen
        raise SpecError(node.loc, f"{shown} cannot occur once the state is {stuck[0]}: no "
                        f"chain of changes leads from {stuck[0]} to {goal}"
                        f"{f' (or to {NONE})' if leaves else ''}; add a change, or name a "
                        "state every member can reach")
    return tuple(chosen)


def unreachable(members: tuple[Symbol, ...], changes: tuple[tuple[Symbol, Symbol | None], ...],
                goal: tuple[Symbol | None, ...]) -> list[Symbol]:
    """The members from which no chain of changes reaches `goal` or `none`, in order.

    A member in `goal` reaches it at once; leaving (``none``) always satisfies the
    fairness, since an empty slot is not at the dynamic level.
    """
    good: set[Symbol] = {b for b in goal if b is not None}
    good |= {a for a, b in changes if b is None}
    grew = True
    while grew:
        grew = False
        for a, b in changes:
            if b is not None and b in good and a not in good:
                good.add(a)
                grew = True
    return [m for m in members if m not in good]
