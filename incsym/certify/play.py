"""Play a certified counter-strategy against a controller, step by step.

The environment picks its perceptions from the certificate's `move` relation
(and its memory from `update`), the controller answers as `Controller.step`
does. Since the certificate holds against every system, the play ends in one
of three ways: the controller breaks a guarantee of the certificate's spec
(``sys_init`` at step 0, a ``sys_safety`` conjunct on a step), or it has no
answer at all (a controller of another spec, `--against`, made for other
assumptions or another initial condition), or the play repeats a state
(perception, actions, the controller's goal counter and the environment's
memory) on a cycle that meets every environment goal and misses some system
goal.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

from incsym.errors import AssumptionViolation, IncsymError
from incsym.synth.controller import Controller, State
from incsym.synth.omega_engine import GOAL, Game

LIMIT = 10_000


class Certificate(Protocol):
    game: Game
    init: Any
    move: Any
    update: Any
    memory: dict[str, tuple[int, int]]
    empty_init: bool


@dataclass
class Play:
    """The steps (each a full state of the controller), and how the play ends."""

    steps: list[State]
    violated: list[str]
    loop_start: int | None  # a lasso: steps[loop_start:] repeat for ever
    answered: bool = True  # False: the controller had no answer to the last step's perception


def _pick(space: Any, u: Any, care: list[str]) -> dict[str, Any] | None:
    """The least assignment of `care` in `u` (incsym.symbolic: omega's canonical order)."""
    d = space.pick(u, care)
    if d is None:
        return None
    return {k: v for k, v in d.items() if k in care}


def play(cert: Certificate, ctrl: Controller, limit: int = LIMIT) -> Play:
    """The counter-strategy of `cert` against `ctrl` (variables must match)."""
    game = cert.game
    aut = game.aut
    gr1 = game.gr1
    env, sys = list(gr1.env_vars), list(gr1.sys_vars)
    names = [*env, *sys]
    mem = list(cert.memory)
    mem_p = [f"{v}'" for v in mem]
    all_init = gr1.init_rule == "gr1c_all_init"
    first = _pick(game.space, cert.init, [*env, *mem, *(sys if all_init else [])])
    if first is None:
        raise ValueError("the counter-strategy has no initial choice")
    m = {v: first[v] for v in mem}
    if all_init:  # the environment chose the whole initial state; the controller only starts
        start = {v: first[v] for v in names}
        u = ctrl.game.space.let(start, ctrl.init)
        goal = _pick(ctrl.game.space, u, [GOAL])
        if goal is None:  # a controller made for another initial condition
            return Play([start], [f"the controller cannot start in {gr1.show(start)}, a state "
                                  "of ENVINIT & SYSINIT (gr1c's ALL_INIT asks it to start in "
                                  "each)"], None, answered=False)
        state: State = {**start, **goal}
    else:
        x0 = {v: first[v] for v in env}
        try:
            state = ctrl.initial(x0)
        except AssumptionViolation as exc:  # a controller made for other assumptions
            return Play([x0], [f"the controller has no initial answer: {exc}"], None,
                        answered=False)
    steps = [state]
    bad = game.broken("sys_init", {k: state[k] for k in names})
    if bad:
        return Play(steps, bad, None)
    seen = {_key(state, m): 0}
    for _ in range(limit):
        cur = {k: state[k] for k in names}
        choice = game.space.let({**cur, **m}, cert.move)
        xp = _pick(game.space, choice, [f"{v}'" for v in env])
        if xp is None:
            raise ValueError(f"the counter-strategy has no move after {gr1.show(cur)}")
        x1 = {k[:-1]: v for k, v in xp.items()}
        try:
            state = ctrl.step(state, x1)
        except IncsymError as exc:  # no answer (another spec's controller, or a dead end)
            return Play([*steps, x1], [f"the controller has no answer: {exc}"], None,
                        answered=False)
        steps.append(state)
        nxt = {k: state[k] for k in names}
        bad = game.broken("sys_safety", cur, nxt)
        if bad:
            return Play(steps, bad, None)
        upd = game.space.let({**cur, **m, **{f"{k}'": v for k, v in nxt.items()}},
                             cert.update)
        mp = _pick(game.space, upd, mem_p)
        if mp is None:
            raise ValueError(f"the counter-strategy has no memory update after {gr1.show(nxt)}")
        m = {k[:-1]: v for k, v in mp.items()}
        key = _key(state, m)
        if key in seen:
            loop = seen[key]
            cycle = [{k: s[k] for k in names} for s in steps[loop:-1]]
            missed = [str(t.origin) for t, u in game.of_part("sys_prog")
                      if all(game.space.let(s, u) == aut.false for s in cycle)]
            return Play(steps[:-1], missed, loop)
        seen[key] = len(steps) - 1
    raise ValueError(f"no violation and no repeated state within {limit} steps")


def _key(state: State, m: dict[str, Any]) -> tuple[tuple[str, Any], ...]:
    return tuple(sorted({**state, **m}.items()))
