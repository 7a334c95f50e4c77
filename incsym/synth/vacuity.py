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

from incsym.synth.game import GOAL, Game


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

    @property
    def hint(self) -> str:
        """What to change in the spec so that this error goes away ('' for a warning)."""
        return HINTS.get(self.kind, "") if self.severity == "error" else ""


#: What to change for each kind of vacuity error (docs/semantics.md, sections 8 and 9).
HINTS = {
    "env_init_unsat": "the environment's initial condition cannot hold, so every play is won "
                      "before it starts: relax the env_init conjuncts listed (or the "
                      "perception facts they come from)",
    "env_dead_end": "the controller can steer into a state in which the environment has no "
                    "legal move: weaken the env_safety conjuncts listed, or add a guarantee "
                    "that keeps the car out of that state",
    "env_liveness_blocked": "the controller can keep the environment from ever meeting a "
                            "liveness assumption again (e.g. stand still before the object, "
                            "so it is never passed): add a guarantee that forces progress "
                            "there, as go_after_stopping (after the stop, move) does in "
                            "specs/stop_sign.yaml (docs/semantics.md, section 9), or, if "
                            "the car waits for the world to change (a light turns green, a "
                            "crosswalk clears), declare that level dynamic (section 3.1); "
                            "`incsym explain SPEC` names the blocked assumption",
}


def _vars(game: Game, owner: str, primed: bool = False) -> list[str]:
    names = game.gr1.env_vars if owner == "env" else game.gr1.sys_vars
    return [f"{v}'" for v in names] if primed else list(names)


def image(game: Game, states: Any, trans: Any, names: list[str]) -> Any:
    """Successors of `states` under `trans` (over `names` and their primes)."""
    return game.space.image(states, trans, names)


def reachable(game: Game, init: Any, trans: Any, names: list[str]) -> Any:
    """Least fixpoint of `init` under `image` (images of the new states only)."""
    sp = game.space
    reach = frontier = init
    while frontier != sp.false:
        frontier = sp.image(frontier, trans, names) & ~reach
        reach |= frontier
    return reach


def describe(game: Game, u: Any, extra: list[str] | None = None) -> str:
    """One state of `u`, in the spec's own terms."""
    gr1 = game.gr1
    care = [*gr1.env_vars, *gr1.sys_vars, *(extra or [])]
    d = game.space.pick(u, care)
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
    acts = [a for a in gr1.actions if d.get(a)]
    parts.append("do=" + ("+".join(acts) if acts else "-"))
    return "{" + ", ".join(parts) + "}"


def _culprits(game: Game, part: str, state: Any, quantify: list[str]) -> tuple[str, ...]:
    """A minimal set of `part` conjuncts that, at `state`, leave no assignment."""
    sp = game.space
    items = game.of_part(part)
    keep = list(items)
    for it in list(items):
        trial = [x for x in keep if x is not it]
        u = sp.conj([state, *(b for _, b in trial)])
        if sp.exist(quantify, u) == sp.false:
            keep = trial
    return tuple(str(t.origin) for t, _ in keep)


class _EPre:
    """The environment's controllable predecessor against a system relation.

    ``EPre(T) = \\E x': env_action /\\ \\A y': rel => T'`` over the state
    variables `names` (y' are the primed system variables in `mem_p`).

    With `within` (a set of states closed under the steps of env_action /\\
    rel), the result is intersected with it, and the relations are first
    simplified on it (Coudert's restrict): at a state of `within` they are
    unchanged, and its successors lie in `within`, so EPre there depends on
    T only inside `within`. The checks below need the fixpoint only on the
    reachable states, which are such a set.
    """

    def __init__(self, game: Game, rel: Any, names: list[str], mem_p: list[str],
                 within: Any = None) -> None:
        self.sp = game.space
        env_act = game.aut.action["env"]
        if within is not None:
            from incsym.lazyimport import import_cudd

            cudd = import_cudd()

            env_act = cudd.restrict(env_act, within)
            rel = cudd.restrict(rel, within)
        self.env_act = env_act
        self.rel = rel
        self.within = within
        self.names = names
        self.mem_p = mem_p
        self.env_p = _vars(game, "env", True)

    def __call__(self, target: Any) -> Any:
        sp = self.sp
        # \\A y': rel => T'  =  ~\\E y': rel /\\ ~T'
        tp = sp.prime(target, self.names)
        ok = ~sp.and_exist(self.rel, ~tp, self.mem_p)
        out = sp.and_exist(self.env_act, ok, self.env_p)
        return out if self.within is None else out & self.within


