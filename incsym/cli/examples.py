"""`incsym examples`: list the shipped examples or copy them into a folder."""

from __future__ import annotations

import json
from pathlib import Path

import click

from incsym.cli.command import Command
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    QUIET,
    VERBOSE,
    json_option,
)


@click.command(cls=Command)
@click.argument("dest", required=False, metavar="[DIR]", type=click.Path(file_okay=False))
@click.option("--force", is_flag=True, help="Overwrite files in DIR that differ from the "
              "shipped ones.")
@json_option("Print the list (or what was copied) as JSON.")
@QUIET
@VERBOSE
@command_errors
def examples(dest: str | None, force: bool, as_json: bool, quiet: bool) -> None:
    """List the shipped specs, traces and scenarios, or copy them into DIR.

    DIR gets specs/ (with unrealizable/ and traces/), scenarios/ and
    schemas/ (the JSON Schemas that each copy's first line names), so every
    README command runs on the copies from inside DIR. Files already in DIR
    with other content are never overwritten without --force.

    \b
    Examples:
      incsym examples                 # what is shipped, and where
      incsym examples my-rulebook     # editable copies in my-rulebook/
      cd my-rulebook && incsym synth specs/stop_sign.yaml
    """
    from incsym.examples import copy_examples, list_examples, root

    items = list_examples()
    if dest is None:
        if as_json:
            click.echo(json.dumps({"root": str(root()), "examples": [
                {"kind": e.kind, "path": e.rel, "about": e.about} for e in items]}, indent=2))
        elif not quiet:
            w = max(len(e.rel) for e in items)
            for e in items:
                click.echo(f"{e.kind:<18} {e.rel:<{w}}  {e.about}")
            click.echo(f"shipped in {root()}; `incsym examples DIR` copies them into DIR")
        return
    written, unchanged = copy_examples(Path(dest), force)
    if as_json:
        click.echo(json.dumps({"written": [str(p) for p in written],
                               "unchanged": [str(p) for p in unchanged]}, indent=2))
    elif not quiet:
        click.echo(f"copied {len(written)} files into {dest}"
                   + (f" ({len(unchanged)} already there, unchanged)" if unchanged else ""))
        click.echo(f"next: cd {dest} && incsym synth specs/stop_sign.yaml")
