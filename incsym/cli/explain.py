"""`incsym explain`: why a spec is unrealizable (a minimal core and a counter-play)."""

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
    QUIET,
    TIMEOUT,
    VERBOSE,
    json_option,
    out_option,
)
from incsym.errors import IncsymError


@click.command(cls=Command)
@ANY_SPEC
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--against", "against", type=click.Path(dir_okay=False), metavar="SPEC2",
              help="Play the counter-strategy against the controller of SPEC2 (a realizable "
              "spec with the same variables, read with the same --baseline, --from and "
              "--gr1c-init) instead of a weakened spec's.")
@click.option("--controller", "ctrl_file", type=click.Path(dir_okay=False),
              help="With --against: SPEC2's controller saved by `incsym synth` (else "
              "synthesize it now).")
@click.option("--drop", "drop", metavar="RULE",
              help="Play against the controller of the spec without this member of the "
              "minimal core (its label, as sys_safety.stop_at_the_line, or its bare name), "
              "not the first member whose removal leaves a controller.")
@out_option("Where to write the counter-play trace.")
@json_option("Print the explanation as JSON (synth --json has the same `explanation`).")
@QUIET
@VERBOSE
@TIMEOUT
@command_errors
def explain(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
            against: str | None, ctrl_file: str | None, drop: str | None, out_dir: str,
            as_json: bool) -> None:
    """Say why SPEC has no controller, or only a vacuous one.

    For an unrealizable SPEC: the minimal core, the smallest set of named
    guarantees that is still unrealizable (each with its file:line), and a
    counter-play: a play of the environment's certified counter-strategy
    (checked as `incsym verify --counter` does) against the controller of
    the spec without one core member (--drop picks which), or of SPEC2
    (--against; read with the same --baseline, --from and --gr1c-init as
    SPEC), written as an `incsym play` trace. For a SPEC realizable only
    vacuously: which environment assumption its controller defeats, from
    which state, and what to change. Exit 0 realizable, 1 unrealizable or
    vacuous (explained), 2 bad input, 124 at --timeout.

    \b
    Examples:
      incsym explain specs/unrealizable/stop_sign_contradiction.yaml
      incsym explain specs/unrealizable/stop_sign_contradiction.yaml --against specs/stop_sign.yaml
      incsym explain specs/unrealizable/stop_sign_contradiction.yaml --drop never_brake_at_the_line
      incsym explain trivial_un.spc
      incsym explain big.yaml --out why --timeout 120
      incsym explain specs/unrealizable/stop_sign_contradiction.yaml --json
    """
    from incsym.assess import explain_spec
    from incsym.present.explain import explain_json, explain_text

    if ctrl_file and not against:
        raise click.UsageError("--controller goes with --against SPEC2 (the spec it was "
                               "synthesized for)")
    if drop and against:
        raise click.UsageError("--drop picks the controller of the spec without a core member; "
                               "--against SPEC2 names another controller: give one of them")
    gr1 = load_any(spec_file, baseline, fmt, gr1c_init)
    # SPEC2 is read as SPEC is: the same --baseline, --from and --gr1c-init
    rival = load_any(against, baseline, fmt, gr1c_init) if against else None
    with advise_synth(command_line("synth", against or spec_file, baseline=baseline, fmt=fmt,
                                   gr1c_init=gr1c_init,
                                   out_dir=str(Path(ctrl_file).parent) if ctrl_file else None)):
        out = explain_spec(gr1, spec_file, Path(out_dir), rival, against or "", ctrl_file, drop)
    if as_json:
        click.echo(explain_json(out), nl=False)
    else:
        click.echo(explain_text(out), nl=False)
    if out.certified is False:
        head = out.certificate_message.partition("\n")[0]
        raise NegativeAnswer(f"{spec_file}: the counter-strategy fails its independent check: "
                             f"{head}")
    if out.verdict != "realizable":
        why = "unrealizable" if not out.realizable else "realizable only vacuously"
        raise NegativeAnswer(f"{spec_file}: {why} ({gr1.variant})")


class NegativeAnswer(IncsymError):
    """The spec has no controller, or only a vacuous one, or its certificate fails (exit 1)."""

    exit_code = 1
