"""Build a `Spec` from YAML, validating once; every fault is a located `SpecError`.

Messages follow one shape: ``FILE:LINE: key.path: what is wrong; what is valid``.
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import math
import re
from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path
from typing import Any, cast

from incsym.errors import Location, SpecError
from incsym.expr import ExprSyntaxError, parse
from incsym.expr.ast import Atom, Expr, atoms, has_next
from incsym.limits import MAX_RESILIENCE, counter_bits
from incsym.model.spec import (
    PARTS,
    Actions,
    CellGraph,
    Layout,
    Part,
    Perception,
    Rule,
    Settings,
    Spec,
    Tree,
    straight_layout,
)
from incsym.model.yamlsrc import (
    Node,
    decode_input,
    load_located_text,
    override,
    read_input,
    refuse_other_kind,
)
from incsym.names import (
    KEYWORDS,
    MAX_LENGTH,
    bit_clash,
    next_clash,
    reserved_reason,
    reserved_summary,
    syntax_problem,
)

RESERVED = frozenset(KEYWORDS)
# The identifier rule as far as one JSON-schema pattern can state it (an ASCII letter
# first, at most 64 characters); incsym.names decides, and explains a refusal.
NAME_RE = re.compile(rf"^[A-Za-z][A-Za-z0-9_]{{0,{MAX_LENGTH - 1}}}$")
TOP_KEYS = ("name", "description", "trees", "perception", "layout", "actions", "define", "rules",
            "synthesis", "expect")
#: What a spec may declare it expects of synthesis (`expect:`; `incsym batch` checks it).
SPEC_EXPECT = ("realizable", "unrealizable")
# '\A \A' and '\E \E' need an empty sys_init or env_init in omega; incsym always
# emits domain bounds and perception facts there, so only these two apply.
QINITS = ("\\A \\E", "\\E \\A")
EXCLUSIVE = ("exactly_one", "at_most_one", "none")


# --- small validators -------------------------------------------------------
def _keys(node: Node, allowed: Iterable[str], required: Iterable[str] = ()) -> None:
    allowed = tuple(allowed)
    required = tuple(required)
    if not node.is_map():
        raise SpecError(node.loc, f"expected a mapping with keys {', '.join(allowed)}; "
                        f"got {_got(node)}")
    for key, _ in node.items():
        if key not in allowed:
            hint = difflib.get_close_matches(key, allowed, n=1)
            extra = f' (did you mean "{hint[0]}"?)' if hint else ""
            raise SpecError(node.child_loc(key),
                            f'unknown key "{key}"{extra}; valid keys: {", ".join(allowed)}')
    for key in required:
        if node.get(key) is None:
            _missing(node, key, f"required: {', '.join(required)}")


def _missing(node: Node, key: str, note: str) -> None:
    """Raise for `key` missing from mapping `node`, at the line of the mapping's key."""
    where = "top-level " if not node.loc.path else ""
    raise SpecError(node.head(), f'missing required {where}key "{key}" ({note})')


def _got(node: Node) -> str:
    """The value of `node` for a "got ..." clause; containers by kind only."""
    if node.is_seq():
        return "a list" if node.value else "an empty list"
    if node.is_map():
        return "a mapping" if node.value else "an empty mapping"
    return _show(node.value)


def _show(value: Any) -> str:
    text = repr(value) if not isinstance(value, str) else f'"{_escape(value)}"'
    return text if len(text) <= 60 else text[:57] + "..."


