"""`incsym explain` and the explanation in `incsym synth`: text and JSON."""

from __future__ import annotations

from typing import Any

from incsym.columns import columns
from incsym.explain.core import Explanation, guarantees, strategy_words
from incsym.synth.controller import step_header, step_row
from incsym.translate.gr1 import GR1Spec


def format_explanation(gr1: GR1Spec, ex: Explanation) -> str:
    """The explanation as the CLI prints it."""
    lines = [f"minimal unrealizable core ({len(ex.core)} of {len(guarantees(gr1))} guarantees, "
             f"{ex.checks} realizability checks); removing any one makes the core "
             "realizable:"]
    lines += [f"  {g}" for g in ex.core]
    kept = ("trees, perception, layout and env rules" if gr1.slots else
            "the environment's init, transitions and goals")
    lines.append(f"  (with every environment assumption kept: {kept}; dropping an assumption only "
                 "makes a spec harder)")
    cp = ex.counter_play
    if cp is None:
        lines.append(f"counter-play: {ex.note}")
        return "\n".join(lines) + "\n"
    lines.append(f"counter-play: {strategy_words(ex.checked)}, answering {cp.opponent}:")
    glitches = _glitch_steps(gr1, cp.steps)
    rows = [step_header(gr1), *(step_row(gr1, f"{i}{'!' if i in glitches else ''}", st)
                                for i, st in enumerate(cp.steps))]
    if not cp.answered and any(v not in cp.steps[-1] for v in gr1.sys_vars):
        rows[-1][-1] = "(no answer)"  # the last perception got none
    lines += columns(rows, indent="  ")
    if cp.loop_start is None:
        lines += [f"  broken at step {len(cp.steps) - 1}: {v}" for v in cp.violated]
    else:
        lines.append(f"  steps {cp.loop_start} .. {len(cp.steps) - 1} repeat for ever: every "
                     "environment liveness assumption holds, yet never again:")
        lines += [f"    {v}" for v in cp.violated]
    if glitches:
        lines.append(f"  (! marks a glitch: a perception that breaks the environment's safety "
                     f"assumptions; {len(glitches)} of the {gr1.resilience} allowed)")
    return "\n".join(lines) + "\n"


def _glitch_steps(gr1: GR1Spec, steps: list[Any]) -> set[int]:
    """The steps of a K-resilient game's play whose glitch counter went up."""
    if not gr1.resilience:
        return set()
    from incsym.translate.resilience import GLITCH

    return {i for i in range(1, len(steps))
            if steps[i].get(GLITCH, 0) > steps[i - 1].get(GLITCH, 0)}


def explanation_json(ex: Explanation) -> dict[str, Any]:
    """The explanation as JSON (`incsym explain --json`, and synth's `explanation`)."""
    cp = ex.counter_play
    return {
        "core": [{"label": g.label, "file": g.loc.file if g.loc else None,
                  "line": g.loc.line if g.loc else None, "text": g.text} for g in ex.core],
        "counter_play": None if cp is None else {
            "weakened_by": None if cp.weakened_by is None else cp.weakened_by.label,
            "against": cp.against or None,
            "loop_start": cp.loop_start,
            "violated": cp.violated,
            "steps": len(cp.steps)},
        "note": ex.note}


def finding_json(f: Any) -> dict[str, Any]:
    """A vacuity finding as JSON (with the hint of an error)."""
    return {"severity": f.severity, "kind": f.kind, "message": f.message,
            "origins": list(f.origins), "hint": f.hint or None}


def vacuity_text(file: str, variant: str, vx: Any) -> str:
    """A vacuous "realizable" explained (`incsym explain` on a vacuous spec)."""
    f = vx.finding
    lines = [f"{file} is realizable ({variant}) only vacuously: {f.message}"]
    if f.kind == "env_liveness_blocked":
        lines.append(f"blocked: the controller can keep {len(vx.blocked)} environment liveness "
                     f"assumption{'s' if len(vx.blocked) != 1 else ''} from ever holding again:")
        for b in vx.blocked:
            lines.append(f"  {b.origin}")
            lines.append(f"    from reachable state {b.state}")
    else:
        lines.append(f"involved: the {vx.blocked[0].part if vx.blocked else 'environment'} "
                     "conjuncts")
        lines += [f"  {b.origin}" for b in vx.blocked]
    lines.append(f"hint: {vx.hint}")
    return "\n".join(lines) + "\n"


def vacuity_json(vx: Any) -> dict[str, Any]:
    """A vacuity explanation as JSON (`incsym explain --json`, key ``vacuity``)."""
    return {"kind": vx.finding.kind, "message": vx.finding.message,
            "blocked": [{"part": b.part, "origin": b.origin, "state": b.state or None}
                        for b in vx.blocked],
            "hint": vx.hint}


def explain_text(out: Any) -> str:
    """What `incsym explain` prints for an `Outcome` of `assess.explain_spec`."""
    gr1, file = out.gr1, out.file
    lines: list[str] = []
    if out.realizable:
        if out.vacuity is not None:
            text = vacuity_text(file, gr1.variant, out.vacuity)
            others = [f for f in out.findings if f is not out.vacuity.finding]
        else:
            text = f"{file} is realizable ({gr1.variant}); nothing to explain\n"
            others = out.findings
        return text + "".join(f"vacuity     {f}\n" for f in others)
    if out.certified is False:
        table = str(out.certificate_message).partition("\n")[2]
        return table if not table or table.endswith("\n") else table + "\n"
    text = format_explanation(gr1, out.explanation)
    crep = out.certificate_report
    if crep is not None:
        lines.append(f"certified: the counter-strategy passed its independent check "
                     f"({crep.reachable_states} closed-loop states, {crep.seconds:.3f}s)")
    if out.counterplay_saved is not None:
        lines.append(f"wrote {out.counterplay_saved}")
    return text + "".join(f"{line}\n" for line in lines)


def explain_json(out: Any) -> str:
    """The `incsym explain --json` document (docs/json.md)."""
    from incsym.jsondoc import dumps

    return dumps("explain", {
        "file": out.file, "variant": out.gr1.variant, "verdict": out.verdict,
        "realizable": out.realizable,
        "findings": [finding_json(f) for f in out.findings],
        "vacuity": None if out.vacuity is None else vacuity_json(out.vacuity),
        "explanation": None if out.explanation is None else explanation_json(out.explanation),
        "certified": out.certified,
        "counterplay_file": str(out.counterplay_saved) if out.counterplay_saved else None})
