"""The Python target: one module of a controller that imports only the standard library.

The module holds the tables of `incsym.export.tables` as tuples and the same
API as the C target: `new_state()`, `step(state, perception)` (a status; the
answer and the broken assumptions are left in the state) and `monitor`; plus
`perception(mapping)` and `answer(state)` in the spec's own terms
(``{"sign": "sign_red@c3"}``, action names), and ``python MODULE.py
--identity``, which prints where the code came from.
"""

from __future__ import annotations

import pprint

from incsym.export.c import STATUS_TEXT, STATUSES, identity_json, prefix_of
from incsym.export.tables import Diagram, Tables


def render(t: Tables) -> tuple[str, str]:
    """The module's text and its name (the file is `<name>.py`)."""
    name = prefix_of(t)
    return _module(t, name), name


def _nodes(d: Diagram) -> tuple[tuple[int, int, int, tuple[int, ...]], ...]:
    """The nodes with their children inline; a leaf k is written ~k (negative)."""
    def ref(r: int) -> int:
        return ~r if r < d.n_leaves else r - d.n_leaves

    return tuple((s, sh, m, tuple(ref(c) for c in d.children[b:b + m + 1]))
                 for s, sh, m, b in d.nodes)


def _root(d: Diagram, r: int) -> int:
    return ~r if r < d.n_leaves else r - d.n_leaves


def _py_status(status: str) -> str:
    return STATUS_TEXT[status].replace("the answer is in state->actions",
                                       "answer(state) gives the answer")


def _literal(value: object) -> str:
    return pprint.pformat(value, width=96, compact=True, sort_dicts=False)


def _module(t: Tables, name: str) -> str:
    ident = t.identity
    ne, nm = t.n_env, t.n_mem
    env = tuple(v.shown for v in t.env)
    acts = tuple(v.shown for v in t.mem if v.owner == "sys")
    sys_kinds = tuple(v.kind for v in t.mem if v.owner == "sys")
    aux = tuple(v.shown for v in t.mem if v.owner == "sys" and v.aux)
    values = {v.shown: v.values for v in t.env if v.values}
    kinds = tuple(v.kind for v in t.env)
    limits = tuple((1 << v.width) - 1 for v in t.env)
    slots = {s: (k, c) for s, (k, c) in t.slots.items()}
    n_init = sum(a.part == "env_init" for a in t.assumptions)
    doc = [
        f"Controller of spec {t.name} ({t.variant}), exported by incsym "
        f"{ident['incsym_version']} from {ident['spec_file'] or t.name}.",
        "",
        "Generated code: do not edit. `incsym verify SPEC --code FILE` checks it against",
        "the controller on every reachable (state, perception) pair. Standard library only.",
        "Its identity (spec, variant, SHA-256s): IDENTITY, or `python FILE --identity`.",
        "",
        "Use::",
        "",
        f"    import {name} as ctl",
        "    state = ctl.new_state()",
        "    status = ctl.step(state, ctl.perception({...}))   # raw values in ENV order",
        "    if status == ctl.OK:",
        "        ctl.answer(state)       # {'actions': [...], 'goal': ...}",
        "    else:",
        "        state.broken            # indices into ASSUMPTIONS (a VIOLATION)",
        "",
        "The first step after `new_state()` answers with the strategy's initial choice",
        "(the perception checked against env_init), every later one from the state",
        "(checked against env_safety). The monitor checks each perception before the",
        "controller steps; on a violation the state is left as it was, so the caller",
        "decides what to do. `monitor(state, perception)` checks without stepping.",
        "",
        "Status codes:",
        "",
        *(f"- {s} ({i}): {_py_status(s)}" for i, s in enumerate(STATUSES)),
    ]
    doc_text = "\n".join(doc).replace("\\", "\\\\").replace('"""', '\\"\\"\\"')
    lines = [
        f"# incsym-identity: {identity_json(ident)}",
        f'"""{doc_text}\n"""', "",
        "import json", "import sys", "",
        f"IDENTITY = json.loads({identity_json(ident)!r})",
        'SPEC_SHA256 = IDENTITY["spec_sha256"]',
        'CONTROLLER_SHA256 = IDENTITY["controller_sha256"]', "",
        *(f"{s} = {i}" for i, s in enumerate(STATUSES)),
        f"STATUS = {_literal(tuple(s.lower() for s in STATUSES))}", "",
        "# the perception's variables (ENV), their kinds, the actions, the slots",
        f"ENV = {_literal(env)}", f"KINDS = {_literal(kinds)}",
        "# the system variables (ACTIONS: the actions of a YAML spec), their kinds, and",
        "# those that are an imported spec's auxiliary monitors (not actions)",
        f"ACTIONS = {_literal(acts)}", f"SYS_KINDS = {_literal(sys_kinds)}",
        f"AUX = {_literal(aux)}",
        f"SLOTS = {_literal(slots)}  # object slot: (knowledge variable, cell variable)",
        "# the names of each enumerated variable's values (index = value)",
        f"VALUES = {_literal(values)}",
        "# the environment assumptions the monitor checks: (part, origin)",
        f"ASSUMPTIONS = {_literal(tuple((a.part, a.origin) for a in t.assumptions))}", "",
        f"_NE, _NM, _NINIT = {ne}, {nm}, {n_init}",
        f"_PLIMITS = {_literal(limits)}", f"_ZEROS = {_literal((0,) * (ne + nm))}",
        f"_ANSWERS = {_literal(tuple(t.answers))}",
        f"_INIT, _STEP = {_root(t.strategy, t.init_root)}, {_root(t.strategy, t.step_root)}",
        f"_S = {_literal(_nodes(t.strategy))}",
        f"_MROOTS = {_literal(tuple(_root(t.monitor, r) for r in t.assumption_roots))}",
        f"_M = {_literal(_nodes(t.monitor))}",
        "",
        _CODE,
    ]
    return "\n".join(lines)