def _escape(text: str) -> str:
    """`text` with line breaks and other control characters written as escapes."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _str(node: Node, what: str = "a string") -> str:
    if node.kind != "scalar" or not isinstance(node.value, str):
        raise SpecError(node.loc, f"expected {what}; got {_got(node)}")
    return node.value


def _name(node: Node, what: str = "name") -> str:
    value = node.value if node.kind == "scalar" else None
    if not isinstance(value, str) or isinstance(value, bool):
        hint = ""
        if node.plain_text is not None and isinstance(value, bool | None | int | float):
            kind = ("a boolean" if isinstance(value, bool) else "null" if value is None
                    else "a number")
            hint = (f"; YAML reads the unquoted {node.plain_text} as {kind}, quote it "
                    f'("{node.plain_text}") if it is meant as a name')
        raise SpecError(node.loc, f"{what} must be an identifier ({IDENTIFIER}); got "
                        f"{_got(node)}{hint}")
    _check_ident(value, node.loc, what)
    return value


def identifier(node: Node, what: str) -> str:
    """The identifier in `node`, refused (located) if any engine reserves it."""
    return _name(node, what)


def suggest(word: str, known: Iterable[str]) -> str:
    """' (did you mean "x"?)' for the closest of `known`, or ''."""
    hint = difflib.get_close_matches(word, list(known), n=1)
    return f' (did you mean "{hint[0]}"?)' if hint else ""


IDENTIFIER = f"an ASCII letter, then letters, digits or _, at most {MAX_LENGTH} characters"


def _check_ident(value: str, loc: Location, what: str) -> None:
    """Refuse `value` unless every engine can take it as a name (see incsym.names)."""
    problem = syntax_problem(value)
    if problem is not None:
        raise SpecError(loc, f"{what} must be an identifier ({IDENTIFIER}); got "
                        f"{_show(value)}: {problem}")
    reason = reserved_reason(value)
    if reason is not None:
        raise SpecError(loc, f"{what} {_show(value)} is {reason}; rename it "
                        f"({reserved_summary()})")


def _bool(node: Node) -> bool:
    if node.kind != "scalar" or not isinstance(node.value, bool):
        raise SpecError(node.loc, f"expected true or false; got {_got(node)}")
    return node.value


def _number(node: Node, what: str = "a number", positive: bool = False) -> float:
    v = node.value if node.kind == "scalar" else None
    valid = f"a finite number {'> 0' if positive else '>= 0'}"
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise SpecError(node.loc, f"expected {what}, {valid}; got {_got(node)}")
    if not math.isfinite(v) or v < 0 or (positive and v == 0):
        raise SpecError(node.loc, f"expected {what}, {valid}; got {v}")
    return float(v)


def _int(node: Node, what: str, lo: int, hi: int | None = None) -> int:
    v = node.value if node.kind == "scalar" else None
    if isinstance(v, bool) or not isinstance(v, int) or v < lo or (hi is not None and v > hi):
        rng = f"{lo}..{hi}" if hi is not None else f">= {lo}"
        raise SpecError(node.loc, f"{what} must be an integer {rng}; got {_got(node)}")
    return v


def _seq(node: Node, what: str) -> list[Node]:
    if not node.is_seq():
        raise SpecError(node.loc, f"expected a list of {what}; got {_got(node)}")
    return cast(list[Node], node.value)


# --- entry points -----------------------------------------------------------
def load_spec(path: str | Path, display: str | None = None,
              overrides: dict[str, Any] | None = None) -> Spec:
    """Load and validate the spec at `path` (read once, within the input limit).

    `overrides` sets values at dotted key paths first (`yamlsrc.override`; the
    keys must exist): `incsym sweep`'s spec-level parameters.
    """
    p = Path(path)
    name = display if display is not None else str(p)
    raw = read_input(p, display)
    root = load_located_text(decode_input(raw, name), name)
    if overrides:
        override(root, overrides)
        raw += ("\n# overrides " + json.dumps(overrides, sort_keys=True)).encode()
    return build_spec(root, raw)


def load_spec_text(text: str, name: str = "<spec>") -> Spec:
    """Load and validate a spec given as YAML text."""
    return build_spec(load_located_text(text, name), text.encode())


def build_spec(root: Node, raw: bytes) -> Spec:
    """Validate the located YAML tree `root` into a `Spec`."""
    if not root.is_map():
        raise SpecError(root.loc, f"a spec must be a mapping with keys {', '.join(TOP_KEYS)}; "
                        f"got {_got(root)}")
    refuse_other_kind(root, "spec")
    _keys(root, TOP_KEYS, ("name", "trees", "perception", "actions", "rules"))
    name = _name(cast(Node, root.get("name")), "name")
    desc_node = root.get("description")
    description = _str(desc_node) if desc_node is not None else ""
    trees = _trees(cast(Node, root.get("trees")))
    symbols: dict[str, Tree] = {}
    for t in trees:
        for n in t.nodes:
            if n in symbols:
                raise SpecError(t.loc, f'symbol "{n}" appears in trees "{symbols[n].name}" and '
                                f'"{t.name}"; symbols must be unique across trees')
            symbols[n] = t
    perception = _perception(cast(Node, root.get("perception")), trees)
    layout = _layout(root.get("layout"), root.child_loc("layout"), perception.horizon)
    actions = _actions(cast(Node, root.get("actions")))
    # name clashes between actions, symbols, slots
    taken: dict[str, str] = {s: f'symbol of tree "{t.name}"' for s, t in symbols.items()}
    for t in trees:
        for slot in t.slots():
            for var in (slot, f"{slot}_cell"):
                if var in taken:
                    raise SpecError(t.loc, f'tree "{t.name}" makes variable "{var}", which is '
                                    f"already a {taken[var]}; rename the tree or the symbol")
                taken[var] = f'variable of tree "{t.name}"'
    actions_node = cast(Node, root.get("actions"))
    for a, a_node in zip(actions.names, cast(Node, actions_node.get("names")).value, strict=True):
        if a in taken:
            raise SpecError(a_node.loc, f'action "{a}" is already a {taken[a]}; actions, tree '
                            "symbols and tree variables need distinct names")
    _check_bit_names(trees, actions.names, cast(Node, actions_node.get("names")))
    contributors = state_bit_contributors(trees, layout, perception.horizon, actions)
    _check_state_budget(contributors)
    defines = _defines(root.get("define"), taken, set(actions.names))
    rules = _rules(root.get("rules"), root.child_loc("rules"))
    rules = tuple(_expand_rule(r, defines) for r in rules)
    actions = replace(actions, constraints=tuple(_expand_rule(r, defines)
                                                 for r in actions.constraints))
    settings = _settings(root.get("synthesis"), sum(b for b, _, _ in contributors))
    expect_node = root.get("expect")
    expect = None
    if expect_node is not None:
        if expect_node.value not in SPEC_EXPECT or not isinstance(expect_node.value, str):
            raise SpecError(root.child_loc("expect"), f"expected one of "
                            f"{', '.join(SPEC_EXPECT)}; got {_got(expect_node)}")
        expect = str(expect_node.value)
    spec = Spec(
        name=name,
        file=root.loc.file,
        description=description,
        trees=trees,
        perception=perception,
        layout=layout,
        actions=actions,
        rules=rules,
        settings=settings,
        source_sha256=hashlib.sha256(raw).hexdigest(),
        symbols=symbols,
        expect=expect,
        expect_line=root.child_loc("expect").line if expect_node is not None else 0,
    )
    for rule in (*actions.constraints, *rules):
        _check_rule(spec, rule)
    for dexpr, dloc in defines.values():
        # every definition is checked, used or not: names, distances, X nesting
        _check_expr_names(spec, dexpr, dloc, allow_env=True, allow_next=True)
    st_loc = cast(Node, actions_node.get("stationary")).loc
    _check_expr_names(spec, actions.stationary, st_loc, allow_env=False, allow_next=False,
                      allow_motion=False)
    return spec


def state_bit_contributors(trees: tuple[Tree, ...], layout: Layout, horizon: float,
                           actions: Actions) -> list[tuple[int, str, Location]]:
    """Where the game's state bits come from: (bits, what, where), largest first.

    The same count as `GR1Spec.bits`: per object slot, the bits of its knowledge
    (0..number of symbols) and of its cell (0..cells within the horizon); one
    bit per action.
    """
    cells = len(layout.cells_within(horizon))
    cell_bits = max(1, cells.bit_length())
    out: list[tuple[int, str, Location]] = []
    for t in trees:
        n = len(t.slots())
        kb = max(1, len(t.nodes).bit_length())
        slots = f"{n} slot{'s' if n > 1 else ''}"
        out.append((n * kb, f'tree "{t.name}" {n * kb} ({slots} x {kb} bits for '
                    f"{len(t.nodes)} symbols, line {t.loc.line})", t.loc))
        out.append((n * cell_bits, f'layout {n * cell_bits} for tree "{t.name}" ({slots} x '
                    f"{cell_bits} bits for the {cells} cells within the horizon {horizon:g}, "
                    f"line {layout.loc.line})", layout.loc))
    na = len(actions.names)
    out.append((na, f"actions {na} ({na} action{'s' if na > 1 else ''}, line "
                f"{actions.loc.line})", actions.loc))
    return sorted(out, key=lambda e: -e[0])


def state_bits(spec: Spec) -> int:
    """The state bits of `spec`'s game (`GR1Spec.bits` of either variant)."""
    return sum(b for b, _, _ in state_bit_contributors(spec.trees, spec.layout,
                                                        spec.perception.horizon, spec.actions))


