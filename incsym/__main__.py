"""`python -m incsym`: the command line."""

from incsym.cli import entry

entry()
