"""The `actions:`, `define:` and `rules:` sections of a spec: expressions parsed and checked."""

from __future__ import annotations

import difflib
from dataclasses import replace
from typing import Any, cast

from incsym.errors import Location, SpecError
from incsym.expr import ExprSyntaxError, parse
from incsym.expr.ast import Atom, Expr, atoms, has_next
from incsym.model.spec import (
    PARTS,
    Actions,
    Part,
    Rule,
    Spec,
)
from incsym.model.validate import (
    check_ident,
    check_keys,
    got,
    name_of,
    sequence,
    string,
)
from incsym.model.yamlsrc import (
    Node,
)

EXCLUSIVE = ("exactly_one", "at_most_one", "none")


# --- actions ----------------------------------------------------------------
def read_actions(node: Node) -> Actions:
    check_keys(node, ("names", "exclusive", "stationary", "constraints"), ("names", "stationary"))
    names_node = cast(Node, node.get("names"))
    names = [name_of(x, "action name") for x in sequence(names_node, "action names")]
    if not names:
        raise SpecError(names_node.loc, "at least one action is needed")
    first: dict[str, int] = {}  # a name's first index (a scan of names[:i] was quadratic)
    for i, n in enumerate(names):
        if n in first:
            raise SpecError(names_node.value[i].loc, f'duplicate action "{n}" (first at '
                            f"actions.names[{first[n]}]); action names must be distinct")
        first[n] = i
    ex = node.get("exclusive")
    exclusive = ex.value if ex is not None else "exactly_one"
    if ex is not None and (ex.kind != "scalar" or exclusive not in EXCLUSIVE):
        raise SpecError(ex.loc, f"exclusive must be one of {', '.join(EXCLUSIVE)}; "
                        f"got {got(ex)}")
    st_node = cast(Node, node.get("stationary"))
    st_text = string(st_node, "an expression over actions")
    st_expr = parse_expr(st_text, st_node.loc)
    cons: list[Rule] = []
    cn = node.get("constraints")
    if cn is not None:
        for item in sequence(cn, "constraints"):
            cons.append(read_rule(item, "sys_safety", "actions.constraints"))
    return Actions(tuple(names), cast(Any, exclusive), st_expr, st_text, tuple(cons), node.loc,
                   ex.loc if ex is not None else None)


# --- rules ------------------------------------------------------------------
def parse_expr(text: str, loc: Location) -> Expr:
    try:
        return parse(text)
    except ExprSyntaxError as exc:
        msg = str(exc).replace("expected one of: $END", "expected the end of the expression")
        opened, closed = text.count("("), text.count(")")
        if opened != closed:
            msg += (f"; {opened} \"(\" but {closed} \")\": parentheses must balance")
        shown = text if len(text) <= 80 else text[:77] + "..."
        raise SpecError(loc, f'malformed expression "{shown}": {msg}') from None


def read_rule(item: Node, part: Part, prefix: str) -> Rule:
    check_keys(item, ("name", "formula"), ("name", "formula"))
    name = name_of(cast(Node, item.get("name")), "rule name")
    fnode = cast(Node, item.get("formula"))
    text = string(fnode, "a formula string")
    where = Location(fnode.loc.file, fnode.loc.line, f"{prefix}.{name}")
    return Rule(name, part, text, parse_expr(text, where), fnode.loc)


def _rule_where(rule: Rule) -> Location:
    """``part.rule_name`` (``actions.constraints.name`` for constraints), at the formula."""
    prefix = "actions.constraints" if rule.loc.path.startswith("actions.") else rule.part
    return Location(rule.loc.file, rule.loc.line, f"{prefix}.{rule.name}")


def read_rules(node: Node | None, loc: Location) -> tuple[Rule, ...]:
    if node is None:
        raise SpecError(loc, 'missing required key "rules"')
    check_keys(node, PARTS)
    out: list[Rule] = []
    names: dict[str, Location] = {}
    for part, lst in node.items():
        if lst.kind == "scalar" and lst.value is None:
            continue
        for item in sequence(lst, "rules"):
            r = read_rule(item, cast(Part, part), part)
            if r.name in names:
                raise SpecError(item.child_loc("name"), f'duplicate rule name "{r.name}" (first '
                                f"at line {names[r.name].line})")
            names[r.name] = item.child_loc("name")
            out.append(r)
    return tuple(out)


def read_defines(node: Node | None, taken: dict[str, str],
             actions: set[str]) -> dict[str, tuple[Expr, Location]]:
    """Named sub-formulas; each may use the ones defined above it."""
    out: dict[str, tuple[Expr, Location]] = {}
    if node is None:
        return out
    if not node.is_map():
        raise SpecError(node.loc, "define must map names to formulas, e.g. "
                        f'{{may_stop: "light & !green_light"}}; got {got(node)}')
    for name, val in node.items():
        loc = node.child_loc(name)
        check_ident(name, loc, "definition name")
        if name in taken or name in actions:
            what = taken.get(name, "action")
            raise SpecError(loc, f'"{name}" is already a {what}; a definition needs a new name')
        text = string(val, "a formula string")
        where = Location(loc.file, val.loc.line, f"define.{name}")
        expr = _substitute(parse_expr(text, where), out, where)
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


def expand_rule(rule: Rule, defs: dict[str, tuple[Expr, Location]]) -> Rule:
    if not defs:
        return rule
    return replace(rule, expr=_substitute(rule.expr, defs, _rule_where(rule)))




def check_rule(spec: Spec, rule: Rule) -> None:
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
    check_expr_names(spec, rule.expr, _rule_where(rule), allow_env=True,
                      allow_next=allow_next, env_only_next=(part == "env_safety"))


def check_expr_names(spec: Spec, e: Expr, loc: Location, *, allow_env: bool,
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
    if a.hi > horizon + 1e-9:
        raise SpecError(loc, f'"{a}": the range {a.lo:g}..{a.hi:g} reaches past the horizon '
                        f"{horizon:g} (nothing farther is perceived, so that part of it never "
                        f'holds); write "{replace(a, hi=float(horizon))}"')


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
