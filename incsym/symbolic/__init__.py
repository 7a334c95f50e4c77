"""The symbolic core: the one owner of the bit encoding of a spec's variables.

`Space` (core.py) declares the variables in one CUDD manager and answers every
bit-level question the stages ask: literals, comparisons, cubes, cofactors,
quantification, renaming between current and next values, images, picking
and counting assignments. `Compiled` (compiled.py) copies a BDD into flat
Python lists for the hot paths that evaluate it on concrete assignments
(stepping a controller, checking a simulated move).
"""

from incsym.symbolic.compiled import Compiled
from incsym.symbolic.core import Space, VarBits

__all__ = ["Compiled", "Space", "VarBits"]
