"""Which initial states must be winning: the initial-condition rules of omega and gr1c.

`GR1Spec.init_rule` selects the rule. With W the system's winning set, θe
and θs the environment's and the system's initial conditions, x the
environment and y the system variables:

- ``qinit`` (incsym's YAML specs, slugs): omega's rule for `Settings.qinit`;
  for ``'\\A \\E'``, ``∀x. θe → ∃y. θs ∧ W`` (slugs' ``checkRealizability``).
- ``gr1c`` (gr1c's default ALL_ENV_EXIST_SYS_INIT, as ``check_realizable``
  implements it): ``∀x. (∃y. θe ∧ θs) → (∃y. θe ∧ θs ∧ W)``. It differs from
  ``'\\A \\E'`` only when θs (over system variables only, which gr1c checks)
  cannot hold: gr1c then reports realizable, with no initial state.
- ``gr1c_all_init`` (gr1c's ALL_INIT): every state of ``θe ∧ θs`` is in W, and
  there is one.

omega's transducer asserts its own rule, so for the gr1c rules
`transducer_init` replaces the initial relation it builds: the controller may
start in ``θe ∧ θs ∧ W`` (ALL_ENV_EXIST_SYS_INIT) or in every state of
``θe ∧ θs`` (ALL_INIT).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

from incsym.model.spec import Part
from incsym.translate.gr1 import GR1Spec


def _exist(aut: Any, names: list[str], u: Any) -> Any:
    """``\\E names: u`` on the bits of omega's variable table (no omega needed)."""
    bits = [b for n in names for b in aut.vars[n].get("bitnames", [n])]
    return aut.bdd.exist(bits, u) if bits else u


def satisfiable(gr1: GR1Spec, part: Part) -> bool:
    """Whether the conjuncts of `part` (e.g. ``sys_init``) can hold together."""
    import dataclasses

    from incsym.synth.game import build_game

    game = build_game(dataclasses.replace(gr1, formulas=gr1.part(part)))
    u = game.aut.true
    for _, b in game.conjuncts:
        u &= b
    return bool(u != game.aut.false)


def coincides_with_qinit(gr1: GR1Spec) -> str:
    """Why `gr1`'s rule may decide otherwise than qinit '\\A \\E', or "" if it cannot.

    gr1c's ALL_INIT is another rule altogether. gr1c's default has θe over x and
    θs over y only, so ``∃y. θe ∧ θs = θe ∧ ∃y. θs``: it decides as '\\A \\E'
    unless θs cannot hold, where it is realizable (no initial state) and
    '\\A \\E' is not, unless θe cannot hold either.
    """
    if gr1.init_rule == "gr1c_all_init":
        return ("gr1c's ALL_INIT (every state of ENVINIT & SYSINIT winning) is not qinit "
                "'\\A \\E'")
    if gr1.init_rule == "gr1c" and not satisfiable(gr1, "sys_init") and \
            satisfiable(gr1, "env_init"):
        return ("SYSINIT cannot hold: gr1c's ALL_ENV_EXIST_SYS_INIT then calls the spec "
                "realizable (no initial state), qinit '\\A \\E' unrealizable (ENVINIT can "
                "hold and has no initial answer)")
    return ""


def realizable(gr1: GR1Spec, aut: Any, win: Any) -> bool:
    """Whether the winning set `win` satisfies `gr1`'s initial-condition rule."""
    env_init, sys_init = aut.init["env"], aut.init["sys"]
    sys_vars = list(gr1.sys_vars)
    if gr1.init_rule == "gr1c":
        both = env_init & sys_init
        return bool(_exist(aut, sys_vars, both) == _exist(aut, sys_vars, both & win))
    if gr1.init_rule == "gr1c_all_init":
        both = env_init & sys_init
        return bool(both != aut.false and both & ~win == aut.false)
    from omega.games import gr1 as ogr1

    from incsym.quiet import silenced

    with silenced():
        return bool(ogr1.is_realizable(win, aut))


def starts(gr1: GR1Spec, aut: Any, win: Any) -> Any:
    """The states (over x and y) a controller may start in."""
    both = aut.init["env"] & aut.init["sys"]
    return both if gr1.init_rule == "gr1c_all_init" else both & win


def empty_transducer(aut: Any, goal: str) -> None:
    """The controller of a spec that is realizable with no initial state at all.

    omega's transducer asserts a non-empty strategy; with no initial state
    (θe unsatisfiable, or gr1c's SYSINIT unsatisfiable) the controller is empty.
    """
    n = max(1, len(aut.win["[]<>"]))
    aut.declare_variables(**{goal: (0, n - 1)})
    aut.action["impl"] = aut.false
    aut.init["impl"] = aut.false
    aut.varlist["impl"] = [*aut.varlist["sys"], goal]
    aut.prime_varlists()


@contextlib.contextmanager
def omega_transducer(gr1: GR1Spec, aut: Any, win: Any, goal: str) -> Iterator[None]:
    """Run omega's transducer under the spec's rule (a no-op for ``qinit``).

    omega's `make_streett_transducer` asserts `is_realizable` under
    `aut.qinit`; for the gr1c rules it runs with a trivially met condition and
    `aut.init['impl']` is then set to `starts` with the goal counter at 0.
    """
    if gr1.init_rule == "qinit":
        yield
        return
    saved = (aut.init["env"], aut.init["sys"], aut.qinit)
    first = starts(gr1, aut, win)
    aut.init["env"], aut.init["sys"], aut.qinit = aut.false, aut.true, "\\A \\A"
    try:
        yield
    finally:
        aut.init["env"], aut.init["sys"], aut.qinit = saved
    aut.init["impl"] = first & aut.add_expr(f"{goal} = 0")


def situations(gr1: GR1Spec, aut: Any) -> tuple[Any, list[str]]:
    """The initial situations a controller starts from, and the variables they fix.

    The perceptions x with θe (gr1c's default: that admit a θs state), which the
    controller answers; for ALL_INIT every state (x, y) of θe ∧ θs, which the
    environment picks whole.
    """
    env, sys = list(gr1.env_vars), list(gr1.sys_vars)
    env_init, sys_init = aut.init["env"], aut.init["sys"]
    if gr1.init_rule == "gr1c_all_init":
        care, start = [*env, *sys], env_init & sys_init
    elif gr1.init_rule == "gr1c":
        care, start = env, env_init & sys_init
    else:
        care, start = env, env_init
    others = [v for v in aut.vars if v not in care and not v.endswith("'")]
    return _exist(aut, others, start), care
