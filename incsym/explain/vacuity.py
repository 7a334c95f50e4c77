"""Explain a vacuous "realizable": which assumption the controller defeats, and what to change.

A vacuity error (`incsym.synth.vacuity`) says that the controller wins by
blocking the environment. For ``env_liveness_blocked`` this names each
environment liveness assumption the controller can keep from ever holding
again (checked one assumption at a time, `vacuity.blocked_goals`), with its
origin and a reachable state from which it is blocked; for the other kinds
the conjuncts the finding lists. The hint says what to change
(docs/semantics.md, sections 8 and 9).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from incsym.synth.vacuity import Finding, blocked_goals


@dataclass(frozen=True)
class Blocked:
    """An environment assumption the controller can defeat, and where it does."""

    part: str  # env_prog, env_safety or env_init
    origin: str  # the conjunct's origin, in the spec's terms (rule, tree, file:line)
    state: str  # a reachable state from which the controller blocks it ('' if none shown)


@dataclass(frozen=True)
class VacuityExplanation:
    """Why a realizable spec is realizable only vacuously."""

    finding: Finding
    blocked: tuple[Blocked, ...]
    hint: str


def explain_vacuity(game: Any, controller: Any, finding: Finding) -> VacuityExplanation:
    """The assumptions behind the vacuity error `finding` of `controller` on `game`."""
    if finding.kind == "env_liveness_blocked" and controller is not None:
        blocked = tuple(Blocked("env_prog", str(t.origin), state)
                        for t, state in blocked_goals(game, controller.impl, controller.init))
    else:
        part = "env_init" if finding.kind == "env_init_unsat" else "env_safety"
        blocked = tuple(Blocked(part, o, "") for o in finding.origins)
    return VacuityExplanation(finding, blocked, finding.hint)
