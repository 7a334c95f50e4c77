"""`incsym tree`: draw the refinement trees of a spec."""

from __future__ import annotations

from pathlib import Path
from typing import Any, cast

import click

from incsym.cli.command import Command
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    QUIET,
    SPEC,
    VERBOSE,
    output_option,
)


@click.command(cls=Command)
@SPEC
@output_option("Write .dot, .svg, .png or .pdf instead of printing DOT.")
@click.option("--probabilities", "scenario_file", type=click.Path(dir_okay=False),
              metavar="SC.yaml", help="Annotate nodes with P(node) from a scenario's ground "
              "truth (total probability over the leaves).")
@click.option("--layout", type=click.Choice(["auto", "dot", "tidy"]), default="auto",
              show_default=True, help="How .svg/.png/.pdf are laid out: graphviz dot, incsym's "
              "own tidy layout (matplotlib), or auto: dot when it is installed, else tidy.")
@QUIET
@VERBOSE
@command_errors
def tree(spec_file: str, output: str | None, scenario_file: str | None, layout: str) -> None:
    """Draw the refinement tree(s) of SPEC.yaml.

    Nodes are labelled with their YAML symbols; leaves are ellipses (DOT) or
    shaded boxes (tidy), level names stand beside each depth.

    \b
    Examples:
      incsym tree specs/stop_sign.yaml                    # DOT on stdout
      incsym tree specs/traffic_signs.yaml -o tree.svg
      incsym tree specs/yield_sign.yaml --probabilities scenarios/yield_sign.yaml -o yield.png
      incsym tree specs/traffic_signs.yaml -o tree.pdf --layout tidy
    """
    from incsym.model import load_spec
    from incsym.present.tree import scenario_probabilities, tree_dot, write_tree

    sp = load_spec(spec_file)
    probs = scenario_probabilities(sp, scenario_file) if scenario_file else None
    if output is None:
        click.echo(tree_dot(sp, probs), nl=False)
    else:
        used = write_tree(sp, Path(output), probs, cast(Any, layout))
        how = "" if output.lower().endswith(".dot") else f" ({used} layout)"
        click.echo(f"wrote {output}{how}")