def check_game(game: Game) -> list[Finding]:
    """Vacuity checks on the game arena (no controller needed)."""
    aut = game.aut
    sp = game.space
    out: list[Finding] = []
    env, sys = _vars(game, "env"), _vars(game, "sys")
    env_p = _vars(game, "env", True)
    env_init, sys_init = aut.init["env"], aut.init["sys"]
    if sp.exist(env + sys, env_init) == sp.false:
        out.append(Finding("error", "env_init_unsat",
                           "the environment's initial condition can never hold, so every "
                           "controller wins vacuously",
                           _culprits(game, "env_init", sp.true, env + sys)))
        return out
    dead = ~sp.exist(env_p, aut.action["env"])
    arena = aut.action["env"] & aut.action["sys"]
    reach = reachable(game, env_init & sys_init, arena, env + sys)
    bad = reach & dead
    if bad != sp.false:
        one = _one(game, bad)
        out.append(Finding("warning", "env_dead_end",
                           f"the environment has no legal move in reachable state "
                           f"{describe(game, one)}; a controller could win by steering there",
                           _culprits(game, "env_safety", one, env_p)))
    goals = game.of_part("env_prog")
    if goals:
        if bad == sp.false and _quiet_env_wins(game, reach, [b for _, b in goals]):
            win = reach  # what _env_buchi returns when nothing is lost (proof there)
        else:
            epre = _EPre(game, aut.action["sys"], env + sys, _vars(game, "sys", True), reach)
            win = _env_buchi(game, [b for _, b in goals], epre, reach)
        game.facts["arena_win"] = (reach, win)
        lost = reach & ~win
        if lost != sp.false:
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
    sp = game.space
    out: list[Finding] = []
    env, sys = _vars(game, "env"), [*_vars(game, "sys"), GOAL]
    env_p = _vars(game, "env", True)
    sys_p = [f"{v}'" for v in sys]
    names = env + sys
    loop = aut.action["env"] & impl
    reach = reachable(game, init & aut.init["env"], loop, names)
    dead = ~sp.exist(env_p, aut.action["env"])
    bad = reach & dead
    if bad != sp.false:
        one = _one(game, bad)
        out.append(Finding("error", "env_dead_end",
                           f"the controller reaches state {describe(game, one)}, where the "
                           "environment has no legal move: it wins vacuously",
                           _culprits(game, "env_safety", one, env_p)))
    goals = game.of_part("env_prog")
    if goals and not _arena_covers(game, reach, impl):
        epre = _EPre(game, impl, names, sys_p, reach)
        win = _env_buchi(game, [b for _, b in goals], epre, reach)
        lost = reach & ~win
        if lost != sp.false:
            one = _one(game, lost)
            out.append(Finding("error", "env_liveness_blocked",
                               f"from reachable state {describe(game, one)} the controller "
                               "can keep an environment liveness assumption from ever holding "
                               "again: it wins by blocking the environment",
                               tuple(str(t.origin) for t, _ in goals)))
    return out


def blocked_goals(game: Game, impl: Any, init: Any) -> list[tuple[Any, str]]:
    """The environment liveness assumptions the controller can block, one by one.

    For each ``env_prog`` conjunct J alone: the states of the closed loop
    from which the environment cannot meet J infinitely often against the
    controller (``nu Z. mu Y. (J /\\ EPre_c(Z)) \\/ EPre_c(Y)``, as
    `check_controller` computes for all goals at once). Returns each blocked
    conjunct (`Tagged`) with a reachable state, in the spec's terms, from
    which the controller blocks it.
    """
    aut = game.aut
    sp = game.space
    env, sys = _vars(game, "env"), [*_vars(game, "sys"), GOAL]
    names = env + sys
    sys_p = [f"{v}'" for v in sys]
    reach = reachable(game, init & aut.init["env"], aut.action["env"] & impl, names)
    epre = _EPre(game, impl, names, sys_p, reach)
    out = []
    for tagged, goal in game.of_part("env_prog"):
        lost = reach & ~_env_buchi(game, [goal], epre, reach)
        if lost != sp.false:
            out.append((tagged, describe(game, _one(game, lost))))
    return out


def _arena_covers(game: Game, reach: Any, impl: Any) -> bool:
    """Whether the arena's result (from `check_game`) already shows that the
    controller cannot block the environment's liveness.

    It does when (1) every closed-loop step from a reachable state on which
    the environment keeps its safety keeps the system's safety, so the
    controller's choices are among the safe ones; (2) the closed loop's
    reachable states lie in the arena's; and (3) the environment wins from
    all of them against every safe system. Then it wins against this
    controller too (its predecessor operator only grows when the system's
    choices shrink), and the closed-loop fixpoint would find nothing.
    """
    known = game.facts.get("arena_win")
    if known is None:
        return False
    arena_reach, win = known
    sp = game.space
    aut = game.aut
    if reach & ~win != sp.false:
        return False
    if sp.exist([GOAL], reach) & ~arena_reach != sp.false:
        return False
    steps = reach & aut.action["env"] & impl
    return bool(steps & ~aut.action["sys"] == sp.false)


