"""`incsym table`: the most permissive safe actions at each reachable knowledge state.

For a perception x' reached from a reachable state (x, y), the actions y'
that keep the car in the system's winning region Z are those with
sys_action(x, y, x', y') and Z(x', y'). The table lists, per reachable
perception, the actions allowed in every context that reaches it ("always")
and those allowed only in some contexts ("sometimes"). This is the paper's
Fig. 3 (Kamale et al., ICRA 2023) made exact: not one strategy's choice, but
every choice that keeps a win possible.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from incsym.columns import columns
from incsym.errors import IncsymError, UnrealizableError
from incsym.synth.controller import show_slot
from incsym.synth.fixpoints import solve
from incsym.synth.game import build_game
from incsym.translate.gr1 import GR1Spec


@dataclass(frozen=True)
class Row:
    """One reachable perception and the actions that keep a win possible.

    For an imported spec (no slots) the perception and each choice are complete
    assignments in the file's names: text ``!x y=2``, JSON ``{"x": false, "y": 2}``;
    an empty list of choices is ``-`` in text and ``[]`` in JSON.
    """

    perception: dict[str, str]  # slot -> node@cell | none; or "env" -> its literals
    always: tuple[str, ...]
    sometimes: tuple[str, ...]
    values: dict[str, Any] | None = None  # imported specs: the same, as values (for JSON)

    def to_json(self) -> dict[str, Any]:
        if self.values is not None:
            return dict(self.values)
        return {"perception": self.perception, "always": list(self.always),
                "sometimes": list(self.sometimes)}


def _values(gr1: GR1Spec, assignment: dict[str, Any], owner: str) -> dict[str, Any]:
    """`owner`'s variables (monitors left out) by the file's names, bool or int."""
    return {info.shown: (bool(assignment[v]) if info.kind == "bool" else int(assignment[v]))
            for v, info in gr1.variables.items()
            if info.owner == owner and not info.aux and v in assignment}


def _literals(values: dict[str, Any]) -> str:
    """``!x y z=2``: every variable, so no assignment prints as nothing."""
    out = [(n if v else f"!{n}") if isinstance(v, bool) else f"{n}={v}"
           for n, v in values.items()]
    return " ".join(out) or "(no variables)"


def _label(gr1: GR1Spec, assignment: dict[str, Any]) -> str:
    if not gr1.slots:  # an imported spec: the system variables' values
        return _literals(_values(gr1, assignment, "sys"))
    acts = [a for a in gr1.actions if assignment.get(a)]
    return "+".join(acts) or "(no action)"


def permissive_table(gr1: GR1Spec, limit: int = 2000) -> list[Row]:
    """Rows for every reachable perception (at most `limit`)."""
    game = build_game(gr1)
    sol = solve(game)
    if not sol.realizable:
        raise UnrealizableError(f"{gr1.file}: unrealizable ({gr1.variant}); there is no "
                                "winning region to stay in (try incsym explain)")
    aut = game.aut
    sp = game.space
    z = sol.win
    env, sys = list(gr1.env_vars), list(gr1.sys_vars)
    names = [*env, *sys]
    sys_p = [f"{v}'" for v in sys]
    zp = sp.prime(z, names)
    ok_step = aut.action["env"] & aut.action["sys"] & zp
    init = aut.init["env"] & aut.init["sys"] & z
    reach = frontier = init
    while frontier != sp.false:
        frontier = sp.image(frontier, ok_step, names) & ~reach
        reach |= frontier
    # perceptions that occur: initial ones and successors
    seen_env = sp.exist(sys, reach)
    percepts = list(sp.pick_iter(seen_env, env))
    if len(percepts) > limit:
        raise IncsymError(f"{len(percepts)} reachable perceptions exceed --max-states {limit}; "
                          "raise --max-states to list them all")
    rows: list[Row] = []
    sys_ok = aut.action["sys"] & zp
    for p in sorted(percepts, key=lambda d: sorted(d.items())):
        now = dict(p)  # typed by the core: bool for Boolean variables, int for integers
        xp = {f"{k}'": v for k, v in now.items()}
        # contexts reaching this perception, and the initial case
        ctx = reach & sp.let(xp, aut.action["env"])
        allowed_any = sp.exist(names, ctx & sp.let(xp, sys_ok))
        allowed_all = sp.forall(names, ~ctx | sp.let(xp, sys_ok))
        is_init = sp.let(now, aut.init["env"]) == sp.true
        if is_init and sp.let(now, sp.exist(sys, init)) != sp.false:
            first = sp.prime(sp.let(now, aut.init["sys"] & z), names)
            allowed_any |= first
            if ctx == sp.false:
                allowed_all = first
            else:
                allowed_all &= first
        picked_any = [{k[:-1]: v for k, v in d.items()}
                      for d in sp.pick_iter(allowed_any, sys_p)]
        picked_all = [{k[:-1]: v for k, v in d.items()}
                      for d in sp.pick_iter(allowed_all & allowed_any, sys_p)]
        anys = [_label(gr1, d) for d in picked_any]
        alls = [_label(gr1, d) for d in picked_all]
        values = dict(now)
        always, sometimes = tuple(sorted(alls)), tuple(sorted(set(anys) - set(alls)))
        if gr1.slots:
            rows.append(Row({s: show_slot(gr1, s, values) for s in gr1.slots}, always,
                            sometimes))
            continue
        env_values = _values(gr1, values, "env")
        choices = {_label(gr1, a): _values(gr1, a, "sys") for a in (*picked_any, *picked_all)}
        rows.append(Row({"env": _literals(env_values)}, always, sometimes, {
            "perception": env_values, "always": [choices[c] for c in always],
            "sometimes": [choices[c] for c in sometimes]}))
    return rows


def format_table(gr1: GR1Spec, rows: list[Row]) -> str:
    slots = list(gr1.slots) or ["env"]
    out = [[*slots, "always allowed", "in some contexts"]]
    for r in rows:
        out.append([*(r.perception[s] for s in slots), ", ".join(r.always) or "-",
                    ", ".join(r.sometimes) or "-"])
    return "\n".join(columns(out)) + "\n"
