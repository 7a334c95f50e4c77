"""Vacuity checks: is "realizable" earned, or won because the environment is stuck?

Checks, each reported with the origin tags of the rules involved:

- env_init cannot hold (every play is vacuously won);
- reachable environment dead ends: states with no legal environment move;
- environment liveness the system can block while keeping its own safety
  (game level, a warning) or that the synthesized controller blocks (error).

References: Bloem et al., JCSS 2012, Sec. 7 (well-separation; strict
realizability); Maoz and Ringert, "GR(1)*" and spectra's well-separation check.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from incsym.quiet import silenced
from incsym.synth.omega_engine import GOAL, Game


@dataclass(frozen=True)
class Finding:
    """One vacuity finding."""

    severity: str  # error | warning
    kind: str  # env_init_unsat | env_dead_end | env_liveness_blockable | env_liveness_blocked
    message: str
    origins: tuple[str, ...] = field(default_factory=tuple)

    def __str__(self) -> str:
        tags = f" [{'; '.join(self.origins)}]" if self.origins else ""
        return f"{self.severity}: {self.message}{tags}"


def _vars(game: Game, owner: str, primed: bool = False) -> list[str]:
    names = game.gr1.env_vars if owner == "env" else game.gr1.sys_vars
    return [f"{v}'" for v in names] if primed else list(names)


def _unprime(u: Any, aut: Any, names: list[str]) -> Any:
    return aut.replace(u, {f"{v}'": v for v in names})


def image(game: Game, states: Any, trans: Any, names: list[str]) -> Any:
    """Successors of `states` under `trans` (over `names` and their primes)."""
    aut = game.aut
    u = aut.exist(names, states & trans)
    return _unprime(u, aut, names)


def reachable(game: Game, init: Any, trans: Any, names: list[str]) -> Any:
    """Least fixpoint of `init` under `image`."""
    r = init
    while True:
        nxt = r | image(game, r, trans, names)
        if nxt == r:
            return r
        r = nxt


def describe(game: Game, u: Any, extra: list[str] | None = None) -> str:
    """One state of `u`, in the spec's own terms."""
    aut = game.aut
    gr1 = game.gr1
    care = [*gr1.env_vars, *gr1.sys_vars, *(extra or [])]
    with silenced():
        d = aut.pick(u, care_vars=care)
    if d is None:
        return "{}"
    if not gr1.slots:
        return gr1.show({k: v for k, v in d.items() if k in gr1.variables})
    parts = []
    for slot in gr1.slots:
        k, c = d.get(slot, 0), d.get(f"{slot}_cell", 0)
        if not k and not c:
            parts.append(f"{slot}=none")
        else:
            parts.append(f"{slot}={gr1.variables[slot].show(k)}@"
                         f"{gr1.variables[f'{slot}_cell'].show(c)}")
    acts = [a for a in gr1.sys_vars if d.get(a)]
    parts.append("do=" + ("+".join(acts) if acts else "-"))
    return "{" + ", ".join(parts) + "}"


def _culprits(game: Game, part: str, state: Any, quantify: list[str]) -> tuple[str, ...]:
    """A minimal set of `part` conjuncts that, at `state`, leave no assignment."""
    aut = game.aut
    items = game.of_part(part)
    keep = list(items)
    for it in list(items):
        trial = [x for x in keep if x is not it]
        u = state
        for _, b in trial:
            u &= b
        if aut.exist(quantify, u) == aut.false:
            keep = trial
    return tuple(str(t.origin) for t, _ in keep)


