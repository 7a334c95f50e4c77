"""Explain unrealizability in the spec's own terms.

- A minimal unrealizable core: the guarantees (named rules, action
  exclusivity and constraints) are deleted one at a time, in spec order; one
  whose deletion keeps the spec unrealizable is dropped for good. Since
  dropping guarantees only helps the system, every member of the result is
  necessary: removing any one makes the core realizable (the whole spec
  minus that one may still be unrealizable through another core).
- A counter-play: the environment's certified counter-strategy
  (`incsym.certify`, checked by `incsym.verify.counter`), played against the
  controller of the spec weakened by one core member, or against a
  controller of the user's choice. The play ends in the step where that
  controller breaks an original guarantee, or in a cycle on which every
  environment goal holds and some system goal never again.

References: Könighofer, Hofferek, Bloem, "Debugging formal specifications:
a practical approach using model-based diagnosis and counterstrategies",
STTT 2013; Maoz, Ringert, Shalom, "Symbolic repairs for GR(1)
specifications", ICSE 2018 (cores by deletion).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from incsym.errors import Location
from incsym.synth.controller import (
    Controller,
    State,
    synthesize,
)
from incsym.synth.game import Game, build_game
from incsym.translate.gr1 import GR1Spec, Tagged

Key = tuple[str, str]
GUARANTEE_PARTS = ("sys_init", "sys_safety", "sys_prog")


@dataclass
class Guarantee:
    """One deletable guarantee: a named rule, or an actions entry."""

    key: Key
    label: str
    loc: Location | None
    text: str

    def __str__(self) -> str:
        where = f"{self.loc.file}:{self.loc.line}: " if self.loc else ""
        return f"{where}{self.label}: {self.text}"


@dataclass
class CounterPlay:
    """Perceptions chosen by the environment, and the weakened controller's answers."""

    weakened_by: Guarantee | None  # the core member the controller's spec lacks
    steps: list[State]
    violated: list[str]
    loop_start: int | None = None  # a lasso: steps[loop_start:] repeat for ever
    against: str = ""  # the spec of the controller (--against), if not a weakened one
    answered: bool = True  # False: the controller had no answer to the last perception

    @property
    def opponent(self) -> str:
        """Whose controller the environment answered, in words."""
        if self.weakened_by is None:
            return f"the controller of {self.against}"
        return f"the controller of the spec without {self.weakened_by.label}"

    def perceptions(self, gr1: GR1Spec) -> list[dict[str, int]]:
        return [{v: st[v] for v in gr1.env_vars} for st in self.steps]


@dataclass
class Explanation:
    """Core, counter-play and the number of realizability checks it took."""

    core: list[Guarantee]
    counter_play: CounterPlay | None
    checks: int
    note: str = ""
    extra: dict[str, Any] = field(default_factory=dict)
    checked: bool = True  # the counter-strategy passed its independent check (not --no-verify)


def fixed(gr1: GR1Spec, t: Tagged) -> bool:
    """Whether a guarantee conjunct is never deleted.

    Domain bounds, the monitors of an imported file's liveness formulas over
    next values and a K-resilient game's glitch counter (origin kind
    ``resilience``) define the game. Under gr1c's ALL_INIT, SYSINIT restricts
    the initial states the environment may pick, so deleting it would only make
    the spec harder: it is kept like an assumption.
    """
    return t.origin.kind in ("domain", "monitor", "resilience") or (
        gr1.init_rule == "gr1c_all_init" and t.part == "sys_init")


def guarantees(gr1: GR1Spec) -> list[Guarantee]:
    """Deletable guarantees in spec order (domain bounds are never deleted)."""
    out: dict[Key, Guarantee] = {}
    for t in gr1.formulas:
        if t.part not in GUARANTEE_PARTS or fixed(gr1, t):
            continue
        key = (t.origin.kind, t.origin.name)
        if key not in out:
            if t.origin.kind == "source":  # a formula of an imported file: SYSTRANS#3
                label = t.origin.name
            elif t.origin.kind == "rule":
                label = f"{t.part}.{t.origin.name}"
            elif t.origin.detail.startswith("exclusivity"):
                label = "actions.exclusive"
            else:
                label = f"actions.constraints.{t.origin.name}"
            out[key] = Guarantee(key, label, t.origin.loc, t.origin.detail)
    return list(out.values())


def _key(t: Tagged) -> Key:
    return (t.origin.kind, t.origin.name)


def _realizable_with(game: Game, keep: set[Key]) -> bool:
    """Solve `game` with only the guarantees in `keep` (assumptions unchanged)."""
    from incsym.synth import fixpoints

    aut = game.aut
    saved = (aut.init["sys"], aut.action["sys"], aut.win["[]<>"])
    try:
        init, act, goals = aut.true, aut.true, []
        for t, u in game.conjuncts:
            if t.part not in GUARANTEE_PARTS:
                continue
            if not fixed(game.gr1, t) and _key(t) not in keep:
                continue
            if t.part == "sys_init":
                init &= u
            elif t.part == "sys_safety":
                act &= u
            else:
                goals.append(u)
        aut.init["sys"], aut.action["sys"] = init, act
        aut.win["[]<>"] = goals or [aut.true]
        return fixpoints.solve(game).realizable
    finally:
        aut.init["sys"], aut.action["sys"], aut.win["[]<>"] = saved


