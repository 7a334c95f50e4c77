"""`run_synth`: the whole `incsym synth` job as one library call."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from incsym.model import load_spec
from incsym.synth.controller import Controller, synthesize
from incsym.synth.engines import engine as get_engine
from incsym.synth.vacuity import Finding, reported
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
    # unrealizable specs: the environment's counter-strategy and its independent check
    certificate: Any = None
    certified: bool | None = None
    certificate_message: str = ""
    certificate_note: str = ""  # why there is no certificate
    certificate_checks: dict[str, bool] = field(default_factory=dict)  # the checks that ran
    certificate_check_note: str = ""
    certificate_saved: Path | None = None
    # `synth --resilience K` unrealizable: the largest realizable K (`incsym.synth.resilience`)
    resilience_search: Any = None

    @property
    def disagreement(self) -> bool:
        return self.cross_check is not None and len(set(self.cross_check.values())) > 1

    @property
    def vacuous(self) -> bool:
        return any(f.severity == "error" for f in self.findings)

    def to_json(self) -> dict[str, Any]:
        from incsym.explain.core import explanation_json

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
            "certified": self.certified,
            "counterstrategy": str(self.certificate_saved) if self.certificate_saved else None,
            "cross_check": self.cross_check,
            "resilience": g.resilience,
            "largest_resilience": None if self.resilience_search is None else
            self.resilience_search.to_json(),
            "explanation": None if self.explanation is None else explanation_json(
                self.explanation),
            "seconds": {k: round(v, 6) for k, v in self.timings.items()},
        }


def controller_path(out_dir: Path, gr1: GR1Spec) -> Path:
    return out_dir / f"{gr1.name}.{gr1.variant}.controller.json"


def run_synth(spec_path: str | Path, variant: Variant = "incremental", engine: str = "native",
              out_dir: Path | None = None, verify: bool = True,
              cross_check: bool = False, *, fmt: str | None = None,
              gr1c_init: str | None = None, resilience: int | None = None) -> SynthReport:
    """Load, translate, solve and check a spec; verify and save the controller.

    `fmt` and `gr1c_init` choose how a gr1c or slugs file is read
    (`incsym.interchange.load_gr1`); a YAML spec is translated for `variant`.
    `resilience` K solves the K-resilient game instead (None: the spec's own
    ``synthesis.resilience``); unrealizable, the report also holds the
    largest realizable K (`incsym.synth.resilience.search`).
    """
    from incsym.interchange import detect_format, load_gr1

    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    if detect_format(spec_path, fmt) == "yaml" and gr1c_init is None:
        spec = load_spec(spec_path)
        timings["load"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        gr1 = translate(spec, variant)
        timings["translate"] = time.perf_counter() - t0
    else:
        gr1 = load_gr1(spec_path, variant, fmt, gr1c_init)
        timings["load"] = time.perf_counter() - t0
    if resilience is not None:
        from incsym.translate.resilience import check_resilience, resilient

        gr1 = resilient(gr1, check_resilience(gr1, resilience))
    eng = get_engine(engine)
    if not eng.controllers or cross_check:
        from incsym.synth.tulip_engine import refusal

        why = refusal(gr1)
        if why:
            from incsym.errors import IncsymError

            raise IncsymError(f"{spec_path}: {why}")
    if out_dir is not None:
        from incsym.atomic import check_writable

        check_writable(out_dir)  # before solving, not after
    if not eng.controllers:
        t0 = time.perf_counter()
        ok = eng.realizable(gr1)
        timings[engine] = time.perf_counter() - t0
        return SynthReport(str(spec_path), gr1, engine, ok, timings)
    res = synthesize(gr1, engine)
    timings.update(res.timings)
    t0 = time.perf_counter()
    ctrl = res.controller
    findings = reported(res.game, ctrl)
    timings["vacuity"] = time.perf_counter() - t0
    if ctrl is not None and ctrl.init == res.game.aut.false:
        findings.append(Finding("warning", "no_initial_state",
                                "no initial state satisfies both initial conditions; the spec "
                                "is realizable only vacuously (gr1c's check_realizable then "
                                "compares two empty sets)" if gr1.init_rule == "gr1c" else
                                "no initial state satisfies both initial conditions; the spec "
                                "is realizable only vacuously"))
    report = SynthReport(str(spec_path), gr1, engine, res.solution.realizable, timings,
                         findings, ctrl, None, ctrl.size() if ctrl else None)
    if cross_check:
        from incsym.synth import tulip_engine

        t0 = time.perf_counter()
        report.cross_check = {engine: res.solution.realizable}
        from incsym.synth.engines import ENGINES

        for other, eng_other in ENGINES.items():  # the other controller engines
            if other != engine and eng_other.controllers:
                report.cross_check[other] = eng_other.realizable(gr1)
        report.cross_check["tulip"] = tulip_engine.is_realizable(gr1, "omega")[0]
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
    if ctrl is None:
        certify(report, out_dir, check=verify)
        if gr1.resilience:
            from incsym.synth.resilience import search

            t0 = time.perf_counter()
            report.resilience_search = search(gr1, gr1.resilience - 1)
            timings["resilience_search"] = time.perf_counter() - t0
    return report


def certified(gr1: GR1Spec, check: bool = True) -> tuple[Any, Any, str]:
    """The counter-strategy of an unrealizable `gr1` and (with `check`) its independent check.

    Returns ``(counter_strategy, report, note)``; the first two are None, with
    the reason in `note`, when the spec's semantics have no counter-strategy;
    the report is None without `check`. The check runs on the certificate as
    saved: its node table is read back into a fresh game
    (`incsym.certify.store.reload`) before `incsym.verify.counter.check_counter`
    runs.
    """
    from incsym.certify import store
    from incsym.certify.counter import CertificateUnavailable, counter_strategy
    from incsym.verify.resilience import check_certificate

    try:
        cs = counter_strategy(gr1)
    except CertificateUnavailable as exc:
        return None, None, str(exc)
    if not check:
        return cs, None, ""
    back = store.reload(cs)
    crep = check_certificate(back.game, back.init, back.move, back.update, back.memory,
                             back.empty_init)
    return cs, crep, ""


def certify(report: SynthReport, out_dir: Path | None, check: bool = True) -> None:
    """Compute an unrealizable spec's certificate, check it (unless not `check`), save it.

    As for controllers, `check=False` (``synth --no-verify``) skips only the
    independent check: the certificate is computed, used by the explanation
    and saved in `out_dir`, and `report.certified` stays None.
    """
    from incsym.certify import store
    from incsym.verify.counter import format_failure

    gr1 = report.gr1
    t0 = time.perf_counter()
    cs, crep, note = certified(gr1, check)
    if cs is None:
        report.certificate_note = note
        return
    report.certificate = cs
    if crep is None:
        report.timings["certificate"] = time.perf_counter() - t0
    else:
        report.timings["certificate"] = time.perf_counter() - t0 - crep.seconds
        report.timings["certificate_check"] = crep.seconds
        report.certified = crep.ok
        report.certificate_checks = dict(crep.checks)
        report.certificate_check_note = crep.note
        if crep.failure is not None:
            report.certificate_message = format_failure(gr1, crep.failure)
            return
    if out_dir is not None:
        t0 = time.perf_counter()
        report.certificate_saved = store.counter_path(out_dir, gr1)
        store.save(cs, report.certificate_saved)
        report.timings["save"] = time.perf_counter() - t0


CACHE_FORMAT = "incsym-controller-cache/1"


def cache_key(gr1: GR1Spec, engine: str = "native") -> str:
    """The controller cache's key for `gr1`: a content hash of the emitted spec.

    `GR1Spec.digest` covers the variables, every formula (so the spec's trees,
    perception, layout, rules and the variant) and the semantics settings;
    the incsym version and the engine are added, so an upgrade never reuses
    an entry.
    """
    import hashlib

    from incsym import __version__

    text = f"{CACHE_FORMAT}\n{__version__}\n{engine}\n{gr1.digest()}"
    return hashlib.sha256(text.encode()).hexdigest()


def checked_controller(gr1: GR1Spec, what: str, cache: bool = True) -> Controller:
    """Synthesize `gr1`'s controller, refusing unrealizable and vacuous specs.

    `what` names the spec in the error messages. With `cache` (the default),
    a controller that passed these checks before is loaded from incsym's
    cache (`incsym.cache`) instead, and a new one is stored there.
    """
    from incsym.cache import entry, publishing
    from incsym.errors import IncsymError, UnrealizableError, VacuityError

    where = entry("controllers", cache_key(gr1)) if cache else None
    if where is not None and (where / "controller.json").is_file():
        try:
            return Controller.load(where / "controller.json", gr1)
        except IncsymError:  # damaged or foreign: synthesize again
            pass
    res = synthesize(gr1)
    if res.controller is None:
        raise UnrealizableError(f"{what}: unrealizable ({gr1.variant})")
    ctrl = res.controller
    bad = [f for f in reported(res.game, ctrl) if f.severity == "error"]
    if bad:
        raise VacuityError(f"{what} ({gr1.variant}): realizable only vacuously: "
                           f"{bad[0].message}")
    if where is not None:
        try:
            with publishing(where) as tmp:
                ctrl.save(tmp / "controller.json")
        except OSError:  # an unwritable cache is no error: the controller is still used
            pass
    return ctrl
