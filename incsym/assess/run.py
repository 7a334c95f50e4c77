"""`assess`: synthesize -> vacuity -> verify or certify -> classify, the one outcome path.

Every command that needs a verdict or a controller comes here: `incsym
synth` (one call per spec), `play`, `compare`, `simulate`, `sweep` and
`batch` (through `controller_of` or `assess`), `analyze` (one call per
candidate), `explain` (`explaining.explain_spec`) and the bench (which
times each stage through `stage`). The verdict is `Outcome.verdict`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from incsym.assess.outcome import Outcome
from incsym.errors import IncsymError
from incsym.synth.controller import Controller, Stage, controller_path, synthesize
from incsym.synth.vacuity import Finding, reported
from incsym.translate.gr1 import GR1Spec, Variant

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


def timed_cpu(wall: dict[str, float], cpu: dict[str, float]) -> Stage:
    """A `Stage` that records each step's wall and CPU seconds."""
    def stage(name: str, step: Callable[[], Any]) -> Any:
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            return step()
        finally:
            wall[name] = time.perf_counter() - t0
            cpu[name] = time.process_time() - c0

    return stage


def assess(source: str | Path | GR1Spec, variant: Variant = "incremental",
           engine: str = "native", out_dir: Path | None = None, verify: bool = True,
           cross_check: bool = False, *, fmt: str | None = None,
           gr1c_init: str | None = None, file: str | None = None, cache: bool = False,
           certify: bool = True, explain: bool = False,
           resilience: int | None = None, glitches: tuple[str, ...] | None = None) -> Outcome:
    """Load (unless given a `GR1Spec`), solve, vacuity-check, verify or certify one spec.

    `fmt` and `gr1c_init` choose how a gr1c or slugs file is read
    (`incsym.interchange.load_gr1`); a YAML spec is translated for `variant`.
    `file` names a given `GR1Spec` in messages. With `out_dir`, the
    controller (realizable, not vacuous, not refuted) or the counter-strategy
    is saved there, and the folder is checked for writing before solving.
    With `cache`, a controller that passed these checks before comes from
    incsym's cache (`incsym.cache`; only verification runs again), and a new
    one is stored there. `certify` computes an unrealizable spec's
    counter-strategy (checked when `verify`), `explain` its minimal core and
    counter-play (saved beside the controller's place as
    ``NAME.VARIANT.counterplay.yaml``). `resilience` K solves the K-resilient
    game instead (None: the spec's own ``synthesis.resilience``); unrealizable,
    `Outcome.resilience_search` holds the largest K that is
    (`incsym.synth.resilience.search`; docs/semantics.md, section 14);
    `glitches` the kinds of assumptions its glitches may break (None: the
    spec's own, else every kind).
    """
    timings: dict[str, float] = {}
    cpu: dict[str, float] = {}
    stage = timed_cpu(timings, cpu)
    gr1 = _load(source, variant, fmt, gr1c_init, stage)
    if resilience is not None:
        from incsym.translate.resilience import check_resilience, resilient

        gr1 = resilient(gr1, check_resilience(gr1, resilience), glitches)
    if file is None:
        file = str(source) if not isinstance(source, GR1Spec) else gr1.file or gr1.name
    out = Outcome(file, gr1, engine, False, timings, cpu)
    from incsym.synth.engines import engine as get_engine

    eng = get_engine(engine)
    if not eng.controllers or cross_check:
        from incsym.synth.tulip_engine import refusal

        why = refusal(gr1)
        if why:
            raise IncsymError(f"{out.file}: {why}")
    if out_dir is not None:
        from incsym.atomic import check_writable

        check_writable(out_dir)  # before solving, not after
    if not eng.controllers:
        out.realizable = stage(engine, lambda: eng.realizable(gr1))
        return out
    if cache and _from_cache(out, engine, stage):
        return _verified(out, stage, False, out_dir)  # verified as it left the cache
    res = synthesize(gr1, engine, stage)
    ctrl = res.controller
    out.realizable, out.controller = res.solution.realizable, ctrl
    out.strategy_nodes = ctrl.size() if ctrl else None
    out.findings = stage("vacuity", lambda: _findings(res.game, ctrl))
    if ctrl is None or out.vacuous:
        _fairness(out)
    if cross_check:
        stage("cross_check", lambda: _cross_check(out, res.solution.realizable))
    if ctrl is None:
        if gr1.resilience:
            from incsym.synth.resilience import search

            out.resilience_search = stage("resilience_search",
                                          lambda: search(gr1, gr1.resilience - 1))
        if certify:
            add_certificate(out, out_dir, verify)
        if explain:
            _explain(out, out_dir)
        return out
    _verified(out, stage, verify and not out.vacuous, out_dir)
    if cache and out.verdict == "realizable":
        _store(out, engine)
    return out