def minimal_core(gr1: GR1Spec) -> tuple[list[Guarantee], int]:
    """A minimal unrealizable subset of the guarantees, and the solver calls used."""
    game = build_game(gr1)
    gs = guarantees(gr1)
    keep = {g.key for g in gs}
    calls = 0
    for g in gs:
        calls += 1
        if not _realizable_with(game, keep - {g.key}):
            keep.discard(g.key)
    return [g for g in gs if g.key in keep], calls


def weakened(gr1: GR1Spec, drop: Key) -> GR1Spec:
    """`gr1` without the guarantee `drop`."""
    return dataclasses.replace(gr1, formulas=[t for t in gr1.formulas
                                              if not (t.part in GUARANTEE_PARTS and
                                                      _key(t) == drop)])


def core_member(core: list[Guarantee], name: str) -> Guarantee:
    """The member of `core` named `name` (its label, e.g. ``sys_safety.stop``, or bare name).

    Raises `IncsymError` (exit 2) naming the members when none is called so.
    """
    from incsym.errors import IncsymError

    for g in core:
        if name in (g.label, g.label.rpartition(".")[2], g.key[1]):
            return g
    members = ", ".join(g.label for g in core) or "(none)"
    raise IncsymError(f'--drop {name}: not a member of the minimal unrealizable core; its '
                      f"members: {members}")


def counter_play(gr1: GR1Spec, core: list[Guarantee], certificate: Any = None,
                 against: Controller | None = None, against_name: str = "",
                 drop: str | None = None) -> tuple[CounterPlay | None, str]:
    """Play the certified counter-strategy against a controller.

    The certificate (`incsym.certify`, computed here unless given) is the
    environment's winning strategy for `gr1`. It is played against `against`,
    or else against the controller of the spec without one core member: the
    member named `drop` (`core_member`), or the core members in order, rules
    first, skipping those whose weakened spec is still unrealizable. The play
    ends when that controller breaks a guarantee of `gr1`, or on a cycle that
    meets every environment goal and misses a system goal for ever
    (`incsym.certify.play`).
    """
    from incsym.certify.counter import CertificateUnavailable, counter_strategy
    from incsym.certify.play import play

    if certificate is None:
        try:
            certificate = counter_strategy(gr1)
        except CertificateUnavailable as exc:
            return None, f"no counter-strategy: {exc}"
    if certificate.empty_init:
        return None, ("no state satisfies both initial conditions (gr1c's ALL_INIT), so there "
                      "is no play")
    if against is not None:
        p = play(certificate, against)
        return CounterPlay(None, p.steps, p.violated, p.loop_start, against_name,
                           p.answered), ""
    order = sorted(core, key=lambda g: (g.key[0] not in ("rule", "source"),
                                        g.label.startswith(("sys_prog", "SYSGOAL",
                                                            "SYS_LIVENESS"))))
    if drop is not None:
        chosen = core_member(core, drop)
        if synthesize(weakened(gr1, chosen.key)).controller is None:
            return None, (f"the spec without {chosen.label} is still unrealizable (another "
                          "core remains), so there is no controller to play against; drop "
                          "another member")
        order = [chosen]
    for g in order:
        ctrl = synthesize(weakened(gr1, g.key)).controller
        if ctrl is None:
            continue
        p = play(certificate, ctrl)
        return CounterPlay(g, p.steps, p.violated, p.loop_start, "", p.answered), ""
    return None, ("the spec without any one core member is still unrealizable, so there is no "
                  "controller to play against (give one with --against)")


def explain(gr1: GR1Spec, certificate: Any = None, against: Controller | None = None,
            against_name: str = "", checked: bool = True,
            drop: str | None = None) -> Explanation:
    """Minimal core and counter-play for an unrealizable `gr1`.

    `certificate` is its counter-strategy (computed if not given); `against`
    a controller to play it against instead of a weakened spec's; `drop` the
    core member whose removal gives that controller (`counter_play`);
    `checked` whether the certificate passed its independent check (`synth
    --no-verify` skips it), which the text says.
    """
    core, calls = minimal_core(gr1)
    if drop is not None:
        core_member(core, drop)  # refused before the counter-strategy is played
    play, note = counter_play(gr1, core, certificate, against, against_name, drop)
    return Explanation(core, play, calls, note, checked=checked)


def strategy_words(checked: bool) -> str:
    """The counter-strategy in words: certified, or not checked (--no-verify)."""
    return ("the environment's certified counter-strategy" if checked else
            "the environment's counter-strategy (not checked: --no-verify)")


def trace_yaml(gr1: GR1Spec, cp: CounterPlay, checked: bool = True) -> str:
    """The counter-play's perceptions as an `incsym play` trace file."""
    import yaml

    what = cp.violated[0] if cp.violated else "a guarantee"
    if not cp.answered:
        ending = "has no answer to the last one"
    else:
        ending = f"{'breaks' if cp.loop_start is None else 'never again meets'} {what}"
    doc = {
        "description": (f"Counter-play written by incsym explain for {gr1.name} "
                        f"({gr1.variant}): the perceptions {strategy_words(checked)} "
                        f"chose against {cp.opponent}, which then {ending}. Replay them "
                        "against that controller with incsym play."),
        "steps": [gr1.trace_step(st) for st in cp.steps],
    }
    return yaml.safe_dump(doc, sort_keys=False, width=100)
