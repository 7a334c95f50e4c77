"""Check controllers and counter-strategies of the K-resilient game, with a counter of our own.

Synthesis writes the K-resilient game with the glitch counter in the
controller (`incsym.translate.resilience`: a system variable ``_glitch``, a
monitor in sys_safety, each breakable env_safety conjunct weakened while
budget is left). The checks here do not read that game. They write the
same semantics again, differently, from the spec *without* the counter: the
*checker's* counter ``_vglitch`` in 0..K is an environment variable that the
environment's own safety assumption advances,

    ρe_K = ρess ∧ ((ρsoft ∧ _vglitch' = _vglitch)
                   ∨ (¬ρsoft ∧ _vglitch < K ∧ _vglitch' = _vglitch + 1)),

(written conjunct by conjunct: each breakable φ as ``φ | _vglitch' =
_vglitch + 1``, the counter's step, its range) with θe ∧ ``_vglitch = 0``.
The guarantees are the spec's own θs, ρs, Je, Js, nothing of the counter.
A controller's relations (its ``_glitch`` and ``_goal`` are memory the
checker does not trust) and a certificate's (whose reads of ``_glitch`` are
reads of the glitches so far, so they become reads of ``_vglitch``) are
copied into this checker game through their node tables, and the usual
independent checks run on it: `incsym.verify.check.verify` for a controller
(`check.verify_glitches` builds the game with `checker_spec`)
(so a step answering a glitch must keep ρs, every perception within the
budget needs an answer, and liveness is checked on the cycles, which keep
ρe because the counter only grows), `incsym.verify.counter.check_counter`
for a certificate (its moves keep ρess, break ρsoft at most K times).

Checking a K controller with a larger budget (``verify --resilience K+1``)
finds the glitch it has no legal answer for, with the trace.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from incsym.synth import bddio
from incsym.synth.game import Game, build_game
from incsym.translate.formula import Cmp as _Cmp
from incsym.translate.formula import Same, conj, disj, eq, neg, to_bdd
from incsym.translate.gr1 import GR1Spec, Origin, Tagged, VarInfo
from incsym.translate.resilience import GLITCH, base_of, essential

COUNTER = "_vglitch"
"""The checker's own glitch counter (an environment variable of the checker game)."""


def checker_spec(gr1: GR1Spec, k: int, memory: dict[str, tuple[int, int]] | None = None
                 ) -> GR1Spec:
    """The checker game of `gr1` with budget `k` (see the module docstring).

    `memory` adds system variables that no formula mentions (a controller's
    ``_glitch``), so that its relations can be copied in.
    """
    base = base_of(gr1)
    c = COUNTER
    variables = dict(base.variables)
    variables[c] = VarInfo(c, "env", "int", 0, k, label="glitches seen", aux=True)
    for name, (lo, hi) in (memory or {}).items():
        variables[name] = VarInfo(name, "sys", "int", lo, hi, aux=True)
    up = disj([conj([eq(c, v), eq(c, v + 1, True)]) for v in range(k)])
    formulas: list[Tagged] = []
    soft = []
    for t in base.formulas:
        if t.part == "env_safety" and not essential(t, gr1.glitches):
            soft.append(t.formula)
            t = Tagged("env_safety", disj([t.formula, up]), t.origin)
        formulas.append(t)
    seen = Origin("resilience", "glitches seen", None, f"the checker's count, at most {k}")
    formulas += [
        Tagged("env_init", eq(c, 0), seen),
        Tagged("env_safety", conj([_Cmp(c, ">=", 0, True), _Cmp(c, "<=", k, True)]),
               Origin("domain", c, None, f"0..{k}")),
        Tagged("env_safety", disj([Same(c), conj([neg(conj(soft)), up])]), seen),
    ]
    return replace(base, variables=variables, formulas=formulas, resilience=0, glitches=(),
                   base=None)


def _soft(game: Game, gr1: GR1Spec) -> Any:
    """ρsoft of `gr1` (without a counter) as a BDD in `game`."""
    sp = game.space
    cache: dict[Any, Any] = {}
    return sp.conj([to_bdd(t.formula, sp, cache) for t in base_of(gr1).part("env_safety")
                    if not essential(t, gr1.glitches)])


def check_glitch_certificate(gr1: GR1Spec, init: Any, move: Any, update: Any,
                             memory: dict[str, tuple[int, int]], empty_init: bool = False,
                             k: int | None = None) -> Any:
    """`check_counter` of a certificate of `gr1`'s K-resilient game (its BDDs in any
    manager), in the checker game: reads of ``_glitch`` become reads of the
    checker's count, whose step the checker adds to every move."""
    from incsym.verify.counter import check_counter

    k = gr1.resilience if k is None else k
    game = build_game(checker_spec(gr1, k))
    missing = {v: r for v, r in memory.items() if v not in game.aut.vars}
    if missing:  # the certificate's memory (its mode), as `certify` declares it
        game.aut.declare_variables(**missing)
    table = bddio.dump({"init": init, "move": move, "update": update})
    rename = {b: b.replace(GLITCH, COUNTER, 1) for b in table["vars"]
              if b.startswith(f"{GLITCH}_")}
    table["vars"] = [rename.get(b, b) for b in table["vars"]]
    roots = bddio.load(table, game.aut.bdd)
    sp = game.space
    soft = _soft(game, gr1)
    step = (soft & sp.same(COUNTER)) | (~soft & _increment(sp, k))
    return check_counter(game, roots["init"] & sp.cmp(COUNTER, "=", 0), roots["move"] & step,
                         roots["update"], list(memory), empty_init)


def _increment(sp: Any, k: int) -> Any:
    """``_vglitch' = _vglitch + 1`` (from at most k - 1)."""
    return sp.disj([sp.cmp(COUNTER, "=", v) & sp.cmp(COUNTER, "=", v + 1, True)
                    for v in range(k)])


def check_certificate(game: Game, init: Any, move: Any, update: Any,
                      memory: dict[str, tuple[int, int]], empty_init: bool = False) -> Any:
    """The independent check of a certificate of `game`: `check_counter`, or for a
    K-resilient game `check_glitch_certificate` (the checker's own counter)."""
    if game.gr1.resilience:
        return check_glitch_certificate(game.gr1, init, move, update, memory, empty_init)
    from incsym.verify.counter import check_counter

    return check_counter(game, init, move, update, list(memory), empty_init)
