"""Failures of a command: exit codes, the one `Error:` line, the guard every command runs in."""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

from incsym import __version__

F = TypeVar("F", bound=Callable[..., Any])

EXIT_CODES = (
    (0, "success (realizable, verified, as expected)"),
    (1, "a negative answer: unrealizable, vacuous, a failed check or verification, an "
        "inadmissible perception, a faulty controller"),
    (2, "bad input: a spec, scenario, trace, controller or option that cannot be used, an "
        "input or state size over its limit, an output that cannot be written"),
    (3, "internal error: a bug in incsym (please report it; INCSYM_DEBUG=1 shows the "
        "traceback)"),
    (124, "time limit reached (--timeout)"),
    (130, "interrupted (Ctrl-C)"),
    (141, "the output pipe was closed (e.g. `| head`)"),
    (143, "terminated (SIGTERM)"),
)

_HARD_TIMEOUT = False  # set by `entry`: --timeout also kills a run stuck in C code


def enable_hard_timeout() -> None:
    """Let --timeout also end a run stuck in C code (the console script only)."""
    global _HARD_TIMEOUT
    _HARD_TIMEOUT = True


class Terminated(BaseException):
    """SIGTERM arrived; unwinds like Ctrl-C so temporary files are removed."""


def one_line(text: str) -> str:
    """`text` as one line: line breaks and control characters written as escapes."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _debug() -> bool:
    return os.environ.get("INCSYM_DEBUG", "") not in ("", "0")


def report_failure(exc: BaseException) -> int:
    """Print the one `Error:` line for `exc` (after its traceback with INCSYM_DEBUG=1),
    after a ``hint:`` line when the error carries one (`IncsymError.hint`).

    Returns the exit code.
    """
    if isinstance(exc, BrokenPipeError):
        _quiet_stdout()
        return 141
    code, message = failure_of(exc)
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        _quiet_stdout()
    hint = getattr(exc, "hint", "")
    if hint:  # what to change, when the message alone does not say (a vacuity error)
        click.echo(f"hint: {one_line(hint)}", err=True)
    click.echo(f"Error: {one_line(message)}", err=True)
    return code


def failure_of(exc: BaseException) -> tuple[int, str]:
    """The exit code and the message (without ``Error:``) of `exc`.

    Prints the traceback first with INCSYM_DEBUG=1.
    """
    from incsym.errors import IncsymError, SpecError

    if _debug():
        import traceback

        traceback.print_exception(exc, file=sys.stderr)
    if isinstance(exc, IncsymError):
        code, message = exc.exit_code, str(exc)
        if isinstance(exc, SpecError) and exc.missing:
            from incsym.examples import missing_hint

            message += missing_hint(Path(exc.missing))
    elif isinstance(exc, KeyboardInterrupt):
        code, message = 130, ("interrupted; nothing half-written was kept, finished and "
                              "earlier outputs are intact")
    elif isinstance(exc, Terminated):
        code, message = 143, ("terminated (SIGTERM); nothing half-written was kept, finished "
                              "and earlier outputs are intact")
    elif isinstance(exc, MemoryError):
        code, message = 3, ("out of memory; try a smaller spec (see `incsym --max-state-bits`) "
                            "or a machine with more memory")
    elif isinstance(exc, OSError):
        where = f"{exc.filename}: " if exc.filename else ""
        code, message = 2, f"{where}{exc.strerror or exc}"
    else:
        text = str(exc).strip().splitlines()
        detail = f": {text[0][:200]}" if text else ""
        code, message = 3, (f"internal error ({type(exc).__name__}{detail}); this is a bug in "
                            f"incsym {__version__}: please report it with the command line and "
                            "its input files (INCSYM_DEBUG=1 shows the traceback)")
    return code, message


def per_input(failures: list[tuple[int, str]], fn: Callable[[], Any]) -> Any:
    """Run one input of a multi-input command; record its failure and go on.

    Bad input (2), an internal error (3) and a negative answer (1) of one input
    do not stop the others; the time limit, Ctrl-C and SIGTERM stop the command.
    """
    from incsym.errors import TimeLimitReached

    try:
        return fn()
    except (TimeLimitReached, BrokenPipeError, click.exceptions.Exit, click.ClickException):
        raise
    except Exception as exc:
        failures.append(failure_of(exc))
        return None


def worst(codes: list[int]) -> int:
    """The exit code of a command over several inputs: the worst outcome of any input.

    From worst to best: 3 internal error, 2 bad input, 1 a negative answer, 0.
    """
    return max(codes, default=0)


def _quiet_stdout() -> None:
    """Point stdout at /dev/null (after a closed pipe), so exiting prints nothing more."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass


def command_errors(fn: F) -> F:
    """Run a command: limits in force, `--timeout` applied, every failure one `Error:` line.

    `-q/--quiet` silences stdout for the whole command (the body sees `quiet`
    only if it takes it); `-v/--verbose` reaches a body that takes it.
    """
    import inspect

    takes = inspect.signature(fn).parameters

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        import contextlib

        from incsym import inputs, limits

        timeout = kwargs.pop("timeout", None)
        quiet = bool(kwargs.get("quiet"))
        for name in ("quiet", "verbose"):
            if name not in takes:
                kwargs.pop(name, None)
        if timeout is not None and _HARD_TIMEOUT:
            limits.supervise(timeout)  # returns in the child; the parent exits
        try:
            with contextlib.ExitStack() as stack:
                stack.enter_context(limits.time_limit(timeout))
                stack.enter_context(inputs.guarding())  # -o never replaces an input
                if quiet:
                    stack.enter_context(contextlib.redirect_stdout(
                        stack.enter_context(open(os.devnull, "w"))))
                return fn(*args, **kwargs)
        except (SystemExit, click.exceptions.Exit, click.ClickException):
            raise
        except BaseException as exc:  # the last line of defence
            sys.exit(report_failure(exc))

    return wrapper  # type: ignore[return-value]

