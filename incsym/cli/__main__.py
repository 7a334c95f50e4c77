"""`python -m incsym.cli`: the command line, as the `incsym` console script."""

from incsym.cli.main import entry

entry()
