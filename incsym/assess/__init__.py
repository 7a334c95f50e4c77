"""The one outcome path: synthesize -> vacuity -> verify or certify -> classify.

`assess` returns an `Outcome`, whose `verdict` is the one classification
every command, batch, analyze, compare and the bench use; `controller_of`
is the path for commands that only need a controller (play, compare,
simulate, sweep); `explain_spec` is the `explain` job. This package sits
above verify, certify and explain and below the commands.
"""

from incsym.assess.explaining import explain_spec, opponent
from incsym.assess.outcome import VERDICTS, Outcome, Verdict
from incsym.assess.run import add_certificate, assess, cache_key, controller_of

__all__ = ["VERDICTS", "Outcome", "Verdict", "add_certificate", "assess", "cache_key",
           "controller_of", "explain_spec", "opponent"]
