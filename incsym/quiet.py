"""Keep tulip's and omega's prints and import warnings off the user's terminal."""

from __future__ import annotations

import contextlib
import io
import sys
import warnings
from collections.abc import Iterator
from types import ModuleType


@contextlib.contextmanager
def silenced() -> Iterator[io.StringIO]:
    """Capture stdout/stderr and drop warnings raised inside the block."""
    buf = io.StringIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
            yield buf


def import_tulip() -> tuple[ModuleType, ModuleType]:
    """Import `tulip.spec` and `tulip.synth` quietly; return both modules."""
    with silenced():
        import tulip.spec as tspec
        import tulip.synth as tsynth
    return tspec, tsynth


def deep_recursion(limit: int = 100_000) -> contextlib.AbstractContextManager[None]:
    """Raise Python's recursion limit for tulip's recursive parser."""

    @contextlib.contextmanager
    def cm() -> Iterator[None]:
        old = sys.getrecursionlimit()
        sys.setrecursionlimit(max(old, limit))
        try:
            yield
        finally:
            sys.setrecursionlimit(old)

    return cm()
