"""incsym: verified reactive driving maneuvers from incremental symbolic perception.

The data path: YAML spec -> `incsym.model` (validated Spec) -> `incsym.translate`
(origin-tagged GR(1) spec) -> `incsym.synth` (omega game, symbolic controller,
vacuity checks, tulip reference engine) -> `incsym.play` (run on traces).
Heavy modules (omega, tulip) are imported lazily.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
