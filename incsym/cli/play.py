"""`incsym play`: run a controller over a perception trace."""

from __future__ import annotations

from pathlib import Path

import click

from incsym.cli.command import Command
from incsym.cli.common import (
    advise_synth,
    command_line,
    load_any,
)
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    ANY_SPEC,
    BASELINE,
    FORMAT,
    GR1C_INIT,
    NO_CACHE,
    ON_VIOLATION_PLAY,
    QUIET,
    TIMEOUT,
    VERBOSE,
    json_option,
)


@click.command(cls=Command)
@ANY_SPEC
@click.option("--trace", "inputs", required=True, type=click.Path(dir_okay=False),
              metavar="TRACE.yaml", help="The perception trace to play: perceptions, one "
              "step each.")
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--controller", "ctrl_file", type=click.Path(dir_okay=False),
              help="A controller saved by `incsym synth` (else synthesize now).")
@json_option("Print the steps as JSON, and the violation that stopped the play (null if "
             "none).")
@ON_VIOLATION_PLAY
@NO_CACHE
@QUIET
@VERBOSE
@TIMEOUT
@command_errors
def play(spec_file: str, inputs: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
         ctrl_file: str | None, as_json: bool, on_violation: str, no_cache: bool) -> None:
    """Run the controller of SPEC over the perceptions in TRACE.yaml.

    A step maps each object slot to node@cell (YAML specs) or each
    environment variable to its value (gr1c and slugs files, e.g. {x: true});
    an omitted slot is none, an omitted Boolean false, an omitted integer the
    low end of its range.

    \b
    Examples:
      incsym play specs/stop_sign.yaml --trace specs/traces/stop_sign_approach.yaml
      incsym play specs/stop_sign.yaml --baseline --trace specs/traces/stop_sign_baseline.yaml
      incsym play trivial_2var.spc --trace steps.yaml --json
      incsym play specs/stop_sign.yaml --trace flicker.yaml --on-violation hold
    """
    from incsym.assess import controller_of
    from incsym.errors import UnrealizableError
    from incsym.play.trace import format_steps, load_trace, play_json, play_steps
    from incsym.synth.controller import Controller

    gr1 = load_any(spec_file, baseline, fmt, gr1c_init)
    trace = load_trace(Path(inputs), gr1)
    try:
        if ctrl_file:
            with advise_synth(command_line("synth", spec_file, baseline=baseline, fmt=fmt,
                                            gr1c_init=gr1c_init,
                                            out_dir=str(Path(ctrl_file).parent))):
                ctrl = Controller.load(Path(ctrl_file), gr1)
        else:
            ctrl = controller_of(gr1, spec_file, cache=not no_cache)
    except UnrealizableError as exc:
        why = command_line("explain", spec_file, baseline=baseline, fmt=fmt,
                           gr1c_init=gr1c_init)
        raise UnrealizableError(f"{exc}: there is no controller to play; `{why}` says "
                                "why") from None
    steps, failure = play_steps(ctrl, trace, on_violation)
    if as_json:  # the steps played, also those before a violation, and the violation
        from incsym.jsondoc import dumps

        click.echo(dumps("play", play_json(ctrl.gr1, steps, failure, file=spec_file,
                                           variant=gr1.variant, trace=inputs,
                                           controller=ctrl_file)), nl=False)
    elif steps:
        click.echo(format_steps(ctrl.gr1, steps), nl=False)  # its glitch budget, if any
    if failure is not None:
        raise failure.error