_CODE = r'''
class State:
    """The controller's whole state: the last perception and answer, the goal counter.

    `values` holds the perception (ENV order), then the actions (ACTIONS order,
    0 or 1) and the goal counter; `broken` the assumptions the last refused
    perception broke (indices into ASSUMPTIONS).
    """

    __slots__ = ("started", "values", "broken")

    def __init__(self):
        self.started = False
        self.values = [0] * (_NE + _NM)
        self.broken = ()

    def __repr__(self):
        return f"State(started={self.started}, values={self.values})"


def new_state():
    """The state before the first perception."""
    return State()


def _load(state, perception):
    """The value vector (current perception and memory, next perception), or None
    when a value is outside its variable's bits."""
    if len(perception) != _NE:
        raise ValueError(f"a perception has {_NE} values (ENV = {ENV}); got {len(perception)}")
    for x, lim in zip(perception, _PLIMITS):
        if type(x) is not int or not 0 <= x <= lim:
            return None
    if state.started:
        return [*state.values, *perception]
    return [*_ZEROS, *perception]


def _check(state, v):
    if state.started:
        lo, hi = _NINIT, len(_MROOTS)
    else:
        lo, hi = 0, _NINIT
    broken = []
    for i in range(lo, hi):
        r = _MROOTS[i]
        while r >= 0:
            slot, shift, mask, kids = _M[r]
            r = kids[(v[slot] >> shift) & mask]
        if r == -1:  # leaf 0: the assumption is broken
            broken.append(i)
    return tuple(broken)


def step(state, perception):
    """Answer `perception` (raw values in ENV order) from `state`; returns a status.

    On OK the state holds the answer (`answer(state)`); otherwise it is unchanged
    and `state.broken` lists the broken assumptions (empty unless VIOLATION).
    """
    v = _load(state, perception)
    if v is None:
        state.broken = ()
        return BAD_VALUE
    r = _STEP if state.started else _INIT
    nodes = _S
    while r >= 0:
        slot, shift, mask, kids = nodes[r]
        r = kids[(v[slot] >> shift) & mask]
    if r == -1:
        state.broken = _check(state, v)
        return VIOLATION if state.broken else NO_ANSWER
    state.values[:_NE] = perception
    state.values[_NE:] = _ANSWERS[~r - 1]
    state.started = True
    state.broken = ()
    return OK


def monitor(state, perception):
    """The assumptions (indices into ASSUMPTIONS) that `perception` breaks from `state`.

    Raises ValueError for a value outside its variable's bits.
    """
    v = _load(state, perception)
    if v is None:
        raise ValueError(f"a value outside its variable's range: {list(perception)}")
    return _check(state, v)


def perception(mapping):
    """Raw values (ENV order) of a perception in the spec's terms.

    A spec with object slots takes {slot: "node@cell" or "none"} (an omitted slot
    is none); another takes {variable: value}. Raises ValueError naming the fault.
    """
    if not isinstance(mapping, dict):
        raise ValueError(f"a perception is a mapping; got {mapping!r}")
    out = [0] * _NE
    index = {name: i for i, name in enumerate(ENV)}
    if not SLOTS:
        for key, val in mapping.items():
            if key not in index:
                raise ValueError(f"unknown variable {key!r}; variables: {', '.join(ENV)}")
            i = index[key]
            if KINDS[i] == "bool" and val in (True, False):
                out[i] = int(val)
            elif KINDS[i] == "int" and isinstance(val, int) and not isinstance(val, bool):
                out[i] = val
            else:
                want = "true or false" if KINDS[i] == "bool" else "an integer"
                raise ValueError(f"{key!r} takes {want}; got {val!r}")
        return out
    for slot, text in mapping.items():
        if slot not in SLOTS:
            raise ValueError(f"unknown object slot {slot!r}; slots: {', '.join(SLOTS)}")
        if text == "none":
            continue
        if not isinstance(text, str) or "@" not in text:
            raise ValueError(f"{slot!r}: expected \"node@cell\" or \"none\"; got {text!r}")
        node, _, cell = text.partition("@")
        k, c = SLOTS[slot]
        if node not in VALUES[k][1:]:
            raise ValueError(f"{slot!r}: unknown symbol {node!r}; symbols: "
                             f"{', '.join(VALUES[k][1:])}")
        if cell not in VALUES[c][1:]:
            raise ValueError(f"{slot!r}: unknown cell {cell!r}; cells: {', '.join(VALUES[c][1:])}")
        out[index[k]] = VALUES[k].index(node)
        out[index[c]] = VALUES[c].index(cell)
    return out


def answer(state):
    """The last answer: the actions taken (the Boolean system variables that are on,
    auxiliary monitors left out) and the goal counter; for a spec without object
    slots also every system variable's value ("system")."""
    mem = state.values[_NE:]
    out = {"actions": [a for a, k, x in zip(ACTIONS, SYS_KINDS, mem)
                       if k == "bool" and x and a not in AUX], "goal": mem[-1]}
    if not SLOTS:
        out["system"] = {a: (bool(x) if k == "bool" else x)
                         for a, k, x in zip(ACTIONS, SYS_KINDS, mem) if a not in AUX}
    return out


def knowledge(state):
    """The last perception answered, in the spec's terms."""
    cur = state.values[:_NE]
    if not SLOTS:
        return {name: (bool(x) if kind == "bool" else x) for name, kind, x in zip(ENV, KINDS, cur)}
    index = {name: i for i, name in enumerate(ENV)}
    out = {}
    for slot, (k, c) in SLOTS.items():
        kv, cv = cur[index[k]], cur[index[c]]
        out[slot] = "none" if not kv and not cv else f"{VALUES[k][kv]}@{VALUES[c][cv]}"
    return out


if __name__ == "__main__":
    if sys.argv[1:] == ["--identity"]:
        print(json.dumps(IDENTITY, indent=2))
        sys.exit(0)
    print(f"usage: python {sys.argv[0]} --identity", file=sys.stderr)
    sys.exit(2)
'''
