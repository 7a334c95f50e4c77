"""Located errors for the foreign formats: ``FILE:LINE:COL: message`` (exit 2)."""

from __future__ import annotations

from incsym.errors import IncsymError, Location, SpecError


class InterchangeError(SpecError):
    """A gr1c or slugs file that cannot be read, located by line and column."""

    def __init__(self, file: str, line: int, col: int, message: str) -> None:
        IncsymError.__init__(self, f"{file}:{line}:{col}: {message}")
        self.loc = Location(file, line, "")
        self.col = col
        self.message = message


class ExportError(IncsymError):
    """A spec that the target format cannot express (exit 2)."""
