"""`Outcome`: what assessing one spec found, and its one verdict."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from incsym.errors import UnrealizableError, VacuityError
from incsym.synth.controller import Controller
from incsym.synth.vacuity import Finding, blocking
from incsym.translate.gr1 import GR1Spec

#: The verdicts of an assessment, from the solvers' disagreement down to success.
Verdict = Literal["disagree", "uncertified", "unrealizable", "vacuous", "unverified",
                  "realizable"]
VERDICTS: tuple[Verdict, ...] = ("disagree", "uncertified", "unrealizable", "vacuous",
                                 "unverified", "realizable")


@dataclass
class Outcome:
    """One spec synthesized, vacuity-checked, verified or certified (`assess`).

    Each check that did not run leaves its field None (`verified` without
    verification, `certified` for a realizable spec or without the check).
    """

    file: str
    gr1: GR1Spec
    engine: str
    realizable: bool
    timings: dict[str, float] = field(default_factory=dict)  # wall seconds per stage
    cpu: dict[str, float] = field(default_factory=dict)  # CPU seconds per stage
    findings: list[Finding] = field(default_factory=list)
    controller: Controller | None = None
    cached: bool = False  # the controller came from incsym's cache (checked before)
    saved: Path | None = None
    strategy_nodes: int | None = None
    verified: bool | None = None
    verify_report: Any = None  # incsym.verify.check.VerifyReport
    verify_message: str = ""  # the counterexample: its message, then its table
    cross_check: dict[str, bool] | None = None
    cross_check_note: str = ""
    explanation: Any = None  # incsym.explain.core.Explanation (unrealizable specs)
    counterplay_saved: Path | None = None
    vacuity: Any = None  # incsym.explain.vacuity.VacuityExplanation (`explain_spec`)
    # unrealizable specs: the environment's counter-strategy and its independent check
    certificate: Any = None
    certified: bool | None = None
    certificate_report: Any = None  # incsym.verify.counter.CounterReport
    certificate_message: str = ""
    certificate_note: str = ""  # why there is no certificate
    certificate_checks: dict[str, bool] = field(default_factory=dict)  # the checks that ran
    certificate_check_note: str = ""
    certificate_saved: Path | None = None
    # an unrealizable glitch budget K: the largest that is (`incsym.synth.resilience.Search`)
    resilience_search: Any = None

    @property
    def disagreement(self) -> bool:
        """--cross-check: the solvers disagree on realizability."""
        return self.cross_check is not None and len(set(self.cross_check.values())) > 1

    @property
    def blocking(self) -> Finding | None:
        """The vacuity error that makes "realizable" vacuous, if any."""
        return blocking(self.findings)

    @property
    def vacuous(self) -> bool:
        return self.blocking is not None

    @property
    def verdict(self) -> Verdict:
        """The one classification of this outcome (worst first, as `VERDICTS`)."""
        if self.disagreement:
            return "disagree"
        if not self.realizable:
            return "uncertified" if self.certified is False else "unrealizable"
        if self.vacuous:
            return "vacuous"
        if self.verified is False:
            return "unverified"
        return "realizable"

    def require_controller(self) -> Controller:
        """The controller; UnrealizableError or VacuityError when there is none to use."""
        where = self.file or self.gr1.name
        if self.controller is None or not self.realizable:
            raise UnrealizableError(f"{where}: unrealizable ({self.gr1.variant})")
        first = self.blocking
        if first is not None:
            raise VacuityError(f"{where} ({self.gr1.variant}): realizable only vacuously: "
                               f"{first.message}", hint=first.hint)
        return self.controller
