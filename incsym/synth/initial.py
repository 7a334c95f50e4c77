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

from incsym.translate.gr1 import GR1Spec


def realizable(gr1: GR1Spec, aut: Any, win: Any) -> bool:
    """Whether the winning set `win` satisfies `gr1`'s initial-condition rule."""
    env_init, sys_init = aut.init["env"], aut.init["sys"]
    sys_vars = list(gr1.sys_vars)
    if gr1.init_rule == "gr1c":
        both = env_init & sys_init
        return bool(aut.exist(sys_vars, both) == aut.exist(sys_vars, both & win))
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


def unanswered(gr1: GR1Spec, aut: Any, init_impl: Any, mem: list[str]) -> Any:
    """Initial situations the controller's initial relation fails to answer.

    ``qinit`` and ``gr1c``: the initial perceptions x (satisfying θe, and for
    gr1c admitting some θs state) with no answer; ALL_INIT: the states of
    ``θe ∧ θs`` the relation does not start in. `mem` are the system
    variables and the controller's memory.
    """
    env_init, sys_init = aut.init["env"], aut.init["sys"]
    sys_vars = list(gr1.sys_vars)
    if gr1.init_rule == "gr1c_all_init":
        extra = [v for v in mem if v not in sys_vars]
        return env_init & sys_init & ~aut.exist(extra, init_impl)
    must = env_init
    if gr1.init_rule == "gr1c":
        must = aut.exist(sys_vars, env_init & sys_init)
    return must & ~aut.exist(mem, init_impl)