def controller_of(gr1: GR1Spec, what: str, cache: bool = True) -> Controller:
    """The controller of `gr1`, refusing an unrealizable or vacuous spec (named `what`).

    With `cache` (the default), a controller that passed these checks before
    is loaded from incsym's cache instead, and a new one is stored there.
    """
    return assess(gr1, file=what, verify=False, certify=False, cache=cache).require_controller()


def _load(source: str | Path | GR1Spec, variant: Variant, fmt: str | None,
          gr1c_init: str | None, stage: Stage) -> GR1Spec:
    if isinstance(source, GR1Spec):
        return source
    from incsym.interchange import detect_format, load_gr1

    if detect_format(source, fmt) == "yaml" and gr1c_init is None:
        from incsym.model import load_spec
        from incsym.translate.gr1 import translate

        spec = stage("load", lambda: load_spec(source))
        return stage("translate", lambda: translate(spec, variant))  # type: ignore[no-any-return]
    return stage("load", lambda: load_gr1(source, variant, fmt, gr1c_init))  # type: ignore[no-any-return]


def _findings(game: Any, ctrl: Controller | None) -> list[Finding]:
    """The vacuity findings of the game and of its controller (`vacuity.reported`)."""
    findings = reported(game, ctrl)
    if ctrl is not None and ctrl.init == game.aut.false:
        findings.append(Finding("warning", "no_initial_state",
                                "no initial state satisfies both initial conditions; the spec "
                                "is realizable only vacuously (gr1c's check_realizable then "
                                "compares two empty sets)" if game.gr1.init_rule == "gr1c" else
                                "no initial state satisfies both initial conditions; the spec "
                                "is realizable only vacuously"))
    return findings


def _fairness(out: Outcome) -> None:
    """Add the `missing_fairness` finding (docs/semantics.md, section 8) when a dynamic
    level without `eventually` is why `out` fails; timed only when it is found."""
    spec = out.gr1.spec
    if spec is None or not any(t.dynamic is not None and not t.dynamic.eventually
                               for t in spec.trees):
        return
    from incsym.synth.fairness import missing_fairness

    t0 = time.perf_counter()
    hint = missing_fairness(out.gr1)
    if hint is not None:
        out.findings.append(hint)
        out.timings["fairness"] = time.perf_counter() - t0


def _verified(out: Outcome, stage: Stage, verify: bool, out_dir: Path | None) -> Outcome:
    """Verify `out.controller` (with `verify`) and save it in `out_dir` unless refuted."""
    ctrl = out.controller
    assert ctrl is not None
    if verify:
        from incsym.verify.check import format_counterexample
        from incsym.verify.check import verify as verify_controller

        vrep = stage("verify", lambda: verify_controller(ctrl))
        out.verify_report, out.verified = vrep, vrep.ok
        if vrep.counterexample is not None:
            out.verify_message = (vrep.counterexample.message + "\n" +
                                  format_counterexample(ctrl, vrep.counterexample))
    if out_dir is not None and not out.vacuous and out.verified is not False:
        out.saved = controller_path(out_dir, out.gr1)
        stage("save", lambda: ctrl.save(out.saved))  # type: ignore[arg-type]
    return out


