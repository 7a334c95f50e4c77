"""`incsym synth`: synthesize a controller for each spec, verify it, save it."""

from __future__ import annotations

import functools
import json
import sys
from pathlib import Path
from typing import Any

import click

from incsym.cli.command import Command
from incsym.cli.common import (
    command_line,
    load_any,
    variant_of,
)
from incsym.cli.failures import command_errors, one_line, per_input, worst
from incsym.cli.options import (
    BASELINE,
    FORMAT,
    GR1C_INIT,
    QUIET,
    TIMEOUT,
    VERBOSE,
    json_option,
    out_option,
    resilience_option,
)
from incsym.synth.engines import DEFAULT as DEFAULT_ENGINE
from incsym.synth.engines import ENGINES
from incsym.synth.engines import help_text as engine_help


@click.command(cls=Command)
@click.argument("spec_files", nargs=-1, required=True, metavar="SPEC...",
                type=click.Path(dir_okay=False))
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--engine", type=click.Choice(list(ENGINES)), default=DEFAULT_ENGINE,
              show_default=True, help=engine_help())
@out_option("Directory for the saved controller.")
@json_option("Print the report(s) as JSON.")
@click.option("--mealy", "mealy_file", type=click.Path(dir_okay=False), metavar="FILE.dot",
              help="Also enumerate the controller as an explicit Mealy machine (DOT); only "
              "for small controllers (one spec).")
@click.option("--max-states", type=click.IntRange(1), default=500, show_default=True,
              help="Refuse --mealy beyond this many machine states.")
@click.option("--verify/--no-verify", "do_verify", default=True, show_default=True,
              help="Check the controller (or, for an unrealizable spec, the environment's "
              "counter-strategy) independently after synthesis (incsym verify [--counter]).")
@click.option("--cross-check", is_flag=True,
              help="Also decide realizability with tulip and with gr1py (explicit-state: "
              "small specs only) and fail on any disagreement.")
@resilience_option("Synthesize a controller that keeps every guarantee while up to K steps "
                   "break the environment's safety assumptions (each followed by the "
                   "assumptions again); unrealizable, report the largest K that is "
                   "(default: the spec's synthesis.resilience, else 0; docs/semantics.md, "
                   "section 14).")
@QUIET
@VERBOSE
@TIMEOUT
@command_errors
def synth(spec_files: tuple[str, ...], baseline: bool, fmt: str | None,
          gr1c_init: str | None, engine: str, out_dir: str, as_json: bool,
          mealy_file: str | None, max_states: int, do_verify: bool, cross_check: bool,
          resilience: int | None) -> None:
    """Synthesize a controller for each SPEC and save it.

    SPEC is an incsym YAML spec, a gr1c file (.spc) or a slugs file (.slugsin,
    .structuredslugs), each read with its own tool's semantics. The controller
    is saved in --out as NAME.VARIANT.controller.json and .controller.bdd.json,
    published together. For an unrealizable spec, synth computes the
    environment's counter-strategy, checks it independently and saves it
    beside the controller's place. Every SPEC is processed; the exit code is
    the worst outcome: 0 if every spec is realizable (and verified), 1 if one
    is unrealizable, vacuous, fails verification or the solvers disagree, 2 on
    bad input, 3 on an internal error; 124 at --timeout stops at once.

    \b
    Examples:
      incsym synth specs/stop_sign.yaml
      incsym synth specs/traffic_light.yaml specs/yield_sign.yaml --out ctl
      incsym synth specs/work_zone.yaml --cross-check --timeout 300
      incsym synth arbiter4.spc                       # gr1c's semantics
      incsym synth trivial_partwin.spc --gr1c-init ALL_INIT
      incsym synth water_reservoir.structuredslugs --mealy water.dot
      incsym synth specs/traffic_light.yaml --resilience 2
      incsym synth spec.txt --from gr1c                # another extension
    """
    if mealy_file and len(spec_files) != 1:
        raise click.UsageError("--mealy takes exactly one SPEC.yaml")
    if mealy_file and not mealy_file.endswith(".dot"):
        raise click.UsageError("--mealy writes DOT: give a FILE.dot (render it with "
                               "graphviz, e.g. dot -Tsvg FILE.dot -o FILE.svg)")
    if cross_check and not ENGINES[engine].controllers:
        raise click.UsageError(f"--cross-check compares the other solvers against a "
                               f"controller engine; drop --engine {engine}")
    reports: list[Any] = []
    failures: list[tuple[int, str]] = []  # printed last, one Error line each
    try:
        for spec_file in spec_files:
            before = len(reports)
            per_input(failures, functools.partial(
                _synth_one, spec_file, baseline, fmt, gr1c_init, engine, Path(out_dir),
                as_json, mealy_file, max_states, do_verify, cross_check, resilience,
                len(spec_files) > 1 and any(not isinstance(r, dict) for r in reports), reports,
                failures))
            if len(reports) == before:  # refused before a report: its error, in its place
                code, message = failures[-1]
                reports.append({"file": spec_file, "error": message, "exit_code": code})
    except BaseException:
        for _, message in failures:
            click.echo(f"Error: {one_line(message)}", err=True)
        raise
    if as_json:
        payload = [r if isinstance(r, dict) else r.to_json() for r in reports]
        if len(spec_files) > 1:
            click.echo(json.dumps(payload, indent=2))
        elif not isinstance(reports[0], dict):  # one spec refused: only its Error line
            click.echo(json.dumps(payload[0], indent=2))
    for _, message in failures:
        click.echo(f"Error: {one_line(message)}", err=True)
    if failures:
        sys.exit(worst([code for code, _ in failures]))


