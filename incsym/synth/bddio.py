"""BDDs as a JSON node table, written and read through dd's public API only.

dd 0.6's own JSON `dump`/`load` keep a `shelve` in a ``__shelve__`` folder of
the working directory: they fail in a read-only folder, after a killed run
left the folder behind, and when two runs share a folder. This format needs
no file but its own::

    {"format": "incsym-bdd/1",
     "vars": ["sign_0", "sign_1", ...],
     "nodes": [[v, lo, hi], ...],
     "roots": {"impl": r, "init": r}}

A reference ``r`` is 0 (FALSE), 1 (TRUE) or ``k + 2`` for ``nodes[k]``; the node
``[v, lo, hi]`` is the function "if ``vars[v]`` then ``hi`` else ``lo``". Nodes
come children first. They are functions, not CUDD's complemented edges, so a
node and its negation may both be listed; rebuilding with ``ite`` is correct
under any variable order.
"""

from __future__ import annotations

from typing import Any

FORMAT = "incsym-bdd/1"


class BddFileError(ValueError):
    """A node table that cannot be rebuilt (the message says why)."""


def dump(roots: dict[str, Any]) -> dict[str, Any]:
    """The node table of `roots` (dd Functions of one manager)."""
    if not roots:
        return {"format": FORMAT, "vars": [], "nodes": [], "roots": {}}
    bdd = next(iter(roots.values())).bdd
    true, false = bdd.true, bdd.false
    memo: dict[int, int] = {}
    var_ids: dict[str, int] = {}
    nodes: list[list[int]] = []

    def ref(u: Any) -> int:
        if u == false:
            return 0
        if u == true:
            return 1
        return memo[int(u)]

    def cofactors(u: Any) -> tuple[Any, Any]:
        lo, hi = u.low, u.high
        return (~lo, ~hi) if u.negated else (lo, hi)

    for root in roots.values():
        stack = [root]
        while stack:
            u = stack[-1]
            if u in (true, false) or int(u) in memo:
                stack.pop()
                continue
            lo, hi = cofactors(u)
            pending = [c for c in (lo, hi) if c != true and c != false and int(c) not in memo]
            if pending:
                stack.extend(pending)
                continue
            stack.pop()
            vid = var_ids.setdefault(u.var, len(var_ids))
            nodes.append([vid, ref(lo), ref(hi)])
            memo[int(u)] = len(nodes) + 1
    return {"format": FORMAT, "vars": list(var_ids), "nodes": nodes,
            "roots": {k: ref(u) for k, u in roots.items()}}


def load(data: Any, bdd: Any) -> dict[str, Any]:
    """Rebuild the roots of the node table `data` in the dd manager `bdd`.

    Raises `BddFileError` for anything but a well-formed table over variables
    that `bdd` declares.
    """
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise BddFileError(f"not an incsym BDD (format {got!r}, expected {FORMAT!r})")
    names, nodes, roots = data.get("vars"), data.get("nodes"), data.get("roots")
    if not isinstance(names, list) or not all(isinstance(v, str) for v in names):
        raise BddFileError('"vars" must be a list of variable names')
    if not isinstance(nodes, list) or not isinstance(roots, dict):
        raise BddFileError('"nodes" must be a list and "roots" a mapping')
    declared = set(bdd.vars)
    missing = [v for v in names if v not in declared]
    if missing:
        raise BddFileError(f'it uses the variable "{missing[0]}", which this spec\'s game '
                           "does not have (a BDD of another spec)")
    var_fns = [bdd.var(v) for v in names]
    refs: list[Any] = [bdd.false, bdd.true]
    for i, node in enumerate(nodes):
        if not (isinstance(node, list) and len(node) == 3 and
                all(isinstance(x, int) and not isinstance(x, bool) for x in node)):
            raise BddFileError(f"node {i} is not [variable, low, high]")
        v, lo, hi = node
        if not 0 <= v < len(var_fns) or not 0 <= lo < len(refs) or not 0 <= hi < len(refs):
            raise BddFileError(f"node {i} refers to a variable or node that does not exist "
                               "before it")
        refs.append(bdd.ite(var_fns[v], refs[hi], refs[lo]))
    out: dict[str, Any] = {}
    for name, r in roots.items():
        if not isinstance(r, int) or isinstance(r, bool) or not 0 <= r < len(refs):
            raise BddFileError(f'root "{name}" refers to no node')
        out[str(name)] = refs[r]
    return out
