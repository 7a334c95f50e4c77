"""`incsym schema`: print the JSON Schema of a spec, scenario or trace file."""

from __future__ import annotations

from typing import Any, cast

import click

from incsym.cli.command import Command
from incsym.cli.common import (
    write_or_print,
)
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    QUIET,
    VERBOSE,
    output_option,
)


@click.command(cls=Command)
@click.argument("kind", type=click.Choice(["spec", "scenario", "trace", "serve-request",
                                          "serve-answer"]))
@output_option("Write the schema to FILE instead of printing it.")
@QUIET
@VERBOSE
@command_errors
def schema(kind: str, output: str | None) -> None:
    """Print the JSON Schema (draft-07) of a spec, scenario or trace file,
    or of a message of `incsym serve` (a request line, an answer line).

    Editors with yaml-language-server (VS Code's YAML extension, most LSP
    editors) then check keys and types, complete them and show each key's
    meaning. Name the schema on a file's first line, relative to the file:

    \b
      # yaml-language-server: $schema=spec.schema.json

    The shipped files already do, and `incsym examples DIR` copies the
    schemas to DIR/schemas/. What the loader checks beyond the schema is
    listed in docs/yaml-reference.md.

    \b
    Examples:
      incsym schema spec                          # print it
      incsym schema spec -o spec.schema.json      # beside your own specs
      incsym schema scenario -o scenario.schema.json
      incsym schema serve-answer                  # what `incsym serve` answers
    """
    if kind.startswith("serve-"):
        from incsym.schema.messages import message_schema_text

        write_or_print(message_schema_text(cast(Any, kind)), output)
        return
    from incsym.schema import schema_text

    write_or_print(schema_text(cast(Any, kind)), output)
