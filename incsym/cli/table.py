"""`incsym table`: the most permissive safe actions at each reachable knowledge state."""

from __future__ import annotations

import click

from incsym.cli.command import Command
from incsym.cli.common import (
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
)


@click.command(cls=Command)
@ANY_SPEC
@BASELINE
@FORMAT
@GR1C_INIT
@json_option("Print the rows as JSON.")
@click.option("--max-states", "limit", type=click.IntRange(1), default=2000, show_default=True,
              metavar="N", help="Refuse more reachable perceptions (knowledge states, one row "
              "each) than N.")
@QUIET
@VERBOSE
@TIMEOUT
@command_errors
def table(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
          as_json: bool, limit: int) -> None:
    """The actions that keep a win possible at each reachable knowledge state.

    The most permissive safe choice (not the one the strategy picks): for each
    reachable perception, the actions allowed in every context that reaches it,
    and those allowed only in some contexts. For a gr1c or slugs file, the
    rows are the environment's values and the choices the system's.

    \b
    Examples:
      incsym table specs/stop_sign.yaml
      incsym table specs/traffic_signs.yaml --max-states 10000
      incsym table trivial_2var.spc --json
    """
    from incsym.analyze.table import format_table, permissive_table

    gr1 = load_any(spec_file, baseline, fmt, gr1c_init)
    rows = permissive_table(gr1, limit)
    if as_json:
        from incsym.jsondoc import dumps

        click.echo(dumps("table", {"file": spec_file, "variant": gr1.variant,
                                   "rows": [r.to_json() for r in rows]}), nl=False)
    else:
        click.echo(format_table(gr1, rows), nl=False)
