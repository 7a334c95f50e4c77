"""The benchmark family P(H, L, b, K): ordinary spec YAML, realizable and non-vacuous.

One full tree of depth L and branching b (``n``, ``n_0`` .. ``n_(b-1)``, ...),
K objects of it in view at once, a straight road of H unit cells. Every level
is resolvable at every distance, but only presence is guaranteed until the
target cell, where the exact symbol is: ``resolution {H: L}``,
``guaranteed {H: 0, 0: L}``. The stop sign is the leaf ``n_0_.._0``; the
nodes on its branch (its ancestors, each exactly, and the leaf) are what "may
be the stop sign". Actions ``move, slow_down, prepare_to_stop, stop``
(exactly one; ``stop`` stands still), with cautious rules as in the stop
sign (`specs/stop_sign.yaml`), written so that they hold with several objects
in view:

- full speed only when nothing is in view, never with something in view;
- prepare (or stop) while what is seen ahead may be the stop sign;
- arriving at the sign forces a stop; a stop happens only at the sign, needs
  ``prepare_to_stop`` just before, and is followed by moving on.

The environment's liveness is "nothing in view infinitely often"; the
system's is "move infinitely often". Every member with H >= 1 is realizable
in the incremental variant, without vacuity findings, and its controller
verifies (the bench checks each one before timing it; the tests check small
ones). The baseline variant, which sees only exact signs, is unrealizable by
design once the tree has depth >= 1: with only presence guaranteed, the sign
may first be seen at the line, too late to prepare.
"""

from __future__ import annotations

import yaml

from incsym.errors import IncsymError

MAX_NODES = 50_000


def nodes(depth: int, branching: int) -> int:
    """Number of tree nodes of depth `depth` and branching `branching`."""
    return sum(branching ** i for i in range(depth + 1))


def family_name(horizon: int, depth: int, branching: int, objects: int) -> str:
    return f"p_h{horizon}_l{depth}_b{branching}_k{objects}"


def family_spec(horizon: int, depth: int, branching: int, objects: int = 1) -> str:
    """The YAML text of P(horizon, depth, branching, objects)."""
    if horizon < 1 or depth < 0 or branching < 1 or not 1 <= objects <= 8:
        raise IncsymError(f"P({horizon}, {depth}, {branching}, {objects}): needs horizon >= 1, "
                          "depth >= 0, branching >= 1 and 1 <= objects <= 8")
    if nodes(depth, branching) > MAX_NODES:
        raise IncsymError(f"P({horizon}, {depth}, {branching}, {objects}): "
                          f"{nodes(depth, branching)} tree nodes, more than {MAX_NODES}")
    children: dict[str, list[str]] = {}
    level = ["n"]
    for _ in range(depth):
        nxt = []
        for p in level:
            kids = [f"{p}_{i}" for i in range(branching)]
            children[p] = kids
            nxt.extend(kids)
        level = nxt
    chain = ["n"]
    for _ in range(depth):
        chain.append(chain[-1] + "_0")
    sign = chain[-1]
    ahead = f"1..{horizon}"
    may_be_sign = " | ".join([*(f"exactly({c})@{ahead}" for c in chain[:-1]),
                              f"{sign}@{ahead}"])
    tree: dict[str, object] = {"name": "obj", "root": "n"}
    if children:
        tree["children"] = children
    if objects > 1:
        tree["max_objects"] = objects
    doc = {
        "name": family_name(horizon, depth, branching, objects),
        "description": (f"Benchmark family P(H={horizon}, L={depth}, b={branching}, "
                        f"K={objects}), written by incsym bench generate: a full tree, every "
                        "level resolvable everywhere, only presence guaranteed until the exact "
                        f"symbol at the line; {sign} is the stop sign."),
        "trees": [tree],
        "perception": {"horizon": horizon, "resolution": {horizon: depth},
                       "guaranteed": {horizon: 0, 0: depth}},
        "layout": {"straight": horizon},
        "actions": {"names": ["move", "slow_down", "prepare_to_stop", "stop"],
                    "exclusive": "exactly_one", "stationary": "stop"},
        "rules": {
            "env_prog": [{"name": "nothing_in_view_infinitely_often", "formula": "!n"}],
            "sys_init": [{"name": "start_moving", "formula": "move"}],
            "sys_safety": [
                {"name": "full_speed_when_clear", "formula": "X(!n) -> X(move)"},
                {"name": "attention_on_presence", "formula": "X(n) -> X(!move)"},
                {"name": "prepare_while_it_may_be_the_sign",
                 "formula": f"X({may_be_sign}) -> X(prepare_to_stop | stop)"},
                {"name": "stop_at_the_line", "formula": f"X({sign}@0) & !{sign}@0 -> X(stop)"},
                {"name": "stop_only_at_the_sign", "formula": f"X(stop) -> X({sign}@0)"},
                {"name": "go_after_stopping", "formula": f"{sign}@0 & stop -> X(!stop)"},
                {"name": "no_abrupt_stop", "formula": "X(stop) -> prepare_to_stop"},
            ],
            "sys_prog": [{"name": "move_infinitely_often", "formula": "move"}],
        },
    }
    head = (f"# P({horizon}, {depth}, {branching}, {objects}): incsym's benchmark family "
            "(incsym bench generate). Realizable and\n# non-vacuous in the incremental "
            "variant; see incsym/bench/family.py for the design.\n")
    return head + yaml.safe_dump(doc, sort_keys=False, width=100)
