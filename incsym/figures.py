"""Figure files: matplotlib figures written as byte-stable PNG, SVG or PDF.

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
                                        "png": {"Software": None},
                                        "pdf": {"CreationDate": None, "Creator": None,
                                                "Producer": None}}
#: The suffixes `save_figure` writes.
SUFFIXES = tuple(f".{ext}" for ext in METADATA)
#: What s is, in words, for every figure that plots it (docs/semantics.md, 10.4).
S_MEANING = "s: distance to the target when the event is first sensed (higher: earlier)"
DPI = 150
#: Seeds the SVG element ids, which are otherwise random.
SVG_SALT = "incsym"


def save_figure(fig: Any, final: Path) -> None:
    """Write `fig` to `final` (.png, .svg or .pdf) atomically, without dates or tool
    versions."""
    import matplotlib.pyplot as plt

    ext = final.suffix[1:].lower()
    assert ext in METADATA, final
    plt.rcParams["svg.hashsalt"] = SVG_SALT
    with atomic_path(final, suffix=f".{ext}") as tmp:
        fig.savefig(tmp, format=ext, dpi=DPI, metadata=METADATA[ext])
