"""Why a spec is unrealizable: minimal unrealizable cores and counter-plays."""

from incsym.explain.core import CounterPlay, Explanation, Guarantee, explain

__all__ = ["CounterPlay", "Explanation", "Guarantee", "explain"]