def _synth_one(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
               engine: str, out_dir: Path, as_json: bool, mealy_file: str | None,
               max_states: int, do_verify: bool, cross_check: bool, resilience: int | None,
               blank_line: bool,
               reports: list[Any], failures: list[tuple[int, str]]) -> None:
    """Synthesize one spec of `incsym synth`; record its failure instead of printing it."""
    from incsym.errors import IncsymError
    from incsym.synth.run import run_synth

    variant = variant_of(baseline)
    if cross_check:
        bits = load_any(spec_file, baseline, fmt, gr1c_init).bits()
        if bits > 10:
            click.echo(f"Warning: {spec_file}: {bits} state bits; gr1py is explicit-state "
                       "and may take minutes (11 bits took about 260 s here)", err=True)
    rep = run_synth(spec_file, variant, engine, out_dir, do_verify, cross_check, fmt=fmt,
                    gr1c_init=gr1c_init, resilience=resilience)
    reports.append(rep)
    if not as_json:
        if blank_line:
            click.echo("")
        click.echo(_summary(spec_file, rep, command_line(
            "verify", spec_file, "--counter", baseline=baseline, fmt=fmt, gr1c_init=gr1c_init,
            out_dir=str(out_dir))), nl=False)
    if rep.disagreement:
        assert rep.cross_check is not None
        votes = ", ".join(f"{k}={'realizable' if v else 'unrealizable'}"
                          for k, v in rep.cross_check.items())
        failures.append((1, f"{spec_file}: the solvers disagree on realizability: {votes}; "
                            "please report this spec"))
    elif not rep.realizable:
        if ENGINES[rep.engine].controllers:
            from incsym.atomic import atomic_write_text
            from incsym.explain.core import explain, format_explanation, trace_yaml

            checked = rep.certified is True
            rep.explanation = explain(rep.gr1, rep.certificate, checked=checked)
            cp = rep.explanation.counter_play
            if cp is not None:
                path = out_dir / f"{rep.gr1.name}.{rep.gr1.variant}.counterplay.yaml"
                atomic_write_text(path, trace_yaml(rep.gr1, cp, checked))
            if not as_json:
                click.echo(format_explanation(rep.gr1, rep.explanation), nl=False)
                if cp is not None:
                    click.echo(f"wrote {path}")
        if rep.certified is False:
            head, _, table = rep.certificate_message.partition("\n")
            if not as_json and table:
                click.echo(table, nl=not table.endswith("\n"))
            failures.append((1, f"{spec_file}: the environment's counter-strategy fails its "
                                f"independent check: {head}"))
        k = rep.gr1.resilience
        if k:
            failures.append((1, f"{spec_file}: unrealizable ({rep.gr1.variant}) with {k} "
                                f"glitch{'es' if k > 1 else ''}: "
                                f"{_largest(rep.resilience_search)}"))
        else:
            failures.append((1, f"{spec_file}: unrealizable ({rep.gr1.variant}): no controller "
                                "meets the guarantees against every admissible environment"))
    elif rep.vacuous:
        first = next(f for f in rep.findings if f.severity == "error")
        failures.append((1, f"{spec_file}: realizable only vacuously: {first.message}"))
    elif rep.verified is False:
        head, _, table = rep.verify_message.partition("\n")
        if not as_json and table:
            click.echo(f"counterexample  {head}")
            click.echo(table, nl=not table.endswith("\n"))
        failures.append((1, f"{spec_file}: the synthesized controller fails verification: "
                            f"{head}"))
    elif mealy_file:
        from incsym.atomic import atomic_write_text
        from incsym.synth.mealy import MealyTooLarge, enumerate_mealy, mealy_dot

        if rep.controller is None:
            raise IncsymError(f"--mealy needs a controller; the {rep.engine} engine "
                              "decides realizability only")
        try:
            machine = enumerate_mealy(rep.controller, max_states)
        except MealyTooLarge as exc:
            raise IncsymError(str(exc)) from None
        atomic_write_text(Path(mealy_file), mealy_dot(rep.controller, machine))
        if not as_json:
            empty = ("  (no initial state, so no play: the spec is realizable without one)"
                     if not machine.initial else "")
            click.echo(f"mealy       {len(machine.states)} states, "
                       f"{len(machine.edges)} transitions -> {mealy_file}{empty}")


def _summary(spec_file: str, rep: Any, verify_counter: str) -> str:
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
    envs = [g.label(v) for v in g.env_vars]
    syss = [g.label(v) for v in g.sys_vars if not g.variables[v].aux]
    aux = len(g.sys_vars) - len(syss) - (1 if g.resilience else 0)
    if g.resilience:
        semantics += f", at most {g.resilience} glitch{'es' if g.resilience > 1 else ''}"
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
        lines.append(f"resilience  {_largest(rep.resilience_search)}")
    lines += [f"vacuity     {f}" for f in rep.findings]
    if ENGINES[rep.engine].controllers and not rep.findings:
        lines.append("vacuity     no findings")
    lines.append("time        " + "  ".join(f"{k} {v:.3f}s" for k, v in rep.timings.items()))
    if rep.saved:
        lines.append(f"saved       {rep.saved}")
    if rep.certificate_saved:
        lines.append(f"saved       {rep.certificate_saved}")
    return "\n".join(lines) + "\n"


def _largest(search: Any) -> str:
    """What `synth --resilience K` found when K is unrealizable."""
    if search.largest is None:
        return "not even without glitches (K=0)"
    return (f"the largest realizable glitch budget is K={search.largest} "
            f"(`--resilience {search.largest}`)")
