"""`run_synth`: the whole `incsym synth` job as one library call."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from incsym.model import load_spec
from incsym.synth.controller import Controller, synthesize
from incsym.synth.vacuity import Finding, check_controller, check_game
from incsym.translate.gr1 import GR1Spec, Variant, translate


@dataclass
class SynthReport:
    """What one synthesis run found, for the terminal and for --json."""

    spec_file: str
    gr1: GR1Spec
    engine: str
    realizable: bool
    timings: dict[str, float]
    findings: list[Finding] = field(default_factory=list)
    controller: Controller | None = None
    saved: Path | None = None
    strategy_nodes: int | None = None
    verified: bool | None = None
    verify_message: str = ""
    cross_check: dict[str, bool] | None = None
    cross_check_note: str = ""
    explanation: Any = None

    @property
    def disagreement(self) -> bool:
        return self.cross_check is not None and len(set(self.cross_check.values())) > 1

    @property
    def vacuous(self) -> bool:
        return any(f.severity == "error" for f in self.findings)

    def to_json(self) -> dict[str, Any]:
        g = self.gr1
        return {
            "spec": g.name,
            "file": self.spec_file,
            "variant": g.variant,
            "engine": self.engine,
            "realizable": self.realizable,
            "vacuous": self.vacuous,
            "variables": {"env": g.env_vars, "sys": g.sys_vars},
            "bits": g.bits(),
            "formulas": len(g.formulas),
            "strategy_nodes": self.strategy_nodes,
            "settings": {"moore": g.settings.moore, "plus_one": g.settings.plus_one,
                         "qinit": g.settings.qinit},
            "findings": [{"severity": f.severity, "kind": f.kind, "message": f.message,
                          "origins": list(f.origins)} for f in self.findings],
            "controller": str(self.saved) if self.saved else None,
            "verified": self.verified,
            "cross_check": self.cross_check,
            "explanation": None if self.explanation is None else {
                "core": [{"label": g.label, "file": g.loc.file if g.loc else None,
                          "line": g.loc.line if g.loc else None, "text": g.text}
                         for g in self.explanation.core],
                "counter_play": None if self.explanation.counter_play is None else {
                    "weakened_by": self.explanation.counter_play.weakened_by.label,
                    "violated": self.explanation.counter_play.violated,
                    "steps": len(self.explanation.counter_play.steps)},
                "note": self.explanation.note},
            "seconds": {k: round(v, 6) for k, v in self.timings.items()},
        }


def controller_path(out_dir: Path, gr1: GR1Spec) -> Path:
    return out_dir / f"{gr1.name}.{gr1.variant}.controller.json"


def run_synth(spec_path: str | Path, variant: Variant = "incremental", engine: str = "omega",
              out_dir: Path | None = None, verify: bool = True,
              cross_check: bool = False) -> SynthReport:
    """Load, translate, solve and check a spec; verify and save the controller."""
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    spec = load_spec(spec_path)
    timings["load"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    gr1 = translate(spec, variant)
    timings["translate"] = time.perf_counter() - t0
    if out_dir is not None:
        from incsym.atomic import check_writable

        check_writable(out_dir)  # before solving, not after
    if engine == "tulip":
        from incsym.synth import tulip_engine

        t0 = time.perf_counter()
        ok, _ = tulip_engine.is_realizable(gr1)
        timings["tulip"] = time.perf_counter() - t0
        return SynthReport(str(spec_path), gr1, engine, ok, timings)
    res = synthesize(gr1)
    timings.update(res.timings)
    t0 = time.perf_counter()
    findings = check_game(res.game)
    ctrl = res.controller
    if ctrl is not None:
        findings += check_controller(res.game, ctrl.impl, ctrl.init)
    timings["vacuity"] = time.perf_counter() - t0
    report = SynthReport(str(spec_path), gr1, engine, res.solution.realizable, timings,
                         findings, ctrl, None, ctrl.size() if ctrl else None)
    if cross_check:
        from incsym.synth import tulip_engine

        t0 = time.perf_counter()
        report.cross_check = {
            "omega": res.solution.realizable,
            "tulip": tulip_engine.is_realizable(gr1, "omega")[0],
        }
        st = gr1.settings
        if not st.moore and not st.plus_one and st.qinit == "\\A \\E":
            report.cross_check["gr1py"] = tulip_engine.is_realizable(gr1, "gr1py")[0]
        else:
            report.cross_check_note = ("gr1py skipped: it supports only moore=False, "
                                       "plus_one=False, qinit='\\A \\E'")
        timings["cross_check"] = time.perf_counter() - t0
    if ctrl is not None and verify and not report.vacuous:
        from incsym.verify.check import format_counterexample
        from incsym.verify.check import verify as verify_controller

        vrep = verify_controller(ctrl)
        timings["verify"] = vrep.seconds
        report.verified = vrep.ok
        if vrep.counterexample is not None:
            report.verify_message = (vrep.counterexample.message + "\n" +
                                     format_counterexample(ctrl, vrep.counterexample))
    if ctrl is not None and out_dir is not None and not report.vacuous and \
            report.verified is not False:
        t0 = time.perf_counter()
        report.saved = controller_path(out_dir, gr1)
        ctrl.save(report.saved)
        timings["save"] = time.perf_counter() - t0
    return report


def checked_controller(gr1: GR1Spec, what: str) -> Controller:
    """Synthesize `gr1`'s controller, refusing unrealizable and vacuous specs.

    `what` names the spec in the error messages.
    """
    from incsym.errors import UnrealizableError, VacuityError

    res = synthesize(gr1)
    if res.controller is None:
        raise UnrealizableError(f"{what}: unrealizable ({gr1.variant})")
    ctrl = res.controller
    bad = [f for f in check_game(res.game) + check_controller(res.game, ctrl.impl, ctrl.init)
           if f.severity == "error"]
    if bad:
        raise VacuityError(f"{what} ({gr1.variant}): realizable only vacuously: "
                           f"{bad[0].message}")
    return ctrl
