"""`python -m incsym.bench [OPTIONS]` is `incsym bench [OPTIONS]`."""

import sys

from incsym.cli import main

if __name__ == "__main__":  # pragma: no cover
    main(["bench", *sys.argv[1:]])
