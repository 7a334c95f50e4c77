"""A plain JSON table of BDD nodes, so that a certificate needs nothing but this file.

``{"nodes": [[var, low, high], ...], "roots": {name: ref}}``: node ``k`` (from
2) is ``nodes[k - 2]``, the function "if var then high else low"; a reference
is 1 (true), -1 (false), ``k`` (node k) or ``-k`` (its complement). Every node
comes after its children, so the table loads in one pass.
"""

from __future__ import annotations

from typing import Any


def dump(bdd: Any, roots: dict[str, Any]) -> dict[str, Any]:
    """The node table of `roots` (dd BDD functions of one manager)."""
    index: dict[int, int] = {}
    nodes: list[list[Any]] = []

    def ref(u: Any) -> int:
        if u == bdd.true:
            return 1
        if u == bdd.false:
            return -1
        neg = bool(u.negated)
        reg = ~u if neg else u
        key = int(reg)
        if key not in index:
            level, low, high = bdd.succ(reg)
            lo, hi = ref(low), ref(high)
            nodes.append([bdd.var_at_level(level), lo, hi])
            index[key] = len(nodes) + 1
        return -index[key] if neg else index[key]

    out = {name: ref(u) for name, u in roots.items()}
    return {"nodes": nodes, "roots": out}


def load(bdd: Any, data: Any) -> dict[str, Any]:
    """The roots of a node table, rebuilt in `bdd` (ValueError if it is damaged)."""
    if not isinstance(data, dict) or not isinstance(data.get("nodes"), list) or \
            not isinstance(data.get("roots"), dict):
        raise ValueError('expected {"nodes": [...], "roots": {...}}')
    built: list[Any] = []

    def get(r: Any) -> Any:
        if not isinstance(r, int) or r == 0 or abs(r) - 2 >= len(built):
            raise ValueError(f"bad node reference {r!r}")
        u = bdd.true if abs(r) == 1 else built[abs(r) - 2]
        return u if r > 0 else ~u

    for item in data["nodes"]:
        if not (isinstance(item, list) and len(item) == 3 and isinstance(item[0], str)):
            raise ValueError(f"bad node {item!r}")
        var, lo, hi = item
        if var not in bdd.vars:
            raise ValueError(f"unknown variable {var!r}")
        built.append(bdd.ite(bdd.var(var), get(hi), get(lo)))
    return {str(name): get(r) for name, r in data["roots"].items()}
