"""`incsym examples`: list the shipped examples or copy them into a folder."""

from __future__ import annotations

from pathlib import Path
from typing import Any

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
    from incsym.jsondoc import dumps

    items = list_examples()
    if dest is None:
        if as_json:
            click.echo(dumps("examples", {"root": str(root()), "examples": [
                {"kind": e.kind, "path": e.rel, "about": e.about} for e in items]}), nl=False)
        elif not quiet:
            for line in _listing(items):
                click.echo(line)
            click.echo(f"shipped in {root()}; `incsym examples DIR` copies them into DIR")
        return
    written, unchanged = copy_examples(Path(dest), force)
    if as_json:
        click.echo(dumps("examples", {"written": [str(p) for p in written],
                                      "unchanged": [str(p) for p in unchanged]}), nl=False)
    elif not quiet:
        click.echo(f"copied {len(written)} files into {dest}"
                   + (f" ({len(unchanged)} already there, unchanged)" if unchanged else ""))
        click.echo(f"next: cd {dest} && incsym synth specs/stop_sign.yaml")


def _listing(items: list[Any]) -> list[str]:
    """One line per shipped file (kind, path, what it shows); on a terminal too narrow for
    that, each description wraps under its file, indented."""
    import textwrap

    from incsym.columns import columns, terminal_width

    width = terminal_width()
    lines = columns([[e.kind, e.rel, e.about] for e in items], width=None)
    if width is None or max(map(len, lines)) <= width:
        return lines
    out = []
    for line, e in zip(columns([[e.kind, e.rel] for e in items], width=None), items,
                       strict=True):
        out.append(line)
        out += textwrap.wrap(e.about, width, initial_indent="    ", subsequent_indent="    ",
                             break_long_words=False, break_on_hyphens=False)
    return out
