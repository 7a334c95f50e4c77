"""The `incsym` group and the console script: sections, global options, signals, exit codes.

`entry` is the console script: it also turns SIGTERM into a clean stop and
ends the process with `os._exit`, so no library teardown message (dd.cudd's
"Still N nodes referenced") can follow the last line.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from types import FrameType
from typing import Any, NoReturn

import click

from incsym import __version__
from incsym.cli.analyze import analyze
from incsym.cli.batch import batch
from incsym.cli.bench import bench
from incsym.cli.command import Command
from incsym.cli.compare import compare
from incsym.cli.drive import drive
from incsym.cli.examples import examples
from incsym.cli.explain import explain
from incsym.cli.export import export
from incsym.cli.failures import (
    EXIT_CODES,
    Terminated,
    enable_hard_timeout,
    one_line,
    report_failure,
)
from incsym.cli.play import play
from incsym.cli.schema import schema
from incsym.cli.serve import serve
from incsym.cli.simulate import simulate
from incsym.cli.spec import spec
from incsym.cli.sweep import sweep
from incsym.cli.synth import synth
from incsym.cli.table import table
from incsym.cli.tree import tree
from incsym.cli.verify import verify

# `incsym --help` lists the commands in the order of work, one section each.
SECTIONS = (
    ("Write", ("examples", "schema")),
    ("Check", ("spec", "tree", "table", "analyze")),
    ("Synthesize", ("synth", "verify")),
    ("Run", ("play", "simulate")),
    ("Deploy", ("export", "serve")),
    ("Compare", ("compare", "drive")),
    ("Explain", ("explain",)),
    ("Batch", ("batch", "sweep", "bench")),
)



class _Group(click.Group):
    command_class = Command

    def list_commands(self, ctx: click.Context) -> list[str]:
        """The commands in the order of work (`SECTIONS`), any others after them."""
        order = [n for _, names in SECTIONS for n in names if n in self.commands]
        return order + sorted(set(self.commands) - set(order))

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        cmds = {n: c for n in self.list_commands(ctx)
                if (c := self.get_command(ctx, n)) is not None and not c.hidden}
        if not cmds:
            return
        limit = formatter.width - 6 - max(len(n) for n in cmds)
        placed: set[str] = set()
        for title, names in (*SECTIONS, ("Other", tuple(cmds))):
            width = max(len(n) for n in cmds)
            rows = [(n.ljust(width), cmds[n].get_short_help_str(limit)) for n in names
                    if n in cmds and n not in placed]
            placed.update(n.strip() for n, _ in rows)
            if rows:
                with formatter.section(f"{title} commands"):
                    formatter.write_dl(rows)

    def format_epilog(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        with formatter.section("Exit codes"):
            formatter.write_dl([(str(c), w) for c, w in EXIT_CODES])
            formatter.write_paragraph()
            formatter.write_text("A command given several inputs processes every one and "
                                 "exits with the worst outcome: 3, then 2, then 1, then 0.")
        super().format_epilog(ctx, formatter)


def _size(_ctx: click.Context, _param: click.Parameter, value: str | None) -> int | None:
    if value is None:
        return None
    from incsym.limits import parse_size

    try:
        return parse_size(value)
    except ValueError as exc:
        raise click.BadParameter(str(exc)) from None


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]},
             epilog="""\b
