"""The K-resilient game of a GR(1) spec: the environment may break env_safety K times.

A *glitch* is a step whose perception breaks the environment's safety
assumption ρe, yet is still a perception: it keeps the *essential*
conjuncts (`essential`: each variable's declared range, and for YAML specs
the slot encoding "no object perceived iff nothing known", which every
trace and detector output keeps). After a glitch the play goes on from the
state it reached, under the spec's own assumptions from the next step on.
The K-resilient game lets the environment glitch at most K times in a play;
the system must answer every perception within that budget legally (ρs on
every step, glitches included) and meet its liveness guarantees whenever the
environment meets its own (glitches are finitely many, so only the tail of
a play decides liveness). docs/semantics.md, section 14, derives it.

`resilient(gr1, K)` writes that game as an ordinary GR(1) spec over one more
variable, the glitch counter ``_glitch`` in 0..K (a system variable the
controller keeps, like the goal counter: a perception is still only the
spec's environment variables):

- each breakable env_safety conjunct φ becomes ``φ | _glitch < K`` (same
  origin): the environment may break it while budget is left;
- sys_init gets ``_glitch = 0``; sys_safety gets the counter's range and the
  monitor ``_glitch' = _glitch + (0 if ρsoft else 1)``, ρsoft the conjunction
  of the breakable conjuncts over the step (x, y, x').

The counter is a function of the play so far, so who owns it does not change
who wins; keeping it in the controller leaves every perception, trace and
stepping call as it is. With K = 0 the game is `gr1` itself.

References: Ehlers and Topcu, "Resilience to intermittent assumption
violations in reactive synthesis", HSCC 2014 (their counter also counts
violated assumptions and is reset by the system; see section 14 for how this
game differs); Bloem et al., JCSS 78(3), 2012.
"""

from __future__ import annotations

from incsym.limits import MAX_RESILIENCE, counter_bits
from incsym.model.spec import GLITCH_KINDS
from incsym.translate.formula import F, Same, conj, disj, eq, imp, neg
from incsym.translate.gr1 import (
    GLITCH,
    GR1Spec,
    Tagged,
    essential,
    glitch_kind,
    resilient,
)

__all__ = ["GLITCH", "GLITCH_KINDS", "MAX_RESILIENCE", "base_of", "bound", "breakable",
           "check_resilience", "counter_bits", "essential", "glitch_kind", "monitor", "problem",
           "resilient"]


def bound(gr1: GR1Spec, budget: int) -> int:
    """The largest K whose counter fits: at most `MAX_RESILIENCE`, and the game's
    state bits plus the counter's within `budget`."""
    free = budget - base_of(gr1).bits()
    if free <= 0:
        return 0
    return min(MAX_RESILIENCE, (1 << free) - 1)


def problem(gr1: GR1Spec, k: int, budget: int | None = None) -> str:
    """Why `gr1` has no K-resilient game for this `k`, or "" (`budget`: the state-bit
    budget, by default `incsym.limits.current().max_state_bits`)."""
    if budget is None:
        from incsym import limits

        budget = limits.current().max_state_bits
    if k < 0:
        return "the number of glitches must be 0 or more"
    if k and gr1.settings.moore:
        return ("the resilient game is a Mealy game (the controller sees each perception "
                "before it answers it and counts the glitch); this spec has moore: true")
    if k > MAX_RESILIENCE:
        return (f"more than {MAX_RESILIENCE} glitches, incsym's bound (the glitch counter "
                f"has at most {counter_bits(MAX_RESILIENCE)} state bits); use 0..{MAX_RESILIENCE}")
    most = bound(gr1, budget)
    if k > most:
        bits = base_of(gr1).bits()
        return (f"a counter of {k} glitches needs {counter_bits(k)} state bits, and with the "
                f"game's {bits} the total exceeds the state-bit budget of {budget}; use at most "
                f"{most}, or raise the budget with `incsym --max-state-bits N ...`")
    return ""


def check_resilience(gr1: GR1Spec, k: int) -> int:
    """`k`, or an `IncsymError` (exit 2) saying why `gr1` has no K-resilient game."""
    why = problem(gr1, k)
    if why:
        from incsym.errors import IncsymError

        raise IncsymError(f"{gr1.file or gr1.name}: resilience {k}: {why}")
    return k


def breakable(gr1: GR1Spec) -> list[Tagged]:
    """The env_safety conjuncts a glitch of `gr1`'s game may break (of the spec
    without a counter; `gr1.glitches` chooses their kinds)."""
    return [t for t in base_of(gr1).part("env_safety") if not essential(t, gr1.glitches)]


def monitor(soft: F, k: int) -> F:
    """``_glitch' = _glitch + (0 if soft else 1)`` for a counter in 0..k (`resilient`
    writes the same conjunct)."""
    g = GLITCH
    up = disj([conj([eq(g, v), eq(g, v + 1, True)]) for v in range(k)])
    return conj([imp(soft, Same(g)), imp(neg(soft), up)])


def base_of(gr1: GR1Spec) -> GR1Spec:
    """The spec without a glitch counter."""
    return gr1.base if gr1.base is not None else gr1
