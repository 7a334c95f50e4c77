"""`incsym explain`: why a spec is unrealizable (a minimal core and a counter-play)."""

from __future__ import annotations

import json
import sys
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
@out_option("Where to write the counter-play trace.")
@json_option("Print the core and the counter-play as JSON (as synth --json does under "
             "`explanation`).")
@QUIET
@VERBOSE
@TIMEOUT
@command_errors
def explain(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
            against: str | None, ctrl_file: str | None, out_dir: str, as_json: bool) -> None:
    """Say why SPEC is unrealizable: a minimal core and a counter-play.

    The core is the smallest set of named guarantees that is still
    unrealizable (each with its file:line); the counter-play is a play of the
    environment's certified counter-strategy (checked as `incsym verify
    --counter` does) against the controller of the spec without one core
    member, or of SPEC2 (--against; read with the same --baseline, --from
    and --gr1c-init as SPEC), written as an `incsym play` trace. For a
    realizable spec, the vacuity findings. Exit 1 unrealizable (explained),
    0 realizable, 2 bad input, 124 at --timeout.

    \b
    Examples:
      incsym explain specs/unrealizable/stop_sign_contradiction.yaml
      incsym explain specs/unrealizable/stop_sign_contradiction.yaml --against specs/stop_sign.yaml
      incsym explain trivial_un.spc
      incsym explain big.yaml --out why --timeout 120
      incsym explain specs/unrealizable/stop_sign_contradiction.yaml --json
    """
    from incsym.atomic import atomic_write_text, check_writable
    from incsym.explain.core import explain as explain_spec
    from incsym.explain.core import explanation_json, format_explanation, opponent, trace_yaml
    from incsym.synth.controller import synthesize
    from incsym.synth.run import certified
    from incsym.synth.vacuity import reported
    from incsym.verify.counter import format_failure

    if ctrl_file and not against:
        raise click.UsageError("--controller goes with --against SPEC2 (the spec it was "
                               "synthesized for)")
    gr1 = load_any(spec_file, baseline, fmt, gr1c_init)
    check_writable(Path(out_dir))
    res = synthesize(gr1)
    if res.controller is not None:
        findings = reported(res.game, res.controller)
        if as_json:
            click.echo(json.dumps({"file": spec_file, "variant": gr1.variant, "realizable": True,
                                   "findings": [{"severity": f.severity, "kind": f.kind,
                                                 "message": f.message} for f in findings]},
                                  indent=2))
        else:
            click.echo(f"{spec_file} is realizable ({gr1.variant}); nothing to explain")
            for f in findings:
                click.echo(f"vacuity     {f}")
        if any(f.severity == "error" for f in findings):
            sys.exit(1)
        return
    rival = None
    if against:  # SPEC2 is read as SPEC is: the same --baseline, --from and --gr1c-init
        with advise_synth(command_line("synth", against, baseline=baseline, fmt=fmt,
                                        gr1c_init=gr1c_init,
                                        out_dir=str(Path(ctrl_file).parent) if ctrl_file
                                        else None)):
            rival = opponent(gr1, load_any(against, baseline, fmt, gr1c_init), against, ctrl_file)
    cs, crep, note = certified(gr1)
    if crep is not None and crep.failure is not None:
        click.echo(f"Error: {spec_file}: the counter-strategy fails its independent check: "
                   f"{format_failure(gr1, crep.failure)}", err=True, nl=False)
        sys.exit(1)
    del note  # no certificate: explain_spec says why in its note
    ex = explain_spec(gr1, cs, rival, against or "")
    path = Path(out_dir) / f"{gr1.name}.{gr1.variant}.counterplay.yaml"
    if ex.counter_play is not None:
        atomic_write_text(path, trace_yaml(gr1, ex.counter_play))
    if as_json:
        click.echo(json.dumps({"file": spec_file, "variant": gr1.variant, "realizable": False,
                               **explanation_json(ex), "certified": crep is not None,
                               "counterplay_file": str(path) if ex.counter_play else None},
                              indent=2))
    else:
        click.echo(format_explanation(gr1, ex), nl=False)
        if crep is not None:
            click.echo(f"certified: the counter-strategy passed its independent check "
                       f"({crep.reachable_states} closed-loop states, {crep.seconds:.3f}s)")
        if ex.counter_play is not None:
            click.echo(f"wrote {path}")
    click.echo(f"Error: {spec_file}: unrealizable ({gr1.variant})", err=True)
    sys.exit(1)
