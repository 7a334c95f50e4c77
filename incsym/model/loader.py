"""Build a `Spec` from YAML, validating once; every fault is a located `SpecError`.

Messages follow one shape: ``FILE:LINE: key.path: what is wrong; what is valid``.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import replace
from pathlib import Path
from typing import Any, cast

from incsym.errors import Location, SpecError
from incsym.limits import MAX_RESILIENCE, counter_bits
from incsym.model.layout import read_layout
from incsym.model.perception import read_perception
from incsym.model.rules import (
    check_expr_names,
    check_rule,
    expand_rule,
    read_actions,
    read_defines,
    read_rules,
)
from incsym.model.spec import (
    GLITCH_KINDS,
    Actions,
    Layout,
    Settings,
    Spec,
    Tree,
)
from incsym.model.trees import read_trees
from incsym.model.validate import (
    boolean,
    check_keys,
    got,
    integer,
    name_of,
    sequence,
    show,
    string,
    suggest,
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
    MAX_LENGTH,
    bit_clash,
    next_clash,
)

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
                        f"got {got(root)}")
    refuse_other_kind(root, "spec")
    check_keys(root, TOP_KEYS, ("name", "trees", "perception", "actions", "rules"))
    name = name_of(cast(Node, root.get("name")), "name")
    desc_node = root.get("description")
    description = string(desc_node) if desc_node is not None else ""
    trees = read_trees(cast(Node, root.get("trees")))
    symbols: dict[str, Tree] = {}
    for t in trees:
        for n in t.nodes:
            if n in symbols:
                raise SpecError(t.loc, f'symbol "{n}" appears in trees "{symbols[n].name}" and '
                                f'"{t.name}"; symbols must be unique across trees')
            symbols[n] = t
    perception = read_perception(cast(Node, root.get("perception")), trees)
    layout = read_layout(root.get("layout"), root.child_loc("layout"), perception.horizon)
    actions = read_actions(cast(Node, root.get("actions")))
    # name clashes between actions, symbols, slots
    taken: dict[str, str] = {s: f'symbol of tree "{t.name}"' for s, t in symbols.items()}
    for t in trees:
        for slot in t.slots():
            for var in _slot_vars(t, slot):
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
    defines = read_defines(root.get("define"), taken, set(actions.names))
    rules = read_rules(root.get("rules"), root.child_loc("rules"))
    rules = tuple(expand_rule(r, defines) for r in rules)
    actions = replace(actions, constraints=tuple(expand_rule(r, defines)
                                                 for r in actions.constraints))
    settings = _settings(root.get("synthesis"), sum(b for b, _, _ in contributors))
    expect_node = root.get("expect")
    expect = None
    if expect_node is not None:
        if expect_node.value not in SPEC_EXPECT or not isinstance(expect_node.value, str):
            raise SpecError(root.child_loc("expect"), f"expected one of "
                            f"{', '.join(SPEC_EXPECT)}; got {got(expect_node)}")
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
        check_rule(spec, rule)
    for dexpr, dloc in defines.values():
        # every definition is checked, used or not: names, distances, X nesting
        check_expr_names(spec, dexpr, dloc, allow_env=True, allow_next=True)
    st_loc = cast(Node, actions_node.get("stationary")).loc
    check_expr_names(spec, actions.stationary, st_loc, allow_env=False, allow_next=False,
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
        if t.dynamic is not None and t.dynamic.dwell > 1:
            db = (t.dynamic.dwell - 1).bit_length()
            out.append((n * db, f'dwell {n * db} for tree "{t.name}" ({slots} x {db} bits for '
                        f"dwell {t.dynamic.dwell}, line {t.dynamic.loc.line})", t.dynamic.loc))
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


def _slot_vars(tree: Tree, slot: str) -> tuple[str, ...]:
    """The integer variables of one object slot: knowledge, cell and (dynamic) dwell."""
    dwell = tree.dwell_var(slot)
    return (slot, f"{slot}_cell") if dwell is None else (slot, f"{slot}_cell", dwell)


def _check_bit_names(trees: tuple[Tree, ...], actions: tuple[str, ...], names_node: Node) -> None:
    """No variable may be named like an omega bit (``sign_0``) or a gr1py next value
    (``go_next``) of another variable.

    The integer variables are each tree slot and its ``_cell`` variable; the
    variables are those plus the actions.
    """
    owner: dict[str, Tree] = {}
    for t in trees:
        for slot in t.slots():
            for var in _slot_vars(t, slot):
                owner[var] = t
    variables: list[tuple[str, str, Location]] = [
        (v, f'variable "{v}" of tree "{t.name}"', t.loc) for v, t in owner.items()]
    variables += [(a, f'action "{a}"', n.loc) for a, n in zip(actions, names_node.value,
                                                            strict=True)]
    every = {v for v, _, _ in variables}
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



def _settings(node: Node | None, bits: int) -> Settings:
    """The ``synthesis:`` block; `bits`: the game's state bits without a glitch counter."""
    if node is None:
        return Settings()
    check_keys(node, ("moore", "plus_one", "qinit", "resilience", "glitches"))
    d = Settings()
    moore = boolean(n) if (n := node.get("moore")) is not None else d.moore
    plus_one = boolean(n) if (n := node.get("plus_one")) is not None else d.plus_one
    qinit = d.qinit
    if (n := node.get("qinit")) is not None:
        qinit = string(n)
        if qinit not in QINITS:
            valid = ", ".join(f'"{q}"' for q in QINITS)
            raise SpecError(n.loc, f"qinit must be one of {valid}; got {show(qinit)}")
    resilience = d.resilience
    if (n := node.get("resilience")) is not None:
        resilience = _resilience(n, moore, bits)
    glitches = d.glitches
    if (n := node.get("glitches")) is not None:
        glitches = _glitch_kinds(n)
    return Settings(moore, plus_one, qinit, resilience, glitches)


def _glitch_kinds(node: Node) -> tuple[str, ...]:
    """``synthesis.glitches``: the kinds of assumptions a glitch may break, each once."""
    out: list[str] = []
    for item in sequence(node, "glitch kinds"):
        kind = string(item, "a glitch kind")
        if kind not in GLITCH_KINDS:
            raise SpecError(item.loc, f"unknown glitch kind {show(kind)}"
                            f"{suggest(kind, GLITCH_KINDS)}; kinds: {', '.join(GLITCH_KINDS)}")
        if kind in out:
            raise SpecError(item.loc, f"glitch kind {show(kind)} is listed twice")
        out.append(kind)
    if not out:
        raise SpecError(node.loc, f"expected at least one glitch kind of {', '.join(GLITCH_KINDS)} "
                        "(leave the key out to let a glitch break any kind)")
    return tuple(sorted(out, key=GLITCH_KINDS.index))


def _resilience(node: Node, moore: bool, bits: int) -> int:
    """``synthesis.resilience``: 0..MAX_RESILIENCE, a Mealy game, the counter within budget."""
    from incsym import limits

    k = integer(node, "the glitch budget (steps that may break env_safety)", 0)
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