def _check_state_budget(parts: list[tuple[int, str, Location]]) -> None:
    """Refuse a game above `limits.current().max_state_bits`, naming the biggest parts."""
    from incsym import limits

    budget = limits.current().max_state_bits
    total = sum(b for b, _, _ in parts)
    if total <= budget:
        return
    top = "; ".join(what for _, what, _ in parts[:3])
    raise SpecError(parts[0][2], f"the game needs {total} state bits, more than the budget of "
                    f"{budget}; biggest contributors: {top}; simplify the spec or raise the "
                    "budget with `incsym --max-state-bits N ...` (or INCSYM_MAX_STATE_BITS)")


def _check_bit_names(trees: tuple[Tree, ...], actions: tuple[str, ...], names_node: Node) -> None:
    """No variable may be named like an omega bit (``sign_0``) or a gr1py next value
    (``go_next``) of another variable.

    The integer variables are each tree slot and its ``_cell`` variable; the
    variables are those plus the actions.
    """
    owner: dict[str, Tree] = {}
    for t in trees:
        for slot in t.slots():
            owner[slot] = owner[f"{slot}_cell"] = t
    variables: list[tuple[str, str, Location]] = [
        (v, f'variable "{v}" of tree "{t.name}"', t.loc) for v, t in owner.items()]
    variables += [(a, f'action "{a}"', n.loc) for a, n in zip(actions, names_node.value,
                                                            strict=True)]
    every = [v for v, _, _ in variables]
    for name, what, loc in variables:
        kind = "action" if what.startswith("action") else "tree"
        v = bit_clash(name, owner)
        if v is not None:
            raise SpecError(loc, f'{what} has the name of a bit of the integer variable "{v}" '
                            f'(tree "{owner[v].name}"): omega names its bits {v}_0, {v}_1, ...; '
                            f"rename the {kind}")
        v = next_clash(name, every)
        if v is not None:
            raise SpecError(loc, f'{what} has the name of the next value of the variable "{v}": '
                            f"gr1py (incsym synth --cross-check) writes it {v}_next; rename "
                            f"the {kind}")


