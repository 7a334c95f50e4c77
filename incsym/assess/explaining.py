"""`explain_spec`: the `incsym explain` job, on the outcome path.

An unrealizable spec gets its certified counter-strategy, a minimal core and
a counter-play (`incsym.explain.core`); a realizable but vacuous one the
assumptions its controller defeats (`incsym.explain.vacuity`).
"""

from __future__ import annotations

from pathlib import Path

from incsym.assess.outcome import Outcome
from incsym.assess.run import add_certificate, assess, controller_of
from incsym.errors import IncsymError
from incsym.synth.controller import Controller
from incsym.translate.gr1 import GR1Spec


def opponent(gr1: GR1Spec, other: GR1Spec, name: str,
             controller_file: str | None = None) -> Controller:
    """The controller of `other` (spec file `name`) to play `gr1`'s certificate against.

    Its saved controller (`controller_file`) or one synthesized now, refusing an
    unrealizable or vacuous `other`; `other` must have the variables and ranges of
    `gr1`, as the play hands one spec's states to the other's controller.
    """
    mine = {v: (i.owner, i.kind, i.lo, i.hi) for v, i in gr1.variables.items()}
    theirs = {v: (i.owner, i.kind, i.lo, i.hi) for v, i in other.variables.items()}
    if mine != theirs:
        raise IncsymError(f"{name}: its variables differ from those of {gr1.file or gr1.name}; "
                          "--against needs a spec over the same variables and ranges")
    if controller_file:
        return Controller.load(Path(controller_file), other)
    return controller_of(other, name)


def explain_spec(gr1: GR1Spec, file: str, out_dir: Path, against: GR1Spec | None = None,
                 against_file: str = "", controller_file: str | None = None,
                 drop: str | None = None) -> Outcome:
    """Why `gr1` (spec file `file`) has no controller, or only a vacuous one.

    Unrealizable: the counter-strategy, checked (`Outcome.certified`; on a
    failed check nothing is explained), then `Outcome.explanation`: the
    minimal core and a counter-play against the controller of `against`
    (`opponent`, from `controller_file` or synthesized) or of the spec without
    the core member `drop` (or the first that has one), saved in `out_dir` as
    ``NAME.VARIANT.counterplay.yaml`` (`Outcome.counterplay_saved`).
    Realizable: the findings, and for a vacuity error `Outcome.vacuity`.
    """
    from incsym.atomic import atomic_write_text, check_writable
    from incsym.explain.core import explain, trace_yaml

    check_writable(out_dir)
    out = assess(gr1, file=file, verify=False, certify=False)
    if out.realizable:
        first = out.blocking
        if first is not None and out.controller is not None:
            from incsym.explain.vacuity import explain_vacuity

            out.vacuity = explain_vacuity(out.controller.game, out.controller, first)
        return out
    rival = opponent(gr1, against, against_file, controller_file) if against else None
    add_certificate(out, None, check=True)
    if out.certified is False:
        return out
    out.explanation = explain(gr1, out.certificate, rival, against_file, drop=drop)
    cp = out.explanation.counter_play
    if cp is not None:
        path = out_dir / f"{gr1.name}.{gr1.variant}.counterplay.yaml"
        atomic_write_text(path, trace_yaml(gr1, cp))
        out.counterplay_saved = path
    return out
