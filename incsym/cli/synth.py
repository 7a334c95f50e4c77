"""`incsym synth`: synthesize a controller for each spec, verify it, save it."""

from __future__ import annotations

import functools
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
    GLITCHES,
    GR1C_INIT,
    QUIET,
    SPECS,
    TIMEOUT,
    VERBOSE,
    OutputPath,
    json_option,
    out_option,
    resilience_option,
)
from incsym.synth.engines import DEFAULT as DEFAULT_ENGINE
from incsym.synth.engines import ENGINES
from incsym.synth.engines import help_text as engine_help


@click.command(cls=Command)
@SPECS
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--engine", type=click.Choice(list(ENGINES)), default=DEFAULT_ENGINE,
              show_default=True, help=engine_help())
@out_option("Directory for the saved controller.")
@json_option("Print the report(s) as JSON.")
@click.option("--mealy", "mealy_file", type=OutputPath(dir_okay=False), metavar="FILE.dot",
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
@GLITCHES
@QUIET
@VERBOSE
@TIMEOUT
@command_errors
def synth(spec_files: tuple[str, ...], baseline: bool, fmt: str | None,
          gr1c_init: str | None, engine: str, out_dir: str, as_json: bool,
          mealy_file: str | None, max_states: int, do_verify: bool, cross_check: bool,
          resilience: int | None, glitches: tuple[str, ...] | None) -> None:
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
      incsym synth specs/stop_sign.yaml --resilience 1 --glitches persistence
      incsym synth spec.txt --from gr1c                # another extension
    """
    if mealy_file and len(spec_files) != 1:
        raise click.UsageError("--mealy takes exactly one SPEC.yaml")
    if mealy_file and not mealy_file.endswith(".dot"):
        raise click.UsageError("--mealy writes DOT: give a FILE.dot (render it with "
                               "graphviz, e.g. dot -Tsvg FILE.dot -o FILE.svg)")
    if glitches is not None and resilience is None:
        raise click.UsageError("--glitches chooses what the glitches of --resilience K break; "
                               "give --resilience K too")
    if cross_check and not ENGINES[engine].controllers:
        raise click.UsageError(f"--cross-check compares the other solvers against a "
                               f"controller engine; drop --engine {engine}")
    from incsym.jsondoc import dumps

    results: list[dict[str, Any]] = []  # --json: one entry per SPEC, in order
    failures: list[tuple[int, str]] = []  # printed last, one Error line each
    printed = False
    try:
        for spec_file in spec_files:
            before = len(results)
            shown = per_input(failures, functools.partial(
                _synth_one, spec_file, baseline, fmt, gr1c_init, engine, Path(out_dir),
                as_json, mealy_file, max_states, do_verify, cross_check, resilience, glitches,
                printed,
                results, failures))
            printed = printed or bool(shown)
            if len(results) == before:  # refused before a report: its error, in its place
                code, message = failures[-1]
                results.append({"file": spec_file, "error": message, "exit_code": code})
    except BaseException:
        for _, message in failures:
            click.echo(f"Error: {one_line(message)}", err=True)
        raise
    if as_json:
        click.echo(dumps("synth", {"results": results}), nl=False)
    for _, message in failures:
        click.echo(f"Error: {one_line(message)}", err=True)
    if failures:
        sys.exit(worst([code for code, _ in failures]))


def _synth_one(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
               engine: str, out_dir: Path, as_json: bool, mealy_file: str | None,
               max_states: int, do_verify: bool, cross_check: bool, resilience: int | None,
               glitches: tuple[str, ...] | None, blank_line: bool, results: list[dict[str, Any]],
               failures: list[tuple[int, str]]) -> bool:
    """Synthesize one spec of `incsym synth`; record its failure instead of printing it.

    Returns whether a report was printed.
    """
    from incsym.assess import assess
    from incsym.present.synth import outcome_json, problems

    if cross_check:
        bits = load_any(spec_file, baseline, fmt, gr1c_init).bits()
        if bits > 10:
            click.echo(f"Warning: {spec_file}: {bits} state bits; gr1py is explicit-state "
                       "and may take minutes (11 bits took about 260 s here)", err=True)
    out = assess(spec_file, variant_of(baseline), engine, out_dir, do_verify, cross_check,
                 fmt=fmt, gr1c_init=gr1c_init, explain=True, resilience=resilience,
                 glitches=glitches)
    results.append(outcome_json(out))
    failures += problems(out)
    if not as_json:
        _print_report(spec_file, out, baseline, fmt, gr1c_init, out_dir, blank_line)
    if mealy_file and out.verdict == "realizable":
        from incsym.synth.mealy import write_mealy

        machine = write_mealy(out.controller, out.engine, Path(mealy_file), max_states)
        if not as_json:
            empty = ("  (no initial state, so no play: the spec is realizable without one)"
                     if not machine.initial else "")
            click.echo(f"mealy       {len(machine.states)} states, "
                       f"{len(machine.edges)} transitions -> {mealy_file}{empty}")
    return not as_json


def _print_report(spec_file: str, out: Any, baseline: bool, fmt: str | None,
                  gr1c_init: str | None, out_dir: Path, blank_line: bool) -> None:
    """One spec's report: the summary, the explanation, the counterexample table."""
    from incsym.present.explain import format_explanation
    from incsym.present.synth import summary_text

    if blank_line:
        click.echo("")
    click.echo(summary_text(spec_file, out, command_line(
        "verify", spec_file, "--counter", baseline=baseline, fmt=fmt, gr1c_init=gr1c_init,
        out_dir=str(out_dir))), nl=False)
    if out.explanation is not None:
        click.echo(format_explanation(out.gr1, out.explanation), nl=False)
        if out.counterplay_saved is not None:
            click.echo(f"wrote {out.counterplay_saved}")
    table = (out.certificate_message if out.verdict == "uncertified" else
             out.verify_message if out.verdict == "unverified" else "").partition("\n")
    if table[2]:
        if out.verdict == "unverified":
            click.echo(f"counterexample  {table[0]}")
        click.echo(table[2], nl=not table[2].endswith("\n"))
