"""A spec's fallback controller (its `fallback:` block) and the check that it can take
over from the primary controller anywhere (docs/faults.md).

The switch is safe when, from every state (perception, actions) the primary
controller can reach under the assumptions, the fallback's strategy wins: for
some value of its goal counter it answers every perception the assumptions
admit next. `takeover_failure` computes the primary's reachable states
symbolically, the fallback's takeover set symbolically (in its own BDD
manager) and compares them state by state; the first state outside is the
refusal, in the spec's terms (each object's knowledge and cell, the actions).
"""

from __future__ import annotations

from typing import Any

from incsym.model.spec import Spec
from incsym.synth.controller import Controller
from incsym.synth.game import GOAL
from incsym.translate.gr1 import Variant, translate


def fallback_controller(spec: Spec, variant: Variant, cache: bool = True) -> Controller:
    """The controller of `spec.fallback` for `variant` (refused like any spec when
    unrealizable or vacuous)."""
    from incsym.assess import controller_of

    assert spec.fallback is not None
    return controller_of(translate(spec.fallback, variant), f"{spec.file} (fallback)", cache)


def takeover_set(fb: Controller) -> Any:
    """The states (perception, actions) from which the fallback's strategy answers every
    admitted next perception, for some value of its goal counter (fb's manager)."""
    game = fb.game
    sp = game.space
    env_p = [f"{v}'" for v in game.env_vars]
    sys_p = [f"{v}'" for v in game.sys_vars]
    answers = sp.exist([*sys_p, f"{GOAL}'"], fb.impl)
    total = sp.forall(env_p, ~game.aut.action["env"] | answers)
    return sp.exist([GOAL], total)


def primary_reachable(ctrl: Controller) -> Any:
    """The states (perception, actions) the controller reaches under the assumptions."""
    from incsym.synth.vacuity import reachable

    game = ctrl.game
    aut = game.aut
    names = [*game.env_vars, *game.sys_vars, GOAL]
    reach = reachable(game, ctrl.init & aut.init["env"], aut.action["env"] & ctrl.impl, names)
    return game.space.exist([GOAL], reach)


def takeover_failure(primary: Controller, fb: Controller) -> str | None:
    """The first state the primary can reach from which the fallback cannot take over,
    described in the spec's terms; None if it can take over everywhere."""
    names = [*primary.game.env_vars, *primary.game.sys_vars]
    reach = primary_reachable(primary)
    take = takeover_set(fb)
    psp, fsp = primary.game.space, fb.game.space
    for state in psp.pick_iter(reach, names):
        if fsp.let(state, take) == fsp.false:
            return show_state(primary, state)
    return None


def show_state(ctrl: Controller, d: dict[str, Any]) -> str:
    """A state as each object's knowledge@cell (or none) and the actions: `{light=
    traffic_light@c2, traction=none, do=stop_in_3}`."""
    gr1 = ctrl.gr1
    parts = []
    for slot in gr1.slots:
        k, c = int(d.get(slot, 0)), int(d.get(f"{slot}_cell", 0))
        parts.append(f"{slot}=none" if not k and not c else
                     f"{slot}={gr1.variables[slot].show(k)}@"
                     f"{gr1.variables[f'{slot}_cell'].show(c)}")
    acts = [a for a in gr1.sys_vars if d.get(a)]
    parts.append("do=" + ("+".join(acts) if acts else "-"))
    return "{" + ", ".join(parts) + "}"


def check_fallback(spec: Spec, primary: Controller, variant: Variant,
                   cache: bool = True) -> tuple[Controller, str | None]:
    """The fallback's controller and the state where it cannot take over (None: safe)."""
    fb = fallback_controller(spec, variant, cache)
    return fb, takeover_failure(primary, fb)
