"""Bounds on work: input size, state size and wall-clock time.

* `Limits.max_input_bytes`: every YAML input (spec, scenario, trace) is read
  up to this many bytes before parsing; a longer one is refused.
* `Limits.max_state_bits`: the game's state bits (one per action, and per
  object slot the bits of its knowledge and cell variables); a spec above the
  budget is refused before translation, naming the biggest contributors.
* `MAX_RESILIENCE`: the largest glitch budget of K-resilient synthesis.
* `time_limit(seconds)`: raises `TimeLimitReached` in the main thread when the
  time is up. Code stuck in C (a long CUDD call holds the GIL) cannot be
  interrupted from Python, so the command line also runs the command in a
  child process (`supervise`) and kills it a grace period later, with the
  same message and exit code 124.

The CLI sets the limits for one command with `use` (options `--max-input-size`
and `--max-state-bits` of `incsym`, or `INCSYM_MAX_INPUT_SIZE` and
`INCSYM_MAX_STATE_BITS`); library callers get the defaults.
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextvars import ContextVar
from dataclasses import dataclass
from types import FrameType

from incsym.errors import TimeLimitReached

MiB = 1024 * 1024
MAX_RESILIENCE = 255
"""The largest glitch budget K incsym takes (``synthesis.resilience``, ``synth
--resilience``): the glitch counter then has at most 8 state bits, which count
against `Limits.max_state_bits` (docs/semantics.md, section 14)."""
TIME_LIMIT_EXIT = 124
GRACE_SECONDS = 2.0
_SI_KERNEL = 0x80  # siginfo si_code of a signal the kernel raised (a Ctrl-C at the terminal)


@dataclass(frozen=True)
class Limits:
    """The bounds of one run."""

    max_input_bytes: int = 8 * MiB
    max_state_bits: int = 256


_DEFAULT = Limits()
_CURRENT: ContextVar[Limits | None] = ContextVar("incsym_limits", default=None)


def current() -> Limits:
    """The limits in force (the defaults unless `use` set others)."""
    return _CURRENT.get() or _DEFAULT


@contextlib.contextmanager
def use(limits: Limits) -> Iterator[Limits]:
    """Run the block under `limits`."""
    token = _CURRENT.set(limits)
    try:
        yield limits
    finally:
        _CURRENT.reset(token)


def counter_bits(k: int) -> int:
    """State bits of a glitch counter in 0..k (none for k = 0)."""
    return k.bit_length() if k > 0 else 0


_SIZE_RE = re.compile(r"([0-9]+)\s*([kKmMgG]i?[bB]?|[bB])?")
_UNITS = {"": 1, "b": 1, "k": 1024, "m": MiB, "g": 1024 * MiB}


def parse_size(text: str) -> int:
    """Bytes in `text`: a whole number, optionally with k, M or G (powers of 1024)."""
    m = _SIZE_RE.fullmatch(text.strip())
    if not m:
        raise ValueError(f'"{text}" is not a size; write a whole number of bytes, or one '
                         "with k, M or G (e.g. 64M)")
    unit = (m.group(2) or "")[:1].lower()
    return int(m.group(1)) * _UNITS[unit]


def show_size(n: int) -> str:
    """`n` bytes as the largest exact unit (8 MiB, 512 KiB, 1000 bytes)."""
    for unit, size in (("GiB", 1024 * MiB), ("MiB", MiB), ("KiB", 1024)):
        if n >= size and n % size == 0:
            return f"{n // size} {unit}"
    return f"{n} bytes"


# --- wall-clock time ---------------------------------------------------------
def time_limit_message(seconds: float) -> str:
    return (f"time limit reached: stopped after {seconds:g} s (--timeout); files not "
            "completed were discarded, finished and earlier outputs are intact")


REPEAT_SECONDS = 0.5  # the time limit's alarm again, should one be swallowed


@contextlib.contextmanager
def time_limit(seconds: float | None) -> Iterator[None]:
    """Raise `TimeLimitReached` if the block runs longer than `seconds` (None: no limit).

    Uses SIGALRM, so only in the main thread of a POSIX process, and only
    between Python bytecodes: a long CUDD call finishes first (see `supervise`).
    The alarm repeats every `REPEAT_SECONDS` until the block is left: Python
    swallows an exception raised in a weakref or gc callback (printing
    "Exception ignored"), and a handler that happens to run there would
    otherwise let the block run on with no limit.
    """
    if seconds is None:
        yield
        return
    if threading.current_thread() is not threading.main_thread() or \
            not hasattr(signal, "setitimer"):
        raise RuntimeError("time_limit needs the main thread of a POSIX process")
    message = time_limit_message(seconds)

    def on_alarm(_sig: int, _frame: FrameType | None) -> None:
        raise TimeLimitReached(message)

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds, REPEAT_SECONDS)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def supervise(seconds: float) -> None:
    """Make the time limit hard: fork, and return in the child that runs the command.

    The parent waits. A child that is still running `GRACE_SECONDS` after the
    limit (stuck in C code, which holds the GIL, so no thread of its own could
    stop it) is killed; the parent then prints the time-limit message and
    exits 124. Otherwise the parent exits with the child's code. A SIGTERM or
    SIGINT sent to the parent alone is passed on; a Ctrl-C at the terminal
    reaches both processes, and the parent leaves it to the child.

    Needs `os.fork` and `signal.sigtimedwait` (Linux); elsewhere it returns at
    once and only `time_limit` applies.
    """
    if not hasattr(os, "fork") or not hasattr(signal, "sigtimedwait"):
        return
    sys.stdout.flush()
    sys.stderr.flush()
    watched = {signal.SIGINT, signal.SIGTERM, signal.SIGCHLD}
    signal.pthread_sigmask(signal.SIG_BLOCK, watched)
    pid = os.fork()
    if pid == 0:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, watched)
        return
    deadline = time.monotonic() + seconds + GRACE_SECONDS
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            code = os.waitstatus_to_exitcode(status)
            os._exit(code if code >= 0 else 128 - code)
        left = deadline - time.monotonic()
        if left <= 0:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            os.write(2, f"Error: {time_limit_message(seconds)}\n".encode())
            os._exit(TIME_LIMIT_EXIT)
        info = signal.sigtimedwait(watched, min(left, 0.5))
        if info is not None and info.si_signo != signal.SIGCHLD:
            from_terminal = info.si_code == _SI_KERNEL
            if not from_terminal:
                os.kill(pid, info.si_signo)
