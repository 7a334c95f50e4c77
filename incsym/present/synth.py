"""`incsym synth`: the report of one spec, and its JSON."""

from __future__ import annotations

from typing import Any

from incsym.assess.outcome import Outcome
from incsym.present.explain import explanation_json, finding_json
from incsym.synth.engines import ENGINES


def outcome_json(out: Outcome) -> dict[str, Any]:
    """One spec's entry in `incsym synth --json` (``results``)."""
    g = out.gr1
    return {
        "spec": g.name,
        "file": out.file,
        "variant": g.variant,
        "engine": out.engine,
        "verdict": out.verdict,
        "realizable": out.realizable,
        "vacuous": out.vacuous,
        "variables": {"env": g.env_vars, "sys": g.sys_vars},
        "bits": g.bits(),
        "formulas": len(g.formulas),
        "strategy_nodes": out.strategy_nodes,
        "settings": {"moore": g.settings.moore, "plus_one": g.settings.plus_one,
                     "qinit": g.settings.qinit},
        "findings": [finding_json(f) for f in out.findings],
        "controller": str(out.saved) if out.saved else None,
        "verified": out.verified,
        "certified": out.certified,
        "counterstrategy": str(out.certificate_saved) if out.certificate_saved else None,
        "counterplay": str(out.counterplay_saved) if out.counterplay_saved else None,
        "cross_check": out.cross_check,
        "resilience": g.resilience,
        "glitches": list(g.glitches) or None,
        "largest_resilience": None if out.resilience_search is None else
        out.resilience_search.to_json(),
        "explanation": None if out.explanation is None else explanation_json(
            out.explanation),
        "seconds": {k: round(v, 6) for k, v in out.timings.items()},
    }


def summary_text(spec_file: str, rep: Outcome, verify_counter: str) -> str:
    """The report `incsym synth` prints for one spec (`verify_counter`: the command that
    checks a saved counter-strategy, named when --no-verify skipped the check)."""
    g = rep.gr1
    s = g.settings
    semantics = f"moore={s.moore} plus_one={s.plus_one} qinit={s.qinit}"
    if g.init_rule == "gr1c":
        semantics = f"gr1c, ALL_ENV_EXIST_SYS_INIT ({semantics})"
    elif g.init_rule == "gr1c_all_init":
        semantics = (f"gr1c, ALL_INIT (every state of ENVINIT & SYSINIT winning; "
                     f"moore={s.moore} plus_one={s.plus_one})")
    elif g.source_format != "yaml":
        semantics = f"slugs ({semantics})"
    if g.resilience:
        semantics += f", at most {g.resilience} glitch{'es' if g.resilience > 1 else ''}"
        if g.glitches:
            semantics += f" of {', '.join(g.glitches)}"
    envs = [g.label(v) for v in g.env_vars]
    syss = [g.label(v) for v in g.sys_vars if not g.variables[v].aux]
    aux = len(g.sys_vars) - len(syss) - (1 if g.resilience else 0)
    lines = [
        f"spec        {g.name} ({g.variant})  {spec_file}",
        f"variables   env {len(envs)}: {', '.join(envs)}",
        f"            sys {len(syss)}: {', '.join(syss)}"
        + (f"  (+{aux} monitor{'s' if aux > 1 else ''} of liveness over next values)"
           if aux else "") + ("  (+ the glitch counter)" if g.resilience else ""),
        f"bits        {g.bits()}   formulas {len(g.formulas)}",
        f"semantics   {semantics}",
        f"engine      {rep.engine}",
        f"realizable  {'yes' if rep.realizable else 'no'}",
    ]
    if rep.strategy_nodes is not None:
        lines.append(f"strategy    {rep.strategy_nodes} BDD nodes")
    if rep.cross_check is not None:
        votes = "  ".join(f"{k} {'yes' if v else 'no'}" for k, v in rep.cross_check.items())
        lines.append(f"cross-check {votes}" + ("  DISAGREE" if rep.disagreement else
                                               "  (agree)")
                     + (f"  ({rep.cross_check_note})" if rep.cross_check_note else ""))
    if rep.verified is not None:
        lines.append(f"verified    {'yes' if rep.verified else 'NO'} (independent check of "
                     "init, safety, dead ends, liveness)")
    if rep.certified is not None:
        ran = ", ".join(c.replace("_", " ").replace("env moves", "moves")
                        for c in rep.certificate_checks)
        note = f"; {rep.certificate_check_note}" if rep.certificate_check_note else ""
        lines.append(f"certified   {'yes' if rep.certified else 'NO'} (independent check of the "
                     f"environment's counter-strategy: {ran}{note})")
    elif rep.certificate is not None:
        lines.append(f"certified   not checked (--no-verify; `{verify_counter}` checks the "
                     "saved counter-strategy)")
    elif rep.certificate_note:
        lines.append(f"certified   no certificate: {rep.certificate_note}")
    if rep.resilience_search is not None:
        lines.append(f"resilience  {largest_resilience(rep.resilience_search)}")
    lines += [f"vacuity     {f}" for f in rep.findings]
    if rep.blocking is not None and rep.blocking.hint:
        lines.append(f"hint        {rep.blocking.hint}")
    if ENGINES[rep.engine].controllers and not rep.findings:
        lines.append("vacuity     no findings")
    lines.append("time        " + "  ".join(f"{k} {v:.3f}s" for k, v in rep.timings.items()))
    if rep.saved:
        lines.append(f"saved       {rep.saved}")
    if rep.certificate_saved:
        lines.append(f"saved       {rep.certificate_saved}")
    return "\n".join(lines) + "\n"


def problems(out: Outcome) -> list[tuple[int, str]]:
    """The negative answers of `out` as (exit code, message), in the order synth prints them."""
    f, v = out.file, out.gr1.variant
    verdict = out.verdict
    if verdict == "disagree":
        assert out.cross_check is not None
        votes = ", ".join(f"{k}={'realizable' if r else 'unrealizable'}"
                          for k, r in out.cross_check.items())
        return [(1, f"{f}: the solvers disagree on realizability: {votes}; please report "
                    "this spec")]
    if verdict in ("unrealizable", "uncertified"):
        head = out.certificate_message.partition("\n")[0]
        k = out.gr1.resilience
        why = (f" with {k} glitch{'es' if k > 1 else ''}: "
               f"{largest_resilience(out.resilience_search)}" if k else
               ": no controller meets the guarantees against every admissible environment")
        return ([(1, f"{f}: the environment's counter-strategy fails its independent check: "
                     f"{head}")] if verdict == "uncertified" else []) + [
            (1, f"{f}: unrealizable ({v}){why}")]
    if verdict == "vacuous":
        assert out.blocking is not None
        return [(1, f"{f}: realizable only vacuously: {out.blocking.message}")]
    if verdict == "unverified":
        head = out.verify_message.partition("\n")[0]
        return [(1, f"{f}: the synthesized controller fails verification: {head}")]
    return []


def largest_resilience(search: Any) -> str:
    """What `synth --resilience K` found when K is unrealizable (`synth.resilience.Search`)."""
    if search is None:
        return "the largest realizable glitch budget was not searched"
    if search.largest is None:
        return "not even without glitches (K=0)"
    return (f"the largest realizable glitch budget is K={search.largest} "
            f"(`--resilience {search.largest}`)")