# --- trees ------------------------------------------------------------------
TREE_KEYS = ("name", "root", "children", "levels", "max_objects", "resolution", "guaranteed")


def _trees(node: Node) -> tuple[Tree, ...]:
    items = _seq(node, "trees")
    if not items:
        raise SpecError(node.loc, "at least one refinement tree is needed")
    out: list[Tree] = []
    seen: set[str] = set()
    for item in items:
        _keys(item, TREE_KEYS, ("name", "root"))
        tname = _name(cast(Node, item.get("name")), "tree name")
        if tname in seen:
            raise SpecError(item.child_loc("name"), f'duplicate tree name "{tname}"')
        seen.add(tname)
        out.append(_tree(item, tname))
    return tuple(out)


def _tree(item: Node, tname: str) -> Tree:
    root = _name(cast(Node, item.get("root")), "root symbol")
    kids: dict[str, tuple[str, ...]] = {}
    kids_loc: dict[str, Location] = {}
    cnode = item.get("children")
    if cnode is not None:
        if not cnode.is_map():
            raise SpecError(cnode.loc, "children must map each symbol to the list of its "
                            f"refinements; got {_got(cnode)}")
        for pname, lst in cnode.items():
            ploc = cnode.child_loc(pname)
            _check_ident(pname, ploc, "symbol")
            if lst.kind == "scalar" and lst.value is None:
                names: list[str] = []
            else:
                names = [_name(x, "symbol") for x in _seq(lst, "symbols")]
            for i, n in enumerate(names):
                if n in names[:i]:
                    raise SpecError(lst.value[i].loc, f'duplicate child "{n}" under "{pname}"; '
                                    "list each refinement once")
            kids[pname] = tuple(names)
            kids_loc[pname] = ploc
    # walk from the root: detect cycles, second parents, unreachable parents
    parent: dict[str, str | None] = {root: None}
    order: list[str] = []
    children: dict[str, tuple[str, ...]] = {}

    def visit(n: str, chain: list[str]) -> None:
        order.append(n)
        cs = kids.get(n, ())
        for c in cs:
            if c in chain or c == n:
                cyc = " -> ".join([*chain[chain.index(c):], n, c]) if c in chain else f"{n} -> {c}"
                raise SpecError(kids_loc[n], f"cycle in refinement tree: {cyc}")
            if c in parent:
                raise SpecError(kids_loc[n], f'symbol "{c}" has two parents: "{parent[c]}" and '
                                f'"{n}"; a refinement tree gives each symbol one parent')
            parent[c] = n
        children[n] = cs
        for c in cs:
            visit(c, [*chain, n])

    visit(root, [])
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
        levels = tuple(_name(x, "level name") for x in _seq(lnode, "level names"))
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
    max_objects = _int(mo, "max_objects", 1, 8) if mo is not None else 1
    tree = Tree(tname, tuple(order), parent, children, levels, max_objects, item.loc)
    res = item.get("resolution")
    gua = item.get("guaranteed")
    if res is not None or gua is not None:
        r = _depth_table(res, (tree,)) if res is not None else None
        g = _depth_table(gua, (tree,)) if gua is not None else r
        table = item.child_loc("resolution" if res is not None else "guaranteed")
        tree = Tree(tname, tuple(order), parent, children, levels, max_objects, item.loc, r, g,
                    table)
    return tree


def _find_cycle(kids: dict[str, tuple[str, ...]], start: str) -> list[str] | None:
    import networkx as nx  # an error path only: loading a good spec never imports it

    g = nx.DiGraph([(p, c) for p, cs in kids.items() for c in cs])
    try:
        cyc = nx.find_cycle(g, start)
    except nx.NetworkXNoCycle:
        return None
    return [e[0] for e in cyc] + [cyc[0][0]]


