"""Run a controller over a sequence of perceptions (`incsym play`)."""

from incsym.play.trace import Step, load_trace, run_trace

__all__ = ["Step", "load_trace", "run_trace"]
