"""Translation of a validated `Spec` into a neutral, origin-tagged GR(1) spec."""

from incsym.translate.gr1 import GR1Spec, Origin, Tagged, VarInfo, translate

__all__ = ["GR1Spec", "Origin", "Tagged", "VarInfo", "translate"]
