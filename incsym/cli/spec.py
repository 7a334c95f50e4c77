"""`incsym spec`: print or export the emitted GR(1) spec."""

from __future__ import annotations

import click

from incsym.cli.command import Command
from incsym.cli.common import (
    load_any,
    write_or_print,
)
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    ANY_SPEC,
    BASELINE,
    FORMAT,
    GR1C_INIT,
    QUIET,
    VERBOSE,
    json_option,
    output_option,
)
from incsym.interchange import EXPORT_FORMATS


@click.command(cls=Command)
@ANY_SPEC
@BASELINE
@click.option("--to", "to_fmt", type=click.Choice(["text", "json", *EXPORT_FORMATS]),
              default="text", show_default=True,
              help="text and json: incsym's GR(1) spec with the origin of every formula; "
              "slugsin and gr1c: the same game for the native solver.")
@json_option("The same as --to json.")
@FORMAT
@GR1C_INIT
@output_option("Write to FILE instead of printing.")
@QUIET
@VERBOSE
@command_errors
def spec(spec_file: str, baseline: bool, to_fmt: str, as_json: bool, fmt: str | None,
         gr1c_init: str | None, output: str | None) -> None:
    """Print the emitted GR(1) spec of SPEC with the origin of each formula.

    With --to slugsin or gr1c, write the spec for slugs or gr1c instead:
    integers bit-blasted as slugs does, or shifted to gr1c's [0,n] domains.

    \b
    Examples:
      incsym spec specs/stop_sign.yaml
      incsym spec specs/stop_sign.yaml --json
      incsym spec specs/stop_sign.yaml --to slugsin -o stop_sign.slugsin
      incsym spec specs/stop_sign.yaml --to gr1c -o stop_sign.spc
      incsym spec arbiter4.spc --to slugsin
    """
    from incsym.translate.tulip_out import to_json, to_text

    if as_json and to_fmt not in ("text", "json"):
        raise click.UsageError(f"--json prints incsym's JSON; drop --to {to_fmt} or --json")
    to_fmt = "json" if as_json else to_fmt
    gr1 = load_any(spec_file, baseline, fmt, gr1c_init)
    if to_fmt in EXPORT_FORMATS:
        from incsym.interchange import export

        text = export(gr1, to_fmt)
    else:
        text = to_text(gr1) if to_fmt == "text" else to_json(gr1)
    write_or_print(text, output)
