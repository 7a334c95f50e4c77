"""Figure files: matplotlib figures written as byte-stable PNG or SVG.

One helper for every figure incsym draws (`incsym.present.tree`'s tidy trees,
`incsym.sim.compare`'s bar charts): the same run gives the same bytes, with
no date, no tool version and fixed SVG ids.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from incsym.atomic import atomic_path

#: What matplotlib writes into each format by default (the date, and the tool and its
#: version) and incsym leaves out.
METADATA: dict[str, dict[str, None]] = {"svg": {"Date": None, "Creator": None},
                                        "png": {"Software": None}}
DPI = 150
#: Seeds the SVG element ids, which are otherwise random.
SVG_SALT = "incsym"


def save_figure(fig: Any, final: Path) -> None:
    """Write `fig` to `final` (.png or .svg) atomically, without dates or tool versions."""
    import matplotlib.pyplot as plt

    ext = final.suffix[1:].lower()
    assert ext in METADATA, final
    plt.rcParams["svg.hashsalt"] = SVG_SALT
    with atomic_path(final, suffix=f".{ext}") as tmp:
        fig.savefig(tmp, format=ext, dpi=DPI, metadata=METADATA[ext])
