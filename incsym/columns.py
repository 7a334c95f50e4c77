"""Fixed-width text tables, as every step table and report of the CLI prints them."""

from __future__ import annotations


def columns(rows: list[list[str]], indent: str = "") -> list[str]:
    """Left-aligned columns two spaces apart; trailing blanks stripped."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return [indent + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
            for r in rows]