def _from_cache(out: Outcome, engine: str, stage: Stage) -> bool:
    """Load the cached controller of `out.gr1` into `out`, verified; False when there is
    none.

    An entry that cannot be loaded (damaged, foreign, not a folder) is removed, so
    the controller synthesized next replaces it (it used to stay, and every later
    run synthesized again). One that loads but fails the independent verification
    (forged, or damaged consistently with its hashes) is refused with a
    `ControllerFileError` naming the entry and ``--no-cache`` (it used to reach
    the simulator as "internal error: the controller violated ...").
    """
    import os
    import shlex

    from incsym.cache import discard, entry
    from incsym.errors import ControllerFileError
    from incsym.verify.check import verify as verify_controller

    where = entry("controllers", cache_key(out.gr1, engine))
    if where is None or not os.path.lexists(where):
        return False
    try:
        ctrl = Controller.load(where / "controller.json", out.gr1)
    except IncsymError:  # damaged or foreign: replaced by the next synthesis
        discard(where)
        return False
    vrep = stage("verify", lambda: verify_controller(ctrl))
    if not vrep.ok:
        why = vrep.counterexample.message if vrep.counterexample is not None else "unknown"
        raise ControllerFileError(
            f"the controller cache entry {where} fails verification ({why}): it was forged "
            f"or damaged; delete it (rm -r {shlex.quote(str(where))}) or run with --no-cache")
    out.realizable, out.controller, out.cached = True, ctrl, True
    out.verify_report, out.verified = vrep, True
    out.strategy_nodes = ctrl.size()
    return True


def _store(out: Outcome, engine: str) -> None:
    from incsym.cache import entry, publishing

    where = entry("controllers", cache_key(out.gr1, engine))
    if where is None or out.controller is None:
        return
    try:
        with publishing(where) as tmp:
            out.controller.save(tmp / "controller.json")
    except (OSError, IncsymError):  # an unwritable cache is no error: the controller is
        pass                        # still used


def _cross_check(out: Outcome, realizable: bool) -> None:
    """Decide realizability with the other controller engines, tulip and (if it can) gr1py."""
    from incsym.synth import tulip_engine
    from incsym.synth.engines import ENGINES

    gr1 = out.gr1
    out.cross_check = {out.engine: realizable}
    for other, eng_other in ENGINES.items():  # the other controller engines
        if other != out.engine and eng_other.controllers:
            out.cross_check[other] = eng_other.realizable(gr1)
    out.cross_check["tulip"] = tulip_engine.is_realizable(gr1, "omega")[0]
    st = gr1.settings
    if not st.moore and not st.plus_one and st.qinit == "\\A \\E":
        out.cross_check["gr1py"] = tulip_engine.is_realizable(gr1, "gr1py")[0]
    else:
        out.cross_check_note = ("gr1py skipped: it supports only moore=False, "
                                "plus_one=False, qinit='\\A \\E'")


def add_certificate(out: Outcome, out_dir: Path | None, check: bool = True) -> None:
    """Compute an unrealizable spec's certificate, check it (unless not `check`), save it.

    As for controllers, `check=False` (``synth --no-verify``) skips only the
    independent check: the certificate is computed, used by the explanation
    and saved in `out_dir`, and `out.certified` stays None.
    """
    from incsym.certify import store
    from incsym.certify.checked import certified
    from incsym.verify.counter import format_failure

    gr1 = out.gr1
    t0 = time.perf_counter()
    cs, crep, note = certified(gr1, check)
    if cs is None:
        out.certificate_note = note
        return
    out.certificate = cs
    if crep is None:
        out.timings["certificate"] = time.perf_counter() - t0
    else:
        out.timings["certificate"] = time.perf_counter() - t0 - crep.seconds
        out.timings["certificate_check"] = crep.seconds
        out.certificate_report, out.certified = crep, crep.ok
        out.certificate_checks = dict(crep.checks)
        out.certificate_check_note = crep.note
        if crep.failure is not None:
            out.certificate_message = format_failure(gr1, crep.failure)
            return
    if out_dir is not None:
        t0 = time.perf_counter()
        out.certificate_saved = store.counter_path(out_dir, gr1)
        store.save(cs, out.certificate_saved)
        out.timings["save"] = time.perf_counter() - t0


def _explain(out: Outcome, out_dir: Path | None) -> None:
    """The minimal core and counter-play of an unrealizable spec; the play saved in `out_dir`."""
    from incsym.explain.core import explain, trace_yaml

    checked = out.certified is True
    out.explanation = explain(out.gr1, out.certificate, checked=checked)
    cp = out.explanation.counter_play
    if cp is not None and out_dir is not None:
        from incsym.atomic import atomic_write_text

        path = out_dir / f"{out.gr1.name}.{out.gr1.variant}.counterplay.yaml"
        atomic_write_text(path, trace_yaml(out.gr1, cp, checked))
        out.counterplay_saved = path