Examples:
  incsym synth specs/stop_sign.yaml
  incsym --max-state-bits 512 synth big.yaml --timeout 600
  INCSYM_DEBUG=1 incsym verify specs/stop_sign.yaml""")
@click.version_option(__version__, prog_name="incsym")
@click.option("--max-input-size", "max_input", metavar="SIZE", callback=_size,
              envvar="INCSYM_MAX_INPUT_SIZE", show_envvar=True,
              help="Refuse YAML inputs (specs, scenarios, traces) larger than this, before "
              "parsing: bytes, or with k, M or G (default 8M).")
@click.option("--max-state-bits", "max_bits", type=click.IntRange(1), metavar="N",
              envvar="INCSYM_MAX_STATE_BITS", show_envvar=True,
              help="Refuse specs whose game needs more state bits than this, before "
              "translating (default 256); the message names the biggest contributors.")
@click.pass_context
def main(ctx: click.Context, max_input: int | None, max_bits: int | None) -> None:
    """Verified reactive driving maneuvers from incremental symbolic perception.

    YAML specs declare refinement trees, perception, a cell layout, actions
    and rules; incsym turns them into a GR(1) game, solves it symbolically
    (BDDs on CUDD) and runs the controller. Every failure prints one `Error:` line (the last
    line) and exits with one of the codes below.
    """
    from incsym import limits

    d = limits.Limits()
    ctx.with_resource(limits.use(limits.Limits(
        max_input_bytes=max_input if max_input is not None else d.max_input_bytes,
        max_state_bits=max_bits if max_bits is not None else d.max_state_bits)))


class _Stop:
    """A stop (SIGINT, SIGTERM) that is still to be raised in the main thread."""

    pending: int | None = None  # the signal to deliver again
    sender: Any = None  # the thread that sends `pending` again
    lock = threading.RLock()  # `_resend` reads and sends under it, a raise clears under it


def _raise_stop(sig: int, frame: FrameType | None) -> None:
    """Raise the stop of `sig`, unless the main thread is inside `_on_unraisable` (some
    frame of the interrupted stack is the hook's): raised there it would be dropped
    with the hook's own exception, so it is left pending and sent again (`_resend`)."""
    while frame is not None:
        if frame.f_code is _on_unraisable.__code__:
            _pend(sig)
            return
        frame = frame.f_back
    with _Stop.lock:  # no copy sent after this one is raised
        _Stop.pending = None
    raise Terminated if sig == signal.SIGTERM else KeyboardInterrupt


def _on_sigterm(sig: int, frame: FrameType | None) -> None:
    _raise_stop(sig, frame)


def _on_sigint(sig: int, frame: FrameType | None) -> None:
    _raise_stop(sig, frame)


def _pend(sig: int) -> None:
    """Make `sig` pending and make sure a thread sends it again."""
    _Stop.pending = sig
    if _Stop.sender is None or not _Stop.sender.is_alive():
        _Stop.sender = threading.Thread(target=_resend, daemon=True)
        _Stop.sender.start()


def _resend() -> None:
    """Send the pending stop to the main thread every 20 ms until its handler raised it
    (at most 30 s: a stop raised and swallowed again calls the hook, which sets it
    pending again)."""
    import time

    time.sleep(0.01)
    for _ in range(1500):
        with _Stop.lock:
            sig = _Stop.pending
            if sig is None:
                return
            signal.pthread_kill(threading.main_thread().ident, sig)  # type: ignore[arg-type]
        time.sleep(0.02)


def _on_unraisable(info: Any) -> None:
    """`sys.unraisablehook`: a stop that Python swallowed is delivered again.

    A signal handler may run inside a finalizer, a weakref or gc callback,
    where Python prints "Exception ignored" and drops what it raised: a Ctrl-C
    or SIGTERM (seen once in 30 signalled `compare` runs) was lost there and
    the run went on to exit 0. The stop is set pending and a thread sends the
    signal to the main thread again until the handler has raised it outside
    this hook (`_resend`, `_raise_stop`). Sent once after 10 ms, it was lost
    about 1 run in 18 under load: the main thread was still in this hook,
    where the handler's exception is dropped too. A swallowed time limit is
    left to `limits.time_limit`'s repeating alarm. Nothing is printed for them;
    other exceptions go to the default hook.
    """
    from incsym.errors import TimeLimitReached

    kind = info.exc_type
    if kind is not None and issubclass(kind, (Terminated, KeyboardInterrupt)):
        _pend(signal.SIGTERM if issubclass(kind, Terminated) else signal.SIGINT)
    elif kind is None or not issubclass(kind, TimeLimitReached):
        sys.__unraisablehook__(info)


def entry() -> NoReturn:
    """The `incsym` console script: run `main`, then end the process with its exit code."""
    enable_hard_timeout()
    signal.signal(signal.SIGTERM, _on_sigterm)
    signal.signal(signal.SIGINT, _on_sigint)
    sys.unraisablehook = _on_unraisable
    code: int
    try:
        rv = main.main(prog_name="incsym", standalone_mode=False)
        code = rv if isinstance(rv, int) else 0
    except SystemExit as exc:
        if exc.code is None or isinstance(exc.code, int):
            code = exc.code or 0
        else:
            click.echo(f"Error: {one_line(str(exc.code))}", err=True)
            code = 1
    except click.exceptions.Abort:  # Ctrl-C outside a command (while parsing)
        code = report_failure(KeyboardInterrupt())
    except click.ClickException as exc:
        exc.show()
        code = exc.exit_code
    except BaseException as exc:  # anything outside a command body
        code = report_failure(exc)
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            if stream is sys.stdout:
                code = code or 141
    os._exit(code)


for _command in (synth, spec, tree, play, verify, explain, batch, table, analyze, examples,
                 schema, compare, drive, sweep, simulate, bench, export,
                 serve):
    main.add_command(_command)