# --- perception -------------------------------------------------------------
def _depth_table(node: Node, trees: tuple[Tree, ...]) -> tuple[tuple[float, int], ...]:
    if not node.is_map() or not node.value:
        raise SpecError(node.loc, "expected a mapping distance -> level (a level name or a depth "
                        f"number), e.g. {{5: presence, 2: exact}}; got {_got(node)}")
    out: list[tuple[float, int]] = []
    locs: dict[float, Location] = {}
    for key, val in node.items():
        kloc = node.child_loc(key)
        parsed = distance_key(key)
        if parsed is None:
            raise SpecError(kloc, f"distance must be a number >= 0 in ASCII digits (e.g. 4 or "
                            f"2.5); got {_show(key)}")
        dist = parsed
        if dist < 0:
            raise SpecError(kloc, f"distance must be >= 0; got {key}")
        if dist in locs:
            first = next(k for k, _ in node.items() if distance_key(k) == dist)
            raise SpecError(kloc, f'distance {dist:g} is listed twice: as "{first}" (line '
                            f'{locs[dist].line}) and as "{key}"; list each distance once')
        depth = _level(val, trees)
        out.append((dist, depth))
        locs[dist] = kloc
    out.sort(key=lambda e: -e[0])
    # resolution improves (weakly) as the object gets closer
    for (d1, k1), (d2, k2) in itertools.pairwise(out):
        if k2 < k1:
            raise SpecError(locs[d2], f"the level gets coarser as the distance shrinks: depth "
                            f"{_depth_name(k1, trees)} at distance {d1:g} but "
                            f"{_depth_name(k2, trees)} at {d2:g}; a nearer distance needs the "
                            "same or a deeper level")
    return tuple(out)


_DISTANCE_RE = re.compile(r"[0-9]+(?:\.[0-9]*)?|\.[0-9]+")


def distance_key(key: str) -> float | None:
    """The distance that the mapping key `key` writes (ASCII decimal >= 0: 4, 2.5, .5), or None.

    Stricter than `float`, which also takes "1e3", "1_0", "inf" and non-ASCII
    digits such as "٣".
    """
    return float(key) if _DISTANCE_RE.fullmatch(key) else None


def _depth_name(depth: int, trees: tuple[Tree, ...]) -> str:
    """`depth` with its level name when all `trees` agree on one, e.g. ``2 (shape)``."""
    if depth < 0:
        return f"{depth} (none)"
    names = {t.levels[depth] if depth < len(t.levels) else None for t in trees}
    name = names.pop() if len(names) == 1 else None
    return f"{depth} ({name})" if name else str(depth)


def _entry_loc(table: Node, dist: float) -> Location:
    """Location of the entry for `dist` in the distance table `table`."""
    for key, _ in table.items():
        if distance_key(key) == dist:
            return table.child_loc(key)
    return table.loc


def _level(val: Node, trees: tuple[Tree, ...]) -> int:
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
    raise SpecError(val.loc, f"expected a level name or depth number; got {_got(val)}")


