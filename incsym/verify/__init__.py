"""Independent verification of a controller against its spec (`incsym verify`)."""

from incsym.verify.check import Counterexample, VerifyReport, verify

__all__ = ["Counterexample", "VerifyReport", "verify"]
