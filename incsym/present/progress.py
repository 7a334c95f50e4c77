"""Progress of a long run as plain lines, for a stderr that is not a terminal.

On a terminal the commands draw click's progress bar; in a log (CI, a pipe,
`nohup`) a bar is invisible, so a long run printed nothing for minutes.
`ProgressLines` writes one line when `INTERVAL` seconds have passed since the
start or since its last line, and none for a run shorter than that::

    compare: 41000/200000 trials (20%), 61 s, about 4 min left
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TextIO

#: Seconds between two progress lines (and before the first one).
INTERVAL = 10.0


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 90 * 60:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


class ProgressLines:
    """Count work done (`update`) and report it on `stream` every `interval` seconds."""

    def __init__(self, total: int, what: str, unit: str, stream: TextIO,
                 interval: float | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.total, self.what, self.unit, self.stream = total, what, unit, stream
        self.interval = INTERVAL if interval is None else interval
        self.clock = clock
        self.start = self.last = clock()
        self.done = 0

    def update(self, n: int) -> None:
        self.done += n
        now = self.clock()
        if now - self.last < self.interval or self.done >= self.total:
            return
        self.last = now
        self.stream.write(self.line(now - self.start) + "\n")
        self.stream.flush()

    def line(self, elapsed: float) -> str:
        """``compare: 41000/200000 trials (20%), 61 s, about 4 min left``."""
        share = self.done / self.total if self.total else 1.0
        text = (f"{self.what}: {self.done}/{self.total} {self.unit} ({share:.0%}), "
                f"{_duration(elapsed)}")
        if 0 < share < 1:
            text += f", about {_duration(elapsed * (1 - share) / share)} left"
        return text
