"""`incsym analyze`: the smallest horizon and coarsest resolution that keep a spec realizable."""

from __future__ import annotations

import click

from incsym.cli.command import Command
from incsym.cli.common import (
    variant_of,
)
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    BASELINE,
    QUIET,
    SPEC,
    TIMEOUT,
    json_option,
    verbose_option,
)


@click.command(cls=Command)
@SPEC
@BASELINE
@json_option("Print the results as JSON.")
@QUIET
@verbose_option("List every candidate tried.")
@TIMEOUT
@command_errors
def analyze(spec_file: str, baseline: bool, verbose: bool, as_json: bool) -> None:
    """How good must perception be? Smallest horizon, coarsest resolution.

    Searches, for the rule set and for the rule set without each sys_safety
    rule, the smallest horizon and then the coarsest per-distance resolution at
    which the spec stays realizable (and free of vacuity errors). Exit 0, 2 on
    bad input, 124 at --timeout.

    \b
    Examples:
      incsym analyze specs/stop_sign.yaml -v
      incsym analyze specs/traffic_signs.yaml --json --timeout 600
    """
    from incsym.analyze.depth import analyze as analyze_spec
    from incsym.analyze.depth import drivers, format_analysis
    from incsym.model import load_spec

    sp = load_spec(spec_file)
    results = analyze_spec(sp, variant_of(baseline))
    if as_json:
        from incsym.jsondoc import dumps

        click.echo(dumps("analyze", {
            "spec": sp.name, "file": spec_file, "variant": variant_of(baseline),
            "results": [{"subject": a.subject, "outcome": a.outcome,
                         "min_horizon": a.min_horizon,
                         "coarsest_resolution": ([[d, k] for d, k in a.coarsest]
                                                 if a.coarsest else None),
                         "tried": [{"what": t.what, "outcome": t.outcome}
                                   for t in a.attempts]} for a in results],
            "drivers": drivers(results)}), nl=False)
    else:
        click.echo(format_analysis(sp, results, verbose), nl=False)
