"""The `incsym` command line: each command parses, makes one library call, prints.

One module per command (`synth`, `verify`, `compare`, ...) defines it;
`main` gathers them into the group and holds the console script `entry`;
`options` holds the options several commands share, `failures` the exit codes
and the one ``Error:`` line every failure ends in, `command` the command class
that still takes old option spellings (`ALIASES`). Importing this package
imports click and incsym's light modules only: each command body imports
the library it calls.
"""

from __future__ import annotations

from incsym.cli.command import ALIASES
from incsym.cli.failures import EXIT_CODES, Terminated, failure_of, report_failure, worst
from incsym.cli.main import SECTIONS, entry, main

__all__ = ["ALIASES", "EXIT_CODES", "SECTIONS", "Terminated", "entry", "failure_of", "main",
           "report_failure", "worst"]
