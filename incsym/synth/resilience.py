"""How many glitches a spec can take: the search over K of the K-resilient game.

`search(gr1)` runs `fixpoints.glitch_layers` on the spec without a counter:
the winning sets V_0 ⊇ V_1 ⊇ ... by glitches left, one GR(1) fixpoint each,
until a layer is unrealizable (the largest K is the one before), a layer
equals the one before (realizable for every K: no further glitch shrinks the
winning set) or K reaches the bound (`incsym.translate.resilience.bound`).
The verdict is monotone in K, so this is the whole answer; a controller for
the K found is then `synthesize(gr1, resilience=K)`, whose game with the
counter has exactly these winning sets (V_(K-g) at g glitches counted;
tests/test_resilience.py checks it).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from incsym.synth.fixpoints import GlitchLayer, glitch_layers
from incsym.synth.game import build_game
from incsym.translate.gr1 import GR1Spec
from incsym.translate.resilience import base_of, bound, check_resilience


@dataclass
class Search:
    """The outcome of `search`."""

    largest: int | None  # the largest realizable K found; None: not even K = 0
    every: bool  # realizable for every K: the winning set stops shrinking at `largest`
    bound: int  # the largest K looked at (the bound, unless it stopped earlier)
    layers: list[GlitchLayer] = field(default_factory=list)
    seconds: float = 0.0

    def describe(self) -> str:
        """`realizable up to K=2 (not K=3)`, `realizable for every K ...` or `unrealizable`."""
        if self.largest is None:
            return "unrealizable even without glitches (K=0)"
        if self.every:
            return (f"realizable for every K: from K={self.largest} on, a further glitch no "
                    "longer shrinks the winning set")
        if self.largest == self.bound:
            return f"realizable up to K={self.largest}, the largest K looked at"
        return f"realizable up to K={self.largest} (not K={self.largest + 1})"

    def to_json(self) -> dict[str, Any]:
        return {"largest": self.largest, "every": self.every, "bound": self.bound,
                "layers": [{"glitches_left": g.left, "realizable": g.realizable,
                            "seconds": round(g.seconds, 6)} for g in self.layers],
                "seconds": round(self.seconds, 6)}


def search(gr1: GR1Spec, most: int | None = None) -> Search:
    """The largest K for which `gr1`'s K-resilient game is realizable (see the module doc)."""
    from incsym import limits

    base = base_of(gr1)
    top = bound(base, limits.current().max_state_bits) if most is None else most
    check_resilience(base, top)
    t0 = time.perf_counter()
    layers = glitch_layers(build_game(base), top, gr1.glitches)
    ok = [layer for layer in layers if layer.realizable]
    largest = ok[-1].left if ok else None
    every = len(layers) >= 2 and layers[-1].realizable and layers[-1].win == layers[-2].win
    if every:
        largest = layers[-2].left
    return Search(largest, every, top, layers, time.perf_counter() - t0)