def _one(game: Game, u: Any) -> Any:
    """A single state (over unprimed variables) of the state set `u`."""
    sp = game.space
    care = [*game.gr1.env_vars, *game.gr1.sys_vars, GOAL]
    d = sp.pick(u, care)
    if not d:
        return u
    return u & sp.cube(d)


def quiet_strategy(game: Game) -> Any:
    """The environment's *quiet* strategy: of the moves ``env_action`` allows in a
    state, the one whose next values are least, variable by variable in
    declaration order (for a YAML spec: nothing new perceived, no refinement,
    each object on the layout's first successor cell).

    It is a sub-relation of ``env_action`` with exactly one move wherever
    ``env_action`` has one.
    """
    sp = game.space
    bits = [b for v in game.gr1.env_vars for b in reversed(sp.bits_of(f"{v}'"))]
    sig = game.aut.action["env"]
    for i, b in enumerate(bits):
        lit = sp.lit(b)
        # states (and earlier next bits) that have a move with this bit 0
        can0 = sp.and_exist_bits(sig, ~lit, bits[i:])
        sig &= ~(lit & can0)
    return sig


def _quiet_env_wins(game: Game, reach: Any, goals: list[Any]) -> bool:
    """A certificate that the environment wins every goal from all of `reach`, so
    that `_env_buchi` over `reach` returns `reach` itself (and nothing is lost).

    Call only when `reach` has no dead end. The system could keep goal J from
    holding again from some state only if it had a trap inside ``reach /\\ ~J``:
    a nonempty set C from which, whatever the environment does, it can answer
    within ρs and stay in C (``C = \\nu Y. ~J /\\ CPre_sys(Y)``; if every such C
    is empty the environment can force each goal from every reachable state,
    and so meet them all infinitely often; Büchi games are determined). Such a
    C holds an infinite play along any environment strategy, in particular the
    quiet one (`quiet_strategy`), hence a cycle of ``quiet /\\ ρs`` steps inside
    ``reach /\\ ~J``, whose states have predecessors inside ``reach /\\ ~J``
    forever. So if the forward pruning ``\\nu Y. reach /\\ ~J /\\ post(Y)`` under
    those steps is empty, no C exists. The proof is one-sided: when the pruning
    leaves states (or the environment's relation reads the system's next
    values), the caller computes the fixpoint.

    Forward sets stay small where the backward ones do not: with K objects, the
    environment's attractor layers count how many distinct cells the objects
    that force a stop occupy (exponential in K on any order that keeps each
    object's bits together), while a state's history depends on little more
    than its farthest object.
    """
    sp = game.space
    names = [*game.gr1.env_vars, *game.gr1.sys_vars]
    env_act = game.aut.action["env"]
    sys_p = set(sp.bits(f"{v}'" for v in [*game.gr1.sys_vars, GOAL]))
    if sp.support(env_act) & sys_p:
        return False
    from incsym.lazyimport import import_cudd

    cudd = import_cudd()
    rel = cudd.restrict(quiet_strategy(game) & game.aut.action["sys"], reach)
    for goal in goals:
        y = reach & ~goal
        while y != sp.false:
            ny = y & sp.image(y, rel, names)
            if ny == y:
                return False
            y = ny
    return True


def _env_buchi(game: Game, goals: list[Any], epre: Any, within: Any = None) -> Any:
    """States (of `within`, if given) from which the environment can visit every
    goal infinitely often: nu Z. /\\_J mu Y. (J /\\ EPre(Z)) \\/ EPre(Y).

    A sweep whose target ``J /\\ EPre(Z)`` for a goal equals the one of the
    previous sweep has the same least fixpoint Y, which is then reused.
    """
    sp = game.space
    z = sp.true if within is None else within
    last: dict[int, tuple[Any, Any]] = {}
    while True:
        zold = z
        for i, g in enumerate(goals):
            target = g & epre(z)
            if i in last and last[i][0] == target:
                y = last[i][1]
            else:
                y = sp.false
                while True:
                    ynew = target | epre(y)
                    if ynew == y:
                        break
                    y = ynew
                last[i] = (target, y)
            z &= y
        if z == zold:
            return z


def blocking(findings: list[Finding]) -> Finding | None:
    """The first finding that makes "realizable" vacuous (severity error), if any."""
    return next((f for f in findings if f.severity == "error"), None)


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