def check_game(game: Game) -> list[Finding]:
    """Vacuity checks on the game arena (no controller needed)."""
    aut = game.aut
    out: list[Finding] = []
    env, sys = _vars(game, "env"), _vars(game, "sys")
    env_p = _vars(game, "env", True)
    env_init, sys_init = aut.init["env"], aut.init["sys"]
    if aut.exist(env + sys, env_init) == aut.false:
        out.append(Finding("error", "env_init_unsat",
                           "the environment's initial condition can never hold, so every "
                           "controller wins vacuously",
                           _culprits(game, "env_init", aut.true, env + sys)))
        return out
    dead = ~aut.exist(env_p, aut.action["env"])
    arena = aut.action["env"] & aut.action["sys"]
    reach = reachable(game, env_init & sys_init, arena, env + sys)
    bad = reach & dead
    if bad != aut.false:
        one = _one(game, bad)
        out.append(Finding("warning", "env_dead_end",
                           f"the environment has no legal move in reachable state "
                           f"{describe(game, one)}; a controller could win by steering there",
                           _culprits(game, "env_safety", one, env_p)))
    goals = game.of_part("env_prog")
    if goals:
        sys_p = _vars(game, "sys", True)

        def epre(target: Any) -> Any:
            t = _prime(aut, target, env + sys)
            u = aut.forall(sys_p, ~aut.action["sys"] | t)
            return aut.exist(env_p, aut.action["env"] & u)

        win = _env_buchi(game, [b for _, b in goals], epre)
        lost = reach & ~win
        if lost != aut.false:
            one = _one(game, lost)
            out.append(Finding("warning", "env_liveness_blockable",
                               f"from reachable state {describe(game, one)} the system, "
                               "keeping its safety, can prevent an environment liveness "
                               "assumption from holding again; check the controller "
                               "does not exploit this (incsym synth does)",
                               tuple(str(t.origin) for t, _ in goals)))
    return out


def check_controller(game: Game, impl: Any, init: Any) -> list[Finding]:
    """Vacuity checks on the closed loop of the environment and the controller."""
    aut = game.aut
    out: list[Finding] = []
    env, sys = _vars(game, "env"), [*_vars(game, "sys"), GOAL]
    env_p = _vars(game, "env", True)
    sys_p = [f"{v}'" for v in sys]
    names = env + sys
    loop = aut.action["env"] & impl
    reach = reachable(game, init & aut.init["env"], loop, names)
    dead = ~aut.exist(env_p, aut.action["env"])
    bad = reach & dead
    if bad != aut.false:
        one = _one(game, bad)
        out.append(Finding("error", "env_dead_end",
                           f"the controller reaches state {describe(game, one)}, where the "
                           "environment has no legal move: it wins vacuously",
                           _culprits(game, "env_safety", one, env_p)))
    goals = game.of_part("env_prog")
    if goals:

        def epre(target: Any) -> Any:
            t = _prime(aut, target, names)
            u = aut.forall(sys_p, ~impl | t)
            return aut.exist(env_p, aut.action["env"] & u)

        win = _env_buchi(game, [b for _, b in goals], epre)
        lost = reach & ~win
        if lost != aut.false:
            one = _one(game, lost)
            out.append(Finding("error", "env_liveness_blocked",
                               f"from reachable state {describe(game, one)} the controller "
                               "can keep an environment liveness assumption from ever holding "
                               "again: it wins by blocking the environment",
                               tuple(str(t.origin) for t, _ in goals)))
    return out


def _prime(aut: Any, u: Any, names: list[str]) -> Any:
    return aut.replace(u, {v: f"{v}'" for v in names})


def _one(game: Game, u: Any) -> Any:
    """A single state (over unprimed variables) of the state set `u`."""
    aut = game.aut
    care = [*game.gr1.env_vars, *game.gr1.sys_vars]
    if GOAL in aut.vars:
        care.append(GOAL)
    with silenced():
        d = aut.pick(u, care_vars=care)
    if not d:
        return u
    return u & aut.add_expr(" /\\ ".join(_lit(aut, k, v) for k, v in d.items()))


def _lit(aut: Any, k: str, v: Any) -> str:
    if aut.vars[k]["type"] == "bool":
        return k if v else f"~ {k}"
    return f"({k} = {v})"


def _env_buchi(game: Game, goals: list[Any], epre: Any) -> Any:
    """States from which the environment can visit every goal infinitely often."""
    aut = game.aut
    z = aut.true
    while True:
        zold = z
        for g in goals:
            target = g & epre(z)
            y = aut.false
            while True:
                ynew = target | epre(y)
                if ynew == y:
                    break
                y = ynew
            z &= y
        if z == zold:
            return z


def reported(game: Game, controller: Any = None) -> list[Finding]:
    """The findings of `game` (and of `controller`'s relations), as incsym reports them.

    For a spec read from a gr1c or slugs file the source tool's verdict decides,
    so every finding is a warning there; this is the one place that says so.
    """
    out = check_game(game)
    if controller is not None:
        out += check_controller(game, controller.impl, controller.init)
    if game.gr1.source_format != "yaml":
        out = [replace(f, severity="warning") for f in out]
    return out
