"""The `perception:` section of a spec (and the depth tables trees may carry)."""

from __future__ import annotations

import itertools
import re
from typing import Any, cast

from incsym.errors import Location, SpecError
from incsym.model.spec import (
    Perception,
    Tree,
)
from incsym.model.validate import (
    check_keys,
    got,
    missing,
    number,
    show,
    string,
)
from incsym.model.yamlsrc import (
    Node,
)


# --- perception -------------------------------------------------------------
def depth_table(node: Node, trees: tuple[Tree, ...]) -> tuple[tuple[float, int], ...]:
    if not node.is_map() or not node.value:
        raise SpecError(node.loc, "expected a mapping distance -> level (a level name or a depth "
                        f"number), e.g. {{5: presence, 2: exact}}; got {got(node)}")
    out: list[tuple[float, int]] = []
    locs: dict[float, Location] = {}
    for key, val in node.items():
        kloc = node.child_loc(key)
        parsed = distance_key(key)
        if parsed is None:
            raise SpecError(kloc, f"distance must be a number >= 0 in ASCII decimal digits "
                            f"without leading zeros (e.g. 4, 2.5 or .5); got {show(key)}")
        dist = parsed
        if dist < 0:
            raise SpecError(kloc, f"distance must be >= 0; got {key}")
        if dist in locs:
            first = next(k for k, _ in node.items() if distance_key(k) == dist)
            raise SpecError(kloc, f'distance {dist:g} is listed twice: as "{first}" (line '
                            f'{locs[dist].line}) and as "{key}"; list each distance once')
        depth = level_depth(val, trees)
        out.append((dist, depth))
        locs[dist] = kloc
    out.sort(key=lambda e: -e[0])
    # resolution improves (weakly) as the object gets closer
    for (d1, k1), (d2, k2) in itertools.pairwise(out):
        if k2 < k1:
            raise SpecError(locs[d2], f"the level gets coarser as the distance shrinks: depth "
                            f"{depth_name(k1, trees)} at distance {d1:g} but "
                            f"{depth_name(k2, trees)} at {d2:g}; a nearer distance needs the "
                            "same or a deeper level")
    return tuple(out)


_DISTANCE_RE = re.compile(r"(?:0|[1-9][0-9]*)(?:\.[0-9]*)?|\.[0-9]+")


def distance_key(key: str) -> float | None:
    """The distance that the mapping key `key` writes (ASCII decimal >= 0: 4, 2.5, .5), or None.

    Stricter than `float`, which also takes "1e3", "1_0", "inf" and non-ASCII
    digits such as "٣"; a leading zero ("04", which YAML 1.1 reads as octal) is
    refused like a value's (`incsym.model.yamlsrc.reading_problem`).
    """
    return float(key) if _DISTANCE_RE.fullmatch(key) else None


def depth_name(depth: int, trees: tuple[Tree, ...]) -> str:
    """`depth` with its level name when all `trees` agree on one, e.g. ``2 (shape)``."""
    if depth < 0:
        return f"{depth} (none)"
    names = {t.levels[depth] if depth < len(t.levels) else None for t in trees}
    name = names.pop() if len(names) == 1 else None
    return f"{depth} ({name})" if name else str(depth)


def entry_loc(table: Node, dist: float) -> Location:
    """Location of the entry for `dist` in the distance table `table`."""
    for key, _ in table.items():
        if distance_key(key) == dist:
            return table.child_loc(key)
    return table.loc


def level_depth(val: Node, trees: tuple[Tree, ...]) -> int:
    v = val.value if val.kind == "scalar" else None
    if isinstance(v, int) and not isinstance(v, bool):
        if v < -1:
            raise SpecError(val.loc, f"depth must be >= -1 (-1: nothing); got {v}")
        deepest = max((t.height for t in trees), default=0)
        if v > deepest:
            raise SpecError(val.loc, f"depth {v} is deeper than the tree"
                            f"{'s' if len(trees) > 1 else ''} ({deepest} is the deepest: "
                            f"depths 0..{deepest}, or -1 for nothing)")
        return v
    if isinstance(v, str):
        if v == "none":
            return -1
        found = None
        for t in trees:
            if v not in t.levels:
                valid = ", ".join(t.levels)
                raise SpecError(val.loc, f'unknown level "{v}" for tree "{t.name}"; its levels: '
                                f"{valid} (or a depth number, or none)")
            i = t.levels.index(v)
            if found is not None and found != i:
                raise SpecError(val.loc, f'level "{v}" has different depths in different trees; '
                                "use per-tree resolution")
            found = i
        if found is None:
            raise SpecError(val.loc, f'unknown level "{v}"')
        return found
    raise SpecError(val.loc, f"expected a level name or depth number; got {got(val)}")


def read_perception(node: Node, trees: tuple[Tree, ...]) -> Perception:
    check_keys(node, ("horizon", "resolution", "guaranteed", "initial"), ("horizon",))
    horizon = number(cast(Node, node.get("horizon")), "the horizon (in distance units)", True)
    plain_trees = tuple(t for t in trees if t.resolution is None)
    res_node = node.get("resolution")
    for key in ("resolution", "guaranteed"):
        if node.get(key) is not None and trees and not plain_trees:
            owners = ", ".join(f'tree "{t.name}" at line {(t.table_loc or t.loc).line}'
                               for t in trees)
            raise SpecError(node.child_loc(key), f"not used: every tree has its own resolution "
                            f"({owners}), so perception.{key} applies to none; remove it, or "
                            "remove a tree's own resolution to use this one")
    if res_node is None:
        if plain_trees:
            missing(node, "resolution", f'tree "{plain_trees[0].name}" has no resolution of '
                     "its own")
        res: tuple[tuple[float, int], ...] = ()
    else:
        res = depth_table(res_node, plain_trees)
    gua_node = node.get("guaranteed")
    gua = depth_table(gua_node, plain_trees) if gua_node is not None else res
    for table, tnode in ((res, res_node), (gua, gua_node)):
        for d, _ in table:
            if d > horizon + 1e-9:
                assert tnode is not None
                raise SpecError(entry_loc(tnode, d), f"distance {d:g} lies beyond the horizon "
                                f"{horizon:g}; distances must be 0..{horizon:g}")
    for t in trees:
        tr = t.resolution if t.resolution is not None else res
        tg = t.guaranteed if t.guaranteed is not None else (t.resolution or gua)
        for d, _ in (*tr, *tg):
            if d > horizon + 1e-9:
                raise SpecError(t.loc, f'tree "{t.name}": distance {d:g} lies beyond the horizon '
                                f"{horizon:g}; distances must be 0..{horizon:g}")
        for d in sorted({d for d, _ in (*tr, *tg)}, reverse=True):
            dg, dr = Perception.depth_at(tg, d), Perception.depth_at(tr, d)
            if dg > dr:
                own = t.guaranteed is not None or t.resolution is not None
                where = entry_loc(gua_node, d) if gua_node is not None and not own else t.loc
                raise SpecError(where, f'tree "{t.name}": guaranteed depth {depth_name(dg, (t,))} '
                                f"exceeds the resolvable depth {depth_name(dr, (t,))} at "
                                f"distance {d:g}; the guarantee may be at most the resolution")
    ini = node.get("initial")
    initial = string(ini) if ini is not None else "empty"
    if initial not in ("empty", "any"):
        assert ini is not None
        raise SpecError(ini.loc, f'initial must be "empty" or "any"; got {show(initial)}')
    return Perception(horizon, res, gua, cast(Any, initial), node.loc,
                      node.child_loc("resolution") if res_node is not None else None,
                      node.child_loc("initial") if ini is not None else node.head())