def _perception(node: Node, trees: tuple[Tree, ...]) -> Perception:
    _keys(node, ("horizon", "resolution", "guaranteed", "initial"), ("horizon",))
    horizon = _number(cast(Node, node.get("horizon")), "the horizon (in distance units)", True)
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
            _missing(node, "resolution", f'tree "{plain_trees[0].name}" has no resolution of '
                     "its own")
        res: tuple[tuple[float, int], ...] = ()
    else:
        res = _depth_table(res_node, plain_trees)
    gua_node = node.get("guaranteed")
    gua = _depth_table(gua_node, plain_trees) if gua_node is not None else res
    for table, tnode in ((res, res_node), (gua, gua_node)):
        for d, _ in table:
            if d > horizon + 1e-9:
                assert tnode is not None
                raise SpecError(_entry_loc(tnode, d), f"distance {d:g} lies beyond the horizon "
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
                where = _entry_loc(gua_node, d) if gua_node is not None and not own else t.loc
                raise SpecError(where, f'tree "{t.name}": guaranteed depth {_depth_name(dg, (t,))} '
                                f"exceeds the resolvable depth {_depth_name(dr, (t,))} at "
                                f"distance {d:g}; the guarantee may be at most the resolution")
    ini = node.get("initial")
    initial = _str(ini) if ini is not None else "empty"
    if initial not in ("empty", "any"):
        assert ini is not None
        raise SpecError(ini.loc, f'initial must be "empty" or "any"; got {_show(initial)}')
    return Perception(horizon, res, gua, cast(Any, initial), node.loc,
                      node.child_loc("resolution") if res_node is not None else None,
                      node.child_loc("initial") if ini is not None else node.head())


# --- layout -----------------------------------------------------------------
def _layout(node: Node | None, loc: Location, horizon: float) -> Layout:
    if node is None:
        if not float(horizon).is_integer():
            raise SpecError(loc, "the default straight layout needs an integer horizon")
        return Layout(straight_layout(int(horizon)), "c0", True, loc)
    _keys(node, ("straight", "cells", "edges", "target"))
    st = node.get("straight")
    if st is not None:
        if node.get("cells") is not None or node.get("edges") is not None:
            raise SpecError(st.loc, "give either straight: N or cells/edges/target, not both")
        n = _int(st, "straight", 1, 1000)
        if n < horizon:
            raise SpecError(st.loc, f"straight: {n} is shorter than the horizon {horizon:g}: "
                            f"cells at distance {n + 1}..{horizon:g} would not exist; use "
                            f"straight: {horizon:g} (or more) or a smaller horizon")
        return Layout(straight_layout(n), "c0", True, node.loc)
    for key in ("cells", "edges", "target"):
        if node.get(key) is None:
            _missing(node, key, "a layout needs cells, edges and target, or straight: N")
    cells = [_name(x, "cell name") for x in _seq(cast(Node, node.get("cells")), "cell names")]
    dup = {c for c in cells if cells.count(c) > 1}
    if dup:
        raise SpecError(cast(Node, node.get("cells")).loc, f'duplicate cell "{sorted(dup)[0]}"; '
                        "cell names must be distinct")
    known = set(cells)
    weights: dict[tuple[str, str], float] = {}
    edge_locs: dict[tuple[str, str], Location] = {}
    for e in _seq(cast(Node, node.get("edges")), "edges"):
        if e.is_seq() and len(e.value) in (2, 3):
            parts = e.value
            src, dst = _name(parts[0], "cell"), _name(parts[1], "cell")
            w = _number(parts[2], "a weight", True) if len(parts) == 3 else 1.0
        elif e.is_map():
            _keys(e, ("from", "to", "weight"), ("from", "to"))
            src = _name(cast(Node, e.get("from")), "cell")
            dst = _name(cast(Node, e.get("to")), "cell")
            wn = e.get("weight")
            w = _number(wn, "a weight", True) if wn is not None else 1.0
        else:
            raise SpecError(e.loc, f"an edge is [from, to] or [from, to, weight] or "
                            f"{{from, to, weight}}; got {_got(e)}")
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
    target = _name(tnode, "target cell")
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


# --- actions ----------------------------------------------------------------
def _actions(node: Node) -> Actions:
    _keys(node, ("names", "exclusive", "stationary", "constraints"), ("names", "stationary"))
    names_node = cast(Node, node.get("names"))
    names = [_name(x, "action name") for x in _seq(names_node, "action names")]
    if not names:
        raise SpecError(names_node.loc, "at least one action is needed")
    for i, n in enumerate(names):
        if n in names[:i]:
            raise SpecError(names_node.value[i].loc, f'duplicate action "{n}" (first at '
                            f"actions.names[{names.index(n)}]); action names must be distinct")
    ex = node.get("exclusive")
    exclusive = ex.value if ex is not None else "exactly_one"
    if ex is not None and (ex.kind != "scalar" or exclusive not in EXCLUSIVE):
        raise SpecError(ex.loc, f"exclusive must be one of {', '.join(EXCLUSIVE)}; "
                        f"got {_got(ex)}")
    st_node = cast(Node, node.get("stationary"))
    st_text = _str(st_node, "an expression over actions")
    st_expr = _parse(st_text, st_node.loc)
    cons: list[Rule] = []
    cn = node.get("constraints")
    if cn is not None:
        for item in _seq(cn, "constraints"):
            cons.append(_rule(item, "sys_safety", "actions.constraints"))
    return Actions(tuple(names), cast(Any, exclusive), st_expr, st_text, tuple(cons), node.loc,
                   ex.loc if ex is not None else None)


# --- rules ------------------------------------------------------------------
def _parse(text: str, loc: Location) -> Expr:
    try:
        return parse(text)
    except ExprSyntaxError as exc:
        msg = str(exc).replace("expected one of: $END", "expected the end of the expression")
        opened, closed = text.count("("), text.count(")")
        if opened != closed:
            msg += (f"; {opened} \"(\" but {closed} \")\": parentheses must balance")
        shown = text if len(text) <= 80 else text[:77] + "..."
        raise SpecError(loc, f'malformed expression "{shown}": {msg}') from None


def _rule(item: Node, part: Part, prefix: str) -> Rule:
    _keys(item, ("name", "formula"), ("name", "formula"))
    name = _name(cast(Node, item.get("name")), "rule name")
    fnode = cast(Node, item.get("formula"))
    text = _str(fnode, "a formula string")
    where = Location(fnode.loc.file, fnode.loc.line, f"{prefix}.{name}")
    return Rule(name, part, text, _parse(text, where), fnode.loc)


def _rule_where(rule: Rule) -> Location:
    """``part.rule_name`` (``actions.constraints.name`` for constraints), at the formula."""
    prefix = "actions.constraints" if rule.loc.path.startswith("actions.") else rule.part
    return Location(rule.loc.file, rule.loc.line, f"{prefix}.{rule.name}")


def _rules(node: Node | None, loc: Location) -> tuple[Rule, ...]:
    if node is None:
        raise SpecError(loc, 'missing required key "rules"')
    _keys(node, PARTS)
    out: list[Rule] = []
    names: dict[str, Location] = {}
    for part, lst in node.items():
        if lst.kind == "scalar" and lst.value is None:
            continue
        for item in _seq(lst, "rules"):
            r = _rule(item, cast(Part, part), part)
            if r.name in names:
                raise SpecError(item.child_loc("name"), f'duplicate rule name "{r.name}" (first '
                                f"at line {names[r.name].line})")
            names[r.name] = item.child_loc("name")
            out.append(r)
    return tuple(out)


def _defines(node: Node | None, taken: dict[str, str],
             actions: set[str]) -> dict[str, tuple[Expr, Location]]:
    """Named sub-formulas; each may use the ones defined above it."""
    out: dict[str, tuple[Expr, Location]] = {}
    if node is None:
        return out
    if not node.is_map():
        raise SpecError(node.loc, "define must map names to formulas, e.g. "
                        f'{{may_stop: "light & !green_light"}}; got {_got(node)}')
    for name, val in node.items():
        loc = node.child_loc(name)
        _check_ident(name, loc, "definition name")
        if name in taken or name in actions:
            what = taken.get(name, "action")
            raise SpecError(loc, f'"{name}" is already a {what}; a definition needs a new name')
        text = _str(val, "a formula string")
        where = Location(loc.file, val.loc.line, f"define.{name}")
        expr = _substitute(_parse(text, where), out, where)
        out[name] = (expr, where)

    return out


def _substitute(e: Expr, defs: dict[str, tuple[Expr, Location]], loc: Location) -> Expr:
    from incsym.expr.ast import And, Const, Iff, Implies, Next, Not, Or

    match e:
        case Atom(name=name) if name in defs:
            if e.lo is not None or e.exact:
                raise SpecError(loc, f'"{e}": distances and exactly() apply to tree symbols, '
                                f'not to the definition "{name}"; put the distance on a symbol '
                                "inside it")
            return defs[name][0]
        case Atom() | Const():
            return e
        case Not(arg):
            return Not(_substitute(arg, defs, loc))
        case Next(arg):
            return Next(_substitute(arg, defs, loc))
        case And(args):
            return And(tuple(_substitute(a, defs, loc) for a in args))
        case Or(args):
            return Or(tuple(_substitute(a, defs, loc) for a in args))
        case Implies(left, right):
            return Implies(_substitute(left, defs, loc), _substitute(right, defs, loc))
        case Iff(left, right):
            return Iff(_substitute(left, defs, loc), _substitute(right, defs, loc))
    raise AssertionError(e)


def _expand_rule(rule: Rule, defs: dict[str, tuple[Expr, Location]]) -> Rule:
    if not defs:
        return rule
    return replace(rule, expr=_substitute(rule.expr, defs, _rule_where(rule)))


def _settings(node: Node | None, bits: int) -> Settings:
    """The ``synthesis:`` block; `bits`: the game's state bits without a glitch counter."""
    if node is None:
        return Settings()
    _keys(node, ("moore", "plus_one", "qinit", "resilience"))
    d = Settings()
    moore = _bool(n) if (n := node.get("moore")) is not None else d.moore
    plus_one = _bool(n) if (n := node.get("plus_one")) is not None else d.plus_one
    qinit = d.qinit
    if (n := node.get("qinit")) is not None:
        qinit = _str(n)
        if qinit not in QINITS:
            valid = ", ".join(f'"{q}"' for q in QINITS)
            raise SpecError(n.loc, f"qinit must be one of {valid}; got {_show(qinit)}")
    resilience = d.resilience
    if (n := node.get("resilience")) is not None:
        resilience = _resilience(n, moore, bits)
    return Settings(moore, plus_one, qinit, resilience)


def _resilience(node: Node, moore: bool, bits: int) -> int:
    """``synthesis.resilience``: 0..MAX_RESILIENCE, a Mealy game, the counter within budget."""
    from incsym import limits

    k = _int(node, "the glitch budget (steps that may break env_safety)", 0)
    if k > MAX_RESILIENCE:
        raise SpecError(node.loc, f"the glitch budget {k} is beyond incsym's bound of "
                        f"{MAX_RESILIENCE} (a glitch counter of at most "
                        f"{counter_bits(MAX_RESILIENCE)} state bits); use 0..{MAX_RESILIENCE}")
    if k and moore:
        raise SpecError(node.loc, "resilience needs a Mealy game (the controller sees each "
                        "perception before it answers and counts the glitch); this spec "
                        "has moore: true")
    budget = limits.current().max_state_bits
    if bits + counter_bits(k) > budget:
        raise SpecError(node.loc, f"a counter of {k} glitches needs {counter_bits(k)} state "
                        f"bits; with the game's {bits} that exceeds the state-bit budget of "
                        f"{budget}; lower the glitch budget or raise the state-bit budget "
                        "with `incsym --max-state-bits N ...`")
    return k


def _check_rule(spec: Spec, rule: Rule) -> None:
    part = rule.part
    constraint = rule.loc.path.startswith("actions.")
    allow_next = part in ("env_safety", "sys_safety") and not constraint
    if constraint and has_next(rule.expr):
        raise SpecError(_rule_where(rule), "X (next) is not allowed in action constraints; "
                        "they hold at every step, so write them over the current actions")
    if part == "env_init":
        for a in atoms(rule.expr):
            if a.name in spec.actions.names or a.name in ("moving", "stationary"):
                raise SpecError(_rule_where(rule), f'env_init may not use the action "{a.name}"'
                                "; the environment's initial condition is over perception "
                                "symbols (use sys_init for actions)")
    _check_expr_names(spec, rule.expr, _rule_where(rule), allow_env=True,
                      allow_next=allow_next, env_only_next=(part == "env_safety"))


def _check_expr_names(spec: Spec, e: Expr, loc: Location, *, allow_env: bool,
                      allow_next: bool, env_only_next: bool = False,
                      allow_motion: bool = True) -> None:
    """Check X, names and distances of `e`; `loc` names the formula (its path, its line)."""
    if not allow_next and has_next(e):
        raise SpecError(loc, "X (next) is not allowed here; only env_safety and "
                        "sys_safety may look one step ahead")
    if not allow_motion:
        for a in atoms(e):
            if a.name in ("moving", "stationary"):
                raise SpecError(loc, f'"{a.name}" is defined by actions.stationary itself; '
                                f"write it over the actions: {', '.join(spec.actions.names)}")
    _check_nesting(e, loc, False, env_only_next, spec)
    actions = set(spec.actions.names)
    known = sorted(actions | {"moving", "stationary"} | (set(spec.symbols) if allow_env else set()))
    for a in atoms(e):
        if a.name in actions or a.name in ("moving", "stationary"):
            if a.lo is not None or a.exact:
                raise SpecError(loc, f'"{a}": distances and exactly() apply to tree '
                                f"symbols, not actions; tree symbols: {', '.join(spec.symbols)}")
            continue
        if a.name in spec.symbols:
            if not allow_env:
                raise SpecError(loc, f'"{a.name}" is a perception symbol; only actions '
                                f"are allowed here: {', '.join(spec.actions.names)}")
            if a.lo is not None:
                _check_distance(spec, a, loc)
            continue
        hint = difflib.get_close_matches(a.name, known, n=3)
        extra = f"; did you mean {', '.join(hint)}?" if hint else ""
        raise SpecError(loc, f'unknown symbol "{a.name}"{extra}; known: {", ".join(known)}')


def _check_distance(spec: Spec, a: Atom, loc: Location) -> None:
    """A distance range must be ordered and contain a cell within the horizon."""
    assert a.lo is not None and a.hi is not None
    if a.lo > a.hi:
        raise SpecError(loc, f'"{a}": the range {a.lo:g}..{a.hi:g} is empty; write the nearer '
                        f"distance first, e.g. @{a.hi:g}..{a.lo:g}")
    horizon = spec.perception.horizon
    dist = spec.layout.distance
    near = sorted({dist[c] for c in spec.layout.cells_within(horizon)})
    if not any(a.lo - 1e-9 <= d <= a.hi + 1e-9 for d in near):
        rng = f"{a.lo:g}" if a.lo == a.hi else f"{a.lo:g}..{a.hi:g}"
        raise SpecError(loc, f'"{a}": no cell within the horizon {horizon:g} lies at distance '
                        f"{rng}; cell distances: {', '.join(f'{d:g}' for d in near)}")


def _check_nesting(e: Expr, loc: Location, under_next: bool, env_only: bool,
                   spec: Spec) -> None:
    from incsym.expr.ast import And, Iff, Implies, Next, Not, Or

    match e:
        case Next(arg):
            if under_next:
                raise SpecError(loc, "nested X(X(...)) is not GR(1); look at most one step "
                                "ahead")
            _check_nesting(arg, loc, True, env_only, spec)
        case Atom(name=name):
            if under_next and env_only and (name in spec.actions.names or
                                            name in ("moving", "stationary")):
                raise SpecError(loc, f'env_safety may not use X of the action "{name}"; the '
                                "environment moves before the system, so assumptions may "
                                "look ahead at perception symbols only")
        case Not(arg):
            _check_nesting(arg, loc, under_next, env_only, spec)
        case And(args) | Or(args):
            for a in args:
                _check_nesting(a, loc, under_next, env_only, spec)
        case Implies(left, right) | Iff(left, right):
            _check_nesting(left, loc, under_next, env_only, spec)
            _check_nesting(right, loc, under_next, env_only, spec)
        case _:
            pass
