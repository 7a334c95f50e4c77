"""Fixed-width text tables, as every step table and report of the CLI prints them.

On a terminal, a table wider than the terminal is fitted to it: the widest
columns are narrowed (never below their longest word) and their cells wrap
at spaces, onto continuation lines, instead of the terminal cutting lines
mid-word. Piped or redirected output (`terminal_width` is None) is never
wrapped, so files and scripts see one row per line.
"""

from __future__ import annotations

import shutil
import sys
import textwrap

GAP = 2  # spaces between two columns


def terminal_width() -> int | None:
    """The width to fit printed text to: the terminal's when stdout is one, else None."""
    try:
        if not sys.stdout.isatty():
            return None
    except (AttributeError, ValueError):
        return None
    return shutil.get_terminal_size((80, 24)).columns


def _fit(widths: list[int], floors: list[int], room: int) -> list[int]:
    """Narrow the widest columns, one character at a time, until they fit `room` (or
    every column is at its floor)."""
    widths = list(widths)
    while sum(widths) > room:
        wide = [i for i, w in enumerate(widths) if w > floors[i]]
        if not wide:
            break
        i = max(wide, key=lambda k: (widths[k], k))
        widths[i] -= 1
    return widths


def columns(rows: list[list[str]], indent: str = "", width: int | None = -1) -> list[str]:
    """Left-aligned columns two spaces apart; trailing blanks stripped.

    `width` (default: `terminal_width()`; None: no limit) is the line length
    to fit; cells wrap at spaces when the table is wider.
    """
    if width == -1:
        width = terminal_width()
    natural = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    room = None if width is None else width - len(indent) - GAP * (len(natural) - 1)
    if room is None or sum(natural) <= room:
        return [indent + "  ".join(c.ljust(w) for c, w in zip(r, natural, strict=True)).rstrip()
                for r in rows]
    floors = [max((len(word) for r in rows for word in r[i].split()), default=1)
              for i in range(len(natural))]
    widths = _fit(natural, floors, room)
    out = []
    for r in rows:
        cells = [textwrap.wrap(c, w, break_long_words=False, break_on_hyphens=False) or [""]
                 for c, w in zip(r, widths, strict=True)]
        for k in range(max(len(c) for c in cells)):
            parts = [(c[k] if k < len(c) else "").ljust(w) for c, w in zip(cells, widths,
                                                                           strict=True)]
            out.append((indent + "  ".join(parts)).rstrip())
    return out
