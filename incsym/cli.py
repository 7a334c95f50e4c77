"""The `incsym` command line: each command parses, makes one library call, prints.

Every failure ends in one ``Error:`` line on stderr, the last thing printed,
and a documented exit code (`EXIT_CODES`). `entry` is the console script: it
also turns SIGTERM into a clean stop and ends the process with `os._exit`, so
no library teardown message (dd.cudd's "Still N nodes referenced") can follow
the last line.
"""

from __future__ import annotations

import functools
import json
import os
import signal
import sys
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import Any, NoReturn, TypeVar, cast

import click

from incsym import __version__
from incsym.interchange import EXPORT_FORMATS, FORMATS, GR1C_INITS
from incsym.synth.engines import DEFAULT as DEFAULT_ENGINE
from incsym.synth.engines import ENGINES
from incsym.synth.engines import help_text as engine_help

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


class Terminated(BaseException):
    """SIGTERM arrived; unwinds like Ctrl-C so temporary files are removed."""


def _one_line(text: str) -> str:
    """`text` as one line: line breaks and control characters written as escapes."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _debug() -> bool:
    return os.environ.get("INCSYM_DEBUG", "") not in ("", "0")


def report_failure(exc: BaseException) -> int:
    """Print the one `Error:` line for `exc` (after its traceback with INCSYM_DEBUG=1).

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
    click.echo(f"Error: {_one_line(message)}", err=True)
    return code


def failure_of(exc: BaseException) -> tuple[int, str]:
    """The exit code and the message (without ``Error:``) of `exc`.

    Prints the traceback first with INCSYM_DEBUG=1.
    """
    from incsym.errors import IncsymError

    if _debug():
        import traceback

        traceback.print_exception(exc, file=sys.stderr)
    if isinstance(exc, IncsymError):
        code, message = exc.exit_code, str(exc)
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


def _per_input(failures: list[tuple[int, str]], fn: Callable[[], None]) -> None:
    """Run one input of a multi-input command; record its failure and go on.

    Bad input (2), an internal error (3) and a negative answer (1) of one input
    do not stop the others; the time limit, Ctrl-C and SIGTERM stop the command.
    """
    from incsym.errors import TimeLimitReached

    try:
        fn()
    except (TimeLimitReached, BrokenPipeError, click.exceptions.Exit, click.ClickException):
        raise
    except Exception as exc:
        failures.append(failure_of(exc))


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


def _errors(fn: F) -> F:
    """Run a command: limits in force, `--timeout` applied, every failure one `Error:` line.

    `-q/--quiet` silences stdout for the whole command (the body sees `quiet`
    only if it takes it); `-v/--verbose` reaches a body that takes it.
    """
    import inspect

    takes = inspect.signature(fn).parameters

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        import contextlib

        from incsym import limits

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
                if quiet:
                    stack.enter_context(contextlib.redirect_stdout(
                        stack.enter_context(open(os.devnull, "w"))))
                return fn(*args, **kwargs)
        except (SystemExit, click.exceptions.Exit, click.ClickException):
            raise
        except BaseException as exc:  # the last line of defence
            sys.exit(report_failure(exc))

    return wrapper  # type: ignore[return-value]


# `incsym --help` lists the commands in the order of work, one section each.
SECTIONS = (
    ("Write", ("examples", "schema")),
    ("Check", ("spec", "tree", "table", "analyze")),
    ("Synthesize", ("synth", "verify")),
    ("Run", ("play", "simulate")),
    ("Compare", ("compare",)),
    ("Explain", ("explain",)),
    ("Batch", ("batch", "sweep", "bench")),
)

# Old spellings, per command: they work for one release, are not shown in any
# help, and print one `Note:` line on stderr (README, "Renamed options").
ALIASES: dict[str, dict[str, str]] = {
    "synth": {"--format": "--from"},
    "verify": {"--format": "--from"},
    "play": {"--format": "--from", "--inputs": "--trace"},
    "explain": {"--format": "--from"},
    "table": {"--format": "--from", "--limit": "--max-states"},
    "spec": {"--format": "--to"},
    "simulate": {"--trace": "--output"},
}


class _OptionClash(click.ClickException):
    """An old spelling and the new one of the same option on one command line (exit 2).

    Shown as one ``Error:`` line, without click's usage lines.
    """

    exit_code = 2


class _Command(click.Command):
    """A command that still takes its old option spellings (`ALIASES`), unlisted."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        aliases = ALIASES.get(self.name or "", {})
        out: list[str] = []
        used: dict[str, int] = {}  # old spelling -> how often it was given
        for i, arg in enumerate(args):
            if arg == "--":
                out += args[i:]
                break
            name, eq, value = arg.partition("=")
            if name in aliases:
                used[name] = used.get(name, 0) + 1
                arg = f"{aliases[name]}{eq}{value}"
            out.append(arg)
        if used:
            self._refuse_both_spellings(ctx, out, used)
        for name in used:
            click.echo(f"Note: `incsym {self.name} {name}` is now `{aliases[name]}`; the old "
                       "spelling works until the next release", err=True)
        return super().parse_args(ctx, out)

    def _refuse_both_spellings(self, ctx: click.Context, args: list[str],
                               used: dict[str, int]) -> None:
        """Refuse an old spelling given beside its new one (whatever the values).

        `args` has the old spellings already rewritten, so click's own parser
        counts every form of the new option (`--output=F`, `-o F`, `-qoF`): more
        occurrences than the old spelling's are the new spelling's.
        """
        try:
            _, _, order = self.make_parser(ctx).parse_args(args=list(args))
        except click.UsageError:
            return  # the real parse reports it
        for old, n in used.items():
            new = ALIASES[self.name or ""][old]
            param = next(p for p in self.params if new in p.opts)
            if sum(p is param for p in order) > n:
                spelled = "/".join(f"`{o}`" for o in param.opts)
                raise _OptionClash(
                    f"`incsym {self.name}` got both `{old}` and {spelled}, the old and the new "
                    f"spelling of one option; give only {spelled}")


class _Group(click.Group):
    command_class = _Command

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


def _on_sigterm(_sig: int, _frame: FrameType | None) -> None:
    raise Terminated


def _on_unraisable(info: Any) -> None:
    """`sys.unraisablehook`: a stop that Python swallowed is delivered again.

    A signal handler may run inside a finalizer, a weakref or gc callback,
    where Python prints "Exception ignored" and drops what it raised: a Ctrl-C
    or SIGTERM (seen once in 30 signalled `compare` runs) was lost there and
    the run went on to exit 0. The signal is sent to the main thread again
    10 ms later, from a timer thread (sent here, it would raise inside this
    hook), so its handler raises at the next place that can; a swallowed
    time limit is left to `limits.time_limit`'s
    repeating alarm. Nothing is printed for them; other exceptions go to the
    default hook.
    """
    import threading

    from incsym.errors import TimeLimitReached

    kind = info.exc_type
    if kind is not None and issubclass(kind, (Terminated, KeyboardInterrupt)):
        sig = signal.SIGTERM if issubclass(kind, Terminated) else signal.SIGINT
        again = threading.Timer(0.01, signal.pthread_kill,
                                (threading.main_thread().ident, sig))
        again.daemon = True
        again.start()
    elif kind is None or not issubclass(kind, TimeLimitReached):
        sys.__unraisablehook__(info)


def entry() -> NoReturn:
    """The `incsym` console script: run `main`, then end the process with its exit code."""
    global _HARD_TIMEOUT
    _HARD_TIMEOUT = True
    signal.signal(signal.SIGTERM, _on_sigterm)
    sys.unraisablehook = _on_unraisable
    code: int
    try:
        rv = main.main(prog_name="incsym", standalone_mode=False)
        code = rv if isinstance(rv, int) else 0
    except SystemExit as exc:
        if exc.code is None or isinstance(exc.code, int):
            code = exc.code or 0
        else:
            click.echo(f"Error: {_one_line(str(exc.code))}", err=True)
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


SPEC = click.argument("spec_file", metavar="SPEC.yaml", type=click.Path(dir_okay=False))
ANY_SPEC = click.argument("spec_file", metavar="SPEC", type=click.Path(dir_okay=False))
BASELINE = click.option("--baseline", is_flag=True,
                        help="Perception exposes only exact (ground) symbols.")
FORMAT = click.option("--from", "fmt", type=click.Choice(FORMATS),
                      help="Read SPEC as this format (default: from the extension: .yaml, "
                      ".spc (gr1c), .slugsin, .structuredslugs).")
QUIET = click.option("-q", "--quiet", is_flag=True,
                     help="Print nothing on stdout (files are still written; a failure still "
                     "prints its Error: line and exit code).")


def _verbose(text: str = "More detail (the same output where this command has no more "
             "to say).") -> Callable[[F], F]:
    return click.option("-v", "--verbose", is_flag=True, help=text)


VERBOSE = _verbose()
GR1C_INIT = click.option("--gr1c-init", type=click.Choice(GR1C_INITS, case_sensitive=False),
                         metavar="|".join(GR1C_INITS),
                         help="gr1c's initial condition, as gr1c -n: ALL_ENV_EXIST_SYS_INIT "
                         "(gr1c's default) or ALL_INIT (gr1c files only).")


NO_CACHE = click.option("--no-cache", "no_cache", is_flag=True,
                        help="Synthesize the controller even if incsym's cache holds it, and "
                        "do not store it (cache: $INCSYM_CACHE_DIR, else "
                        "$XDG_CACHE_HOME/incsym or ~/.cache/incsym).")
JOBS = click.option("--jobs", "-j", type=click.IntRange(1), default=None, metavar="N",
                    help="Worker processes for the trials (default: all cores; runs of "
                    "fewer than 1000 trials use one). Results do not depend on N.")
TIMEOUT = click.option("--timeout", type=click.FloatRange(0, min_open=True), metavar="SECONDS",
                       help="Stop after this many seconds of the whole command: exit 124, "
                       "nothing written, earlier outputs unchanged.")


def _jobs(jobs: int | None) -> int:
    from incsym.sim.simulate import available_cores

    return available_cores() if jobs is None else jobs


def _variant(baseline: bool) -> Any:
    return "baseline" if baseline else "incremental"


def _load(spec_file: str, baseline: bool, fmt: str | None = None,
          gr1c_init: str | None = None) -> Any:
    """The GR1Spec of any spec file (YAML, gr1c, slugsin, structured slugs)."""
    from incsym.interchange import load_gr1

    return load_gr1(spec_file, _variant(baseline), fmt, gr1c_init)


def command_line(name: str, *args: str, baseline: bool = False, fmt: str | None = None,
                 gr1c_init: str | None = None, out_dir: str | None = None) -> str:
    """An `incsym` command line to print as advice: it runs as printed (paths quoted).

    Carries the options that decide which game is meant (--baseline, --from,
    --gr1c-init) and --out when it is not the default folder.
    """
    import shlex

    words = ["incsym", name, *args]
    if baseline:
        words.append("--baseline")
    if fmt:
        words += ["--from", fmt]
    if gr1c_init:
        words += ["--gr1c-init", gr1c_init.upper()]
    if out_dir is not None and Path(out_dir) != Path(DEFAULT_OUT):
        words += ["--out", out_dir]
    return shlex.join(words)


DEFAULT_OUT = "incsym-out"
AGAIN = "run `incsym synth` again"  # the library's advice, made concrete by `_advise_synth`


class _advise_synth:
    """Turn a saved file's "run `incsym synth` again" into the command that remakes it.

    `command` is the full `incsym synth` line (`command_line`), with the --out
    folder that holds the file.
    """

    def __init__(self, command: str) -> None:
        self.command = command

    def __enter__(self) -> None:
        return None

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 _tb: Any) -> None:
        from incsym.errors import IncsymError

        if isinstance(exc, IncsymError) and AGAIN in str(exc):
            new = type(exc)(str(exc).replace(AGAIN, f"run `{self.command}` again"))
            raise new from None


def _write_or_print(text: str, output: str | None) -> None:
    """Print `text`, or write it to `output` (atomically) and say so."""
    if output is None:
        click.echo(text, nl=False)
        return
    from incsym.atomic import atomic_write_text

    atomic_write_text(Path(output), text)
    click.echo(f"wrote {output}")


@main.command()
@click.argument("spec_files", nargs=-1, required=True, metavar="SPEC...",
                type=click.Path(dir_okay=False))
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--engine", type=click.Choice(list(ENGINES)), default=DEFAULT_ENGINE,
              show_default=True, help=engine_help())
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="incsym-out",
              show_default=True, help="Directory for the saved controller.")
@click.option("--json", "as_json", is_flag=True, help="Print the report(s) as JSON.")
@click.option("--mealy", "mealy_file", type=click.Path(dir_okay=False), metavar="FILE.dot",
              help="Also enumerate the controller as an explicit Mealy machine (DOT); only "
              "for small controllers (one spec).")
@click.option("--max-states", type=click.IntRange(1), default=500, show_default=True,
              help="Refuse --mealy beyond this many machine states.")
@click.option("--verify/--no-verify", "do_verify", default=True, show_default=True,
              help="Check the controller (or, for an unrealizable spec, the environment's "
              "counter-strategy) independently after synthesis (incsym verify [--counter]).")
@click.option("--cross-check", is_flag=True,
              help="Also decide realizability with tulip and with gr1py (explicit-state: "
              "small specs only) and fail on any disagreement.")
@QUIET
@VERBOSE
@TIMEOUT
@_errors
def synth(spec_files: tuple[str, ...], baseline: bool, fmt: str | None,
          gr1c_init: str | None, engine: str, out_dir: str, as_json: bool,
          mealy_file: str | None, max_states: int, do_verify: bool, cross_check: bool) -> None:
    """Synthesize a controller for each SPEC and save it.

    SPEC is an incsym YAML spec, a gr1c file (.spc) or a slugs file (.slugsin,
    .structuredslugs), each read with its own tool's semantics. The controller
    is saved in --out as NAME.VARIANT.controller.json and .controller.bdd.json,
    published together. For an unrealizable spec, synth computes the
    environment's counter-strategy, checks it independently and saves it
    beside the controller's place. Every SPEC is processed; the exit code is
    the worst outcome: 0 if every spec is realizable (and verified), 1 if one
    is unrealizable, vacuous, fails verification or the solvers disagree, 2 on
    bad input, 3 on an internal error; 124 at --timeout stops at once.

    \b
    Examples:
      incsym synth specs/stop_sign.yaml
      incsym synth specs/traffic_light.yaml specs/yield_sign.yaml --out ctl
      incsym synth specs/work_zone.yaml --cross-check --timeout 300
      incsym synth arbiter4.spc                       # gr1c's semantics
      incsym synth trivial_partwin.spc --gr1c-init ALL_INIT
      incsym synth water_reservoir.structuredslugs --mealy water.dot
      incsym synth spec.txt --from gr1c                # another extension
    """
    if mealy_file and len(spec_files) != 1:
        raise click.UsageError("--mealy takes exactly one SPEC.yaml")
    if mealy_file and not mealy_file.endswith(".dot"):
        raise click.UsageError("--mealy writes DOT: give a FILE.dot (render it with "
                               "graphviz, e.g. dot -Tsvg FILE.dot -o FILE.svg)")
    if cross_check and not ENGINES[engine].controllers:
        raise click.UsageError(f"--cross-check compares the other solvers against a "
                               f"controller engine; drop --engine {engine}")
    reports: list[Any] = []
    failures: list[tuple[int, str]] = []  # printed last, one Error line each
    try:
        for spec_file in spec_files:
            before = len(reports)
            _per_input(failures, functools.partial(
                _synth_one, spec_file, baseline, fmt, gr1c_init, engine, Path(out_dir),
                as_json, mealy_file, max_states, do_verify, cross_check,
                len(spec_files) > 1 and any(not isinstance(r, dict) for r in reports), reports,
                failures))
            if len(reports) == before:  # refused before a report: its error, in its place
                code, message = failures[-1]
                reports.append({"file": spec_file, "error": message, "exit_code": code})
    except BaseException:
        for _, message in failures:
            click.echo(f"Error: {_one_line(message)}", err=True)
        raise
    if as_json:
        payload = [r if isinstance(r, dict) else r.to_json() for r in reports]
        if len(spec_files) > 1:
            click.echo(json.dumps(payload, indent=2))
        elif not isinstance(reports[0], dict):  # one spec refused: only its Error line
            click.echo(json.dumps(payload[0], indent=2))
    for _, message in failures:
        click.echo(f"Error: {_one_line(message)}", err=True)
    if failures:
        sys.exit(worst([code for code, _ in failures]))


def _synth_one(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
               engine: str, out_dir: Path, as_json: bool, mealy_file: str | None,
               max_states: int, do_verify: bool, cross_check: bool, blank_line: bool,
               reports: list[Any], failures: list[tuple[int, str]]) -> None:
    """Synthesize one spec of `incsym synth`; record its failure instead of printing it."""
    from incsym.errors import IncsymError
    from incsym.synth.run import run_synth

    variant = _variant(baseline)
    if cross_check:
        bits = _load(spec_file, baseline, fmt, gr1c_init).bits()
        if bits > 10:
            click.echo(f"Warning: {spec_file}: {bits} state bits; gr1py is explicit-state "
                       "and may take minutes (11 bits took about 260 s here)", err=True)
    rep = run_synth(spec_file, variant, engine, out_dir, do_verify, cross_check, fmt=fmt,
                    gr1c_init=gr1c_init)
    reports.append(rep)
    if not as_json:
        if blank_line:
            click.echo("")
        click.echo(_summary(spec_file, rep, command_line(
            "verify", spec_file, "--counter", baseline=baseline, fmt=fmt, gr1c_init=gr1c_init,
            out_dir=str(out_dir))), nl=False)
    if rep.disagreement:
        assert rep.cross_check is not None
        votes = ", ".join(f"{k}={'realizable' if v else 'unrealizable'}"
                          for k, v in rep.cross_check.items())
        failures.append((1, f"{spec_file}: the solvers disagree on realizability: {votes}; "
                            "please report this spec"))
    elif not rep.realizable:
        if ENGINES[rep.engine].controllers:
            from incsym.atomic import atomic_write_text
            from incsym.explain.core import explain, format_explanation, trace_yaml

            checked = rep.certified is True
            rep.explanation = explain(rep.gr1, rep.certificate, checked=checked)
            cp = rep.explanation.counter_play
            if cp is not None:
                path = out_dir / f"{rep.gr1.name}.{rep.gr1.variant}.counterplay.yaml"
                atomic_write_text(path, trace_yaml(rep.gr1, cp, checked))
            if not as_json:
                click.echo(format_explanation(rep.gr1, rep.explanation), nl=False)
                if cp is not None:
                    click.echo(f"wrote {path}")
        if rep.certified is False:
            head, _, table = rep.certificate_message.partition("\n")
            if not as_json and table:
                click.echo(table, nl=not table.endswith("\n"))
            failures.append((1, f"{spec_file}: the environment's counter-strategy fails its "
                                f"independent check: {head}"))
        failures.append((1, f"{spec_file}: unrealizable ({rep.gr1.variant}): no controller "
                            "meets the guarantees against every admissible environment"))
    elif rep.vacuous:
        first = next(f for f in rep.findings if f.severity == "error")
        failures.append((1, f"{spec_file}: realizable only vacuously: {first.message}"))
    elif rep.verified is False:
        head, _, table = rep.verify_message.partition("\n")
        if not as_json and table:
            click.echo(f"counterexample  {head}")
            click.echo(table, nl=not table.endswith("\n"))
        failures.append((1, f"{spec_file}: the synthesized controller fails verification: "
                            f"{head}"))
    elif mealy_file:
        from incsym.atomic import atomic_write_text
        from incsym.synth.mealy import MealyTooLarge, enumerate_mealy, mealy_dot

        if rep.controller is None:
            raise IncsymError(f"--mealy needs a controller; the {rep.engine} engine "
                              "decides realizability only")
        try:
            machine = enumerate_mealy(rep.controller, max_states)
        except MealyTooLarge as exc:
            raise IncsymError(str(exc)) from None
        atomic_write_text(Path(mealy_file), mealy_dot(rep.controller, machine))
        if not as_json:
            empty = ("  (no initial state, so no play: the spec is realizable without one)"
                     if not machine.initial else "")
            click.echo(f"mealy       {len(machine.states)} states, "
                       f"{len(machine.edges)} transitions -> {mealy_file}{empty}")


def _summary(spec_file: str, rep: Any, verify_counter: str) -> str:
    g = rep.gr1
    s = g.settings
    semantics = f"moore={s.moore} plus_one={s.plus_one} qinit={s.qinit}"
    if g.init_rule == "gr1c":
        semantics = f"gr1c, ALL_ENV_EXIST_SYS_INIT ({semantics})"
    elif g.init_rule == "gr1c_all_init":
        semantics = (f"gr1c, ALL_INIT (every state of ENVINIT & SYSINIT winning; "
                     f"moore={s.moore} plus_one={s.plus_one})")
    elif g.source_format != "yaml":
        semantics = f"slugs ({semantics})"
    envs = [g.label(v) for v in g.env_vars]
    syss = [g.label(v) for v in g.sys_vars if not g.variables[v].aux]
    aux = len(g.sys_vars) - len(syss)
    lines = [
        f"spec        {g.name} ({g.variant})  {spec_file}",
        f"variables   env {len(envs)}: {', '.join(envs)}",
        f"            sys {len(syss)}: {', '.join(syss)}"
        + (f"  (+{aux} monitor{'s' if aux > 1 else ''} of liveness over next values)"
           if aux else ""),
        f"bits        {g.bits()}   formulas {len(g.formulas)}",
        f"semantics   {semantics}",
        f"engine      {rep.engine}",
        f"realizable  {'yes' if rep.realizable else 'no'}",
    ]
    if rep.strategy_nodes is not None:
        lines.append(f"strategy    {rep.strategy_nodes} BDD nodes")
    if rep.cross_check is not None:
        votes = "  ".join(f"{k} {'yes' if v else 'no'}" for k, v in rep.cross_check.items())
        lines.append(f"cross-check {votes}" + ("  DISAGREE" if rep.disagreement else
                                               "  (agree)")
                     + (f"  ({rep.cross_check_note})" if rep.cross_check_note else ""))
    if rep.verified is not None:
        lines.append(f"verified    {'yes' if rep.verified else 'NO'} (independent check of "
                     "init, safety, dead ends, liveness)")
    if rep.certified is not None:
        ran = ", ".join(c.replace("_", " ").replace("env moves", "moves")
                        for c in rep.certificate_checks)
        note = f"; {rep.certificate_check_note}" if rep.certificate_check_note else ""
        lines.append(f"certified   {'yes' if rep.certified else 'NO'} (independent check of the "
                     f"environment's counter-strategy: {ran}{note})")
    elif rep.certificate is not None:
        lines.append(f"certified   not checked (--no-verify; `{verify_counter}` checks the "
                     "saved counter-strategy)")
    elif rep.certificate_note:
        lines.append(f"certified   no certificate: {rep.certificate_note}")
    lines += [f"vacuity     {f}" for f in rep.findings]
    if ENGINES[rep.engine].controllers and not rep.findings:
        lines.append("vacuity     no findings")
    lines.append("time        " + "  ".join(f"{k} {v:.3f}s" for k, v in rep.timings.items()))
    if rep.saved:
        lines.append(f"saved       {rep.saved}")
    if rep.certificate_saved:
        lines.append(f"saved       {rep.certificate_saved}")
    return "\n".join(lines) + "\n"


@main.command()
@ANY_SPEC
@BASELINE
@click.option("--to", "to_fmt", type=click.Choice(["text", "json", *EXPORT_FORMATS]),
              default="text", show_default=True,
              help="text and json: incsym's GR(1) spec with the origin of every formula; "
              "slugsin and gr1c: the same game for the native solver.")
@click.option("--json", "as_json", is_flag=True, help="The same as --to json.")
@FORMAT
@GR1C_INIT
@click.option("-o", "--output", type=click.Path(dir_okay=False), metavar="FILE",
              help="Write to FILE instead of printing.")
@QUIET
@VERBOSE
@_errors
def spec(spec_file: str, baseline: bool, to_fmt: str, as_json: bool, fmt: str | None,
         gr1c_init: str | None, output: str | None) -> None:
    """Print the emitted GR(1) spec of SPEC with the origin of each formula.

    With --to slugsin or gr1c, write the spec for slugs or gr1c instead:
    integers bit-blasted as slugs does, or shifted to gr1c's [0,n] domains.

    \b
    Examples:
      incsym spec specs/stop_sign.yaml
      incsym spec specs/stop_sign.yaml --json
      incsym spec specs/stop_sign.yaml --to slugsin -o stop_sign.slugsin
      incsym spec specs/stop_sign.yaml --to gr1c -o stop_sign.spc
      incsym spec arbiter4.spc --to slugsin
    """
    from incsym.translate.tulip_out import to_json, to_text

    if as_json and to_fmt not in ("text", "json"):
        raise click.UsageError(f"--json prints incsym's JSON; drop --to {to_fmt} or --json")
    to_fmt = "json" if as_json else to_fmt
    gr1 = _load(spec_file, baseline, fmt, gr1c_init)
    if to_fmt in EXPORT_FORMATS:
        from incsym.interchange import export

        text = export(gr1, to_fmt)
    else:
        text = to_text(gr1) if to_fmt == "text" else to_json(gr1)
    _write_or_print(text, output)


@main.command()
@SPEC
@click.option("-o", "--output", type=click.Path(dir_okay=False), metavar="FILE",
              help="Write .dot, .svg or .png instead of printing DOT.")
@click.option("--probabilities", "scenario_file", type=click.Path(dir_okay=False),
              metavar="SC.yaml", help="Annotate nodes with P(node) from a scenario's ground "
              "truth (total probability over the leaves).")
@click.option("--layout", type=click.Choice(["auto", "dot", "tidy"]), default="auto",
              show_default=True, help="How .svg/.png are laid out: graphviz dot, incsym's "
              "own tidy layout (matplotlib), or auto: dot when it is installed, else tidy.")
@QUIET
@VERBOSE
@_errors
def tree(spec_file: str, output: str | None, scenario_file: str | None, layout: str) -> None:
    """Draw the refinement tree(s) of SPEC.yaml.

    Nodes are labelled with their YAML symbols; leaves are ellipses (DOT) or
    shaded boxes (tidy), level names stand beside each depth.

    \b
    Examples:
      incsym tree specs/stop_sign.yaml                    # DOT on stdout
      incsym tree specs/traffic_signs.yaml -o tree.svg
      incsym tree specs/yield_sign.yaml --probabilities scenarios/yield_sign.yaml -o yield.png
      incsym tree specs/traffic_signs.yaml -o tree.png --layout tidy
    """
    from incsym.model import load_spec
    from incsym.render import scenario_probabilities, tree_dot, write_tree

    sp = load_spec(spec_file)
    probs = scenario_probabilities(sp, scenario_file) if scenario_file else None
    if output is None:
        click.echo(tree_dot(sp, probs), nl=False)
    else:
        used = write_tree(sp, Path(output), probs, cast(Any, layout))
        how = "" if output.lower().endswith(".dot") else f" ({used} layout)"
        click.echo(f"wrote {output}{how}")


@main.command()
@ANY_SPEC
@click.option("--trace", "inputs", required=True, type=click.Path(dir_okay=False),
              metavar="TRACE.yaml", help="The perception trace to play: perceptions, one "
              "step each.")
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--controller", "ctrl_file", type=click.Path(dir_okay=False),
              help="A controller saved by `incsym synth` (else synthesize now).")
@click.option("--json", "as_json", is_flag=True, help="Print the steps as JSON, and the "
              "violation that stopped the play (null if none).")
@NO_CACHE
@QUIET
@VERBOSE
@_errors
def play(spec_file: str, inputs: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
         ctrl_file: str | None, as_json: bool, no_cache: bool) -> None:
    """Run the controller of SPEC over the perceptions in TRACE.yaml.

    A step maps each object slot to node@cell (YAML specs) or each
    environment variable to its value (gr1c and slugs files, e.g. {x: true});
    an omitted slot is none, an omitted Boolean false, an omitted integer the
    low end of its range.

    \b
    Examples:
      incsym play specs/stop_sign.yaml --trace specs/traces/stop_sign_approach.yaml
      incsym play specs/stop_sign.yaml --baseline --trace specs/traces/stop_sign_baseline.yaml
      incsym play trivial_2var.spc --trace steps.yaml --json
    """
    from incsym.errors import UnrealizableError
    from incsym.play.trace import format_steps, load_trace, play_json, play_steps
    from incsym.synth.controller import Controller
    from incsym.synth.run import checked_controller

    gr1 = _load(spec_file, baseline, fmt, gr1c_init)
    trace = load_trace(Path(inputs), gr1)
    try:
        if ctrl_file:
            with _advise_synth(command_line("synth", spec_file, baseline=baseline, fmt=fmt,
                                            gr1c_init=gr1c_init,
                                            out_dir=str(Path(ctrl_file).parent))):
                ctrl = Controller.load(Path(ctrl_file), gr1)
        else:
            ctrl = checked_controller(gr1, spec_file, cache=not no_cache)
    except UnrealizableError as exc:
        why = command_line("explain", spec_file, baseline=baseline, fmt=fmt,
                           gr1c_init=gr1c_init)
        raise UnrealizableError(f"{exc}: there is no controller to play; `{why}` says "
                                "why") from None
    steps, failure = play_steps(ctrl, trace)
    if as_json:  # the steps played, also those before a violation, and the violation
        click.echo(json.dumps(play_json(gr1, steps, failure, file=spec_file,
                                        variant=gr1.variant, trace=inputs,
                                        controller=ctrl_file), indent=2))
    elif steps:
        click.echo(format_steps(gr1, steps), nl=False)
    if failure is not None:
        raise failure.error


@main.command()
@click.argument("spec_files", nargs=-1, required=True, metavar="SPEC...",
                type=click.Path(dir_okay=False))
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--counter", is_flag=True,
              help="Check the environment's counter-strategy that `incsym synth` saved for an "
              "unrealizable SPEC, instead of a controller.")
@click.option("--controller", "ctrl_file", type=click.Path(dir_okay=False),
              help="The saved file to check (default: the one in --out; one SPEC only).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=DEFAULT_OUT,
              show_default=True, help="Where `incsym synth` saved controllers.")
@click.option("--json", "as_json", is_flag=True, help="Print the checks as JSON (a list for "
              "several SPECs).")
@QUIET
@VERBOSE
@_errors
def verify(spec_files: tuple[str, ...], baseline: bool, fmt: str | None,
           gr1c_init: str | None, counter: bool, ctrl_file: str | None, out_dir: str,
           as_json: bool) -> None:
    """Check a saved controller against each SPEC, independently of the solver.

    Checks the initial answers, every reachable step against the safety
    guarantees, dead ends, and liveness (no fair cycle avoids a goal). With
    --counter, checks instead that the saved counter-strategy defeats every
    controller: from its initial choices, against every system answer, the
    environment keeps its assumptions and forces a broken guarantee or a play
    that meets every environment goal and misses a system goal for ever.
    Every SPEC is checked; the exit code is the worst outcome: 0 verified, 1
    with a counterexample, 2 bad input, 3 internal error.

    \b
    Examples:
      incsym verify specs/stop_sign.yaml
      incsym verify specs/traffic_light.yaml specs/yield_sign.yaml --out ctl
      incsym verify specs/unrealizable/stop_sign_contradiction.yaml --counter
      incsym verify trivial_un.spc --counter --out results --json
    """
    if ctrl_file and len(spec_files) != 1:
        raise click.UsageError("--controller names the file of one SPEC; give one SPEC")
    failures: list[tuple[int, str]] = []
    printed = False
    results: list[dict[str, Any]] = []
    for spec_file in spec_files:
        out = _Captured()
        before = len(failures)
        _per_input(failures, functools.partial(
            _verify_one, spec_file, baseline, fmt, gr1c_init, counter, ctrl_file, out_dir,
            failures, out))
        if out.json is not None:
            results.append(out.json)
        elif len(failures) > before:
            results.append({"file": spec_file, "error": failures[-1][1],
                            "exit_code": failures[-1][0]})
        if out.lines and not as_json:
            click.echo("\n" * printed + "\n".join(out.lines))
            printed = True
    if as_json and (len(spec_files) > 1 or "error" not in results[0]):
        click.echo(json.dumps(results if len(spec_files) > 1 else results[0], indent=2))
    for _, message in failures:
        click.echo(f"Error: {_one_line(message)}", err=True)
    if failures:
        sys.exit(worst([code for code, _ in failures]))


class _Captured:
    """The lines one input of a multi-input command prints (shown after it, then a blank)."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.json: dict[str, Any] | None = None  # the input's report for --json

    def __call__(self, text: str) -> None:
        self.lines += text.rstrip("\n").split("\n")


def _verify_one(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
                counter: bool, ctrl_file: str | None, out_dir: str,
                failures: list[tuple[int, str]], echo: _Captured) -> None:
    from incsym.errors import ControllerFileError
    from incsym.synth.controller import Controller
    from incsym.synth.run import controller_path
    from incsym.verify.check import format_counterexample
    from incsym.verify.check import verify as verify_controller

    gr1 = _load(spec_file, baseline, fmt, gr1c_init)
    synth = command_line("synth", spec_file, baseline=baseline, fmt=fmt, gr1c_init=gr1c_init,
                         out_dir=str(Path(ctrl_file).parent) if ctrl_file else out_dir)
    if counter:
        _verify_counter(gr1, spec_file, ctrl_file, out_dir, synth, failures, echo)
        return
    path = Path(ctrl_file) if ctrl_file else controller_path(Path(out_dir), gr1)
    if not path.exists():
        from incsym.certify.store import counter_path

        if not ctrl_file and counter_path(Path(out_dir), gr1).exists():
            # synth found the spec unrealizable and saved a counter-strategy instead
            check = command_line("verify", spec_file, "--counter", baseline=baseline, fmt=fmt,
                                 gr1c_init=gr1c_init, out_dir=out_dir)
            raise ControllerFileError(
                f"{path}: no such controller: the spec is unrealizable ({gr1.variant}) and "
                f"{counter_path(Path(out_dir), gr1)} holds the environment's counter-strategy; "
                f"check it with `{check}`")
        raise ControllerFileError(f"{path}: no such controller; run `{synth}` first")
    with _advise_synth(synth):
        ctrl = Controller.load(path, gr1)
    rep = verify_controller(ctrl)
    cex = rep.counterexample
    echo.json = {"file": spec_file, "variant": gr1.variant, "controller": str(path),
                 "checks": rep.checks, "reachable_states": rep.reachable_states,
                 "seconds": round(rep.seconds, 6), "verified": cex is None,
                 "counterexample": None if cex is None else {"kind": cex.kind,
                                                              "message": cex.message}}
    for name, ok in rep.checks.items():
        echo(f"{name:<16}{'ok' if ok else 'FAILED'}")
    echo(f"reachable       {rep.reachable_states} closed-loop states")
    echo(f"time            {rep.seconds:.3f}s")
    if rep.counterexample is not None:
        echo(f"counterexample  {rep.counterexample.kind}: {rep.counterexample.message}")
        echo(format_counterexample(ctrl, rep.counterexample))
        failures.append((1, f"{path}: the controller does not satisfy {spec_file}"))
        return
    echo(f"verified        {path} satisfies {spec_file} ({gr1.variant})")


def _verify_counter(gr1: Any, spec_file: str, ctrl_file: str | None, out_dir: str,
                    synth: str, failures: list[tuple[int, str]], echo: _Captured) -> None:
    from incsym.certify.store import CertificateFileError, counter_path, load
    from incsym.verify.counter import check_counter, format_failure

    path = Path(ctrl_file) if ctrl_file else counter_path(Path(out_dir), gr1)
    if not path.exists():
        raise CertificateFileError(f"{path}: no such counter-strategy; run `{synth}` first "
                                   "(it saves one for an unrealizable spec)")
    with _advise_synth(synth):
        cert = load(path, gr1)
    rep = check_counter(cert.game, cert.init, cert.move, cert.update, list(cert.memory),
                        cert.empty_init)
    echo.json = {"file": spec_file, "variant": gr1.variant, "counterstrategy": str(path),
                 "checks": rep.checks, "note": rep.note or None,
                 "reachable_states": rep.reachable_states, "seconds": round(rep.seconds, 6),
                 "certified": rep.failure is None}
    for name, ok in rep.checks.items():
        echo(f"{name:<16}{'ok' if ok else 'FAILED'}")
    if rep.note:
        echo(f"note            {rep.note}")
    echo(f"reachable       {rep.reachable_states} closed-loop states")
    echo(f"time            {rep.seconds:.3f}s")
    if rep.failure is not None:
        echo(f"counterexample  {format_failure(gr1, rep.failure)}")
        failures.append((1, f"{path}: the counter-strategy does not defeat every controller "
                            f"of {spec_file}"))
        return
    echo(f"certified       {path}: {spec_file} is unrealizable ({gr1.variant})")


@main.command()
@ANY_SPEC
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--against", "against", type=click.Path(dir_okay=False), metavar="SPEC2",
              help="Play the counter-strategy against the controller of SPEC2 (a realizable "
              "spec with the same variables, read with the same --baseline, --from and "
              "--gr1c-init) instead of a weakened spec's.")
@click.option("--controller", "ctrl_file", type=click.Path(dir_okay=False),
              help="With --against: SPEC2's controller saved by `incsym synth` (else "
              "synthesize it now).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=DEFAULT_OUT,
              show_default=True, help="Where to write the counter-play trace.")
@click.option("--json", "as_json", is_flag=True, help="Print the core and the counter-play "
              "as JSON (as synth --json does under `explanation`).")
@QUIET
@VERBOSE
@TIMEOUT
@_errors
def explain(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
            against: str | None, ctrl_file: str | None, out_dir: str, as_json: bool) -> None:
    """Say why SPEC is unrealizable: a minimal core and a counter-play.

    The core is the smallest set of named guarantees that is still
    unrealizable (each with its file:line); the counter-play is a play of the
    environment's certified counter-strategy (checked as `incsym verify
    --counter` does) against the controller of the spec without one core
    member, or of SPEC2 (--against; read with the same --baseline, --from
    and --gr1c-init as SPEC), written as an `incsym play` trace. For a
    realizable spec, the vacuity findings. Exit 1 unrealizable (explained),
    0 realizable, 2 bad input, 124 at --timeout.

    \b
    Examples:
      incsym explain specs/unrealizable/stop_sign_contradiction.yaml
      incsym explain specs/unrealizable/stop_sign_contradiction.yaml --against specs/stop_sign.yaml
      incsym explain trivial_un.spc
      incsym explain big.yaml --out why --timeout 120
      incsym explain specs/unrealizable/stop_sign_contradiction.yaml --json
    """
    from incsym.atomic import atomic_write_text, check_writable
    from incsym.explain.core import explain as explain_spec
    from incsym.explain.core import explanation_json, format_explanation, opponent, trace_yaml
    from incsym.synth.controller import synthesize
    from incsym.synth.run import certified
    from incsym.synth.vacuity import reported
    from incsym.verify.counter import format_failure

    if ctrl_file and not against:
        raise click.UsageError("--controller goes with --against SPEC2 (the spec it was "
                               "synthesized for)")
    gr1 = _load(spec_file, baseline, fmt, gr1c_init)
    check_writable(Path(out_dir))
    res = synthesize(gr1)
    if res.controller is not None:
        findings = reported(res.game, res.controller)
        if as_json:
            click.echo(json.dumps({"file": spec_file, "variant": gr1.variant, "realizable": True,
                                   "findings": [{"severity": f.severity, "kind": f.kind,
                                                 "message": f.message} for f in findings]},
                                  indent=2))
        else:
            click.echo(f"{spec_file} is realizable ({gr1.variant}); nothing to explain")
            for f in findings:
                click.echo(f"vacuity     {f}")
        if any(f.severity == "error" for f in findings):
            sys.exit(1)
        return
    rival = None
    if against:  # SPEC2 is read as SPEC is: the same --baseline, --from and --gr1c-init
        with _advise_synth(command_line("synth", against, baseline=baseline, fmt=fmt,
                                        gr1c_init=gr1c_init,
                                        out_dir=str(Path(ctrl_file).parent) if ctrl_file
                                        else None)):
            rival = opponent(gr1, _load(against, baseline, fmt, gr1c_init), against, ctrl_file)
    cs, crep, note = certified(gr1)
    if crep is not None and crep.failure is not None:
        click.echo(f"Error: {spec_file}: the counter-strategy fails its independent check: "
                   f"{format_failure(gr1, crep.failure)}", err=True, nl=False)
        sys.exit(1)
    del note  # no certificate: explain_spec says why in its note
    ex = explain_spec(gr1, cs, rival, against or "")
    path = Path(out_dir) / f"{gr1.name}.{gr1.variant}.counterplay.yaml"
    if ex.counter_play is not None:
        atomic_write_text(path, trace_yaml(gr1, ex.counter_play))
    if as_json:
        click.echo(json.dumps({"file": spec_file, "variant": gr1.variant, "realizable": False,
                               **explanation_json(ex), "certified": crep is not None,
                               "counterplay_file": str(path) if ex.counter_play else None},
                              indent=2))
    else:
        click.echo(format_explanation(gr1, ex), nl=False)
        if crep is not None:
            click.echo(f"certified: the counter-strategy passed its independent check "
                       f"({crep.reachable_states} closed-loop states, {crep.seconds:.3f}s)")
        if ex.counter_play is not None:
            click.echo(f"wrote {path}")
    click.echo(f"Error: {spec_file}: unrealizable ({gr1.variant})", err=True)
    sys.exit(1)


PROCESSES = click.option("--jobs", "-j", type=click.IntRange(1), metavar="N",
                         help="Processes to run at once (default: every core this process "
                         "may use). Results do not depend on N.")


@main.command()
@click.argument("paths", nargs=-1, type=click.Path(), metavar="[PATH ...]")
@PROCESSES
@click.option("--junit", "junit_file", type=click.Path(dir_okay=False), metavar="FILE",
              help="Write JUnit XML: one testcase per item and variant, the reason in each "
              "failure.")
@click.option("--json", "json_file", type=click.Path(dir_okay=False, allow_dash=True),
              metavar="FILE", help="Write the results as JSON to FILE (- prints them instead "
              "of the table).")
@click.option("--timeout", "item_timeout", type=click.FloatRange(0, min_open=True),
              metavar="SECONDS", help="Stop an item that runs longer than this; it fails, "
              "the others go on.")
@NO_CACHE
@QUIET
@_verbose("Show each failure's detail (minimal core, counterexample table) and the skipped "
          "files.")
@_errors
def batch(paths: tuple[str, ...], jobs: int | None, junit_file: str | None,
          json_file: str | None, item_timeout: float | None, quiet: bool,
          verbose: bool, no_cache: bool) -> None:
    """Check every spec and scenario under PATH against its expectations.

    PATH is a spec, a scenario or a folder (searched recursively; files are
    told apart by content: a spec has trees:, a scenario spec: and
    ground_truth:; traces and other YAML are skipped). With no PATH: ./specs
    and ./scenarios when present, else the shipped examples. A spec is
    expected realizable, non-vacuous and verified in both variants, unless it
    says `expect: unrealizable` or lies under a folder named unrealizable. A
    scenario's controllers must be realizable and verified, and its comparison
    (with its own trials and seed) must meet its `expect:` thresholds
    (min_mean_s, max_mean_s, min_paired_difference, max_count, min_count).

    Items run in parallel, each in its own process: a crash or --timeout
    fails that item only. A line per finished item goes to stderr, the table
    to stdout. Exit 0 when every item met its expectations, 1 when some did
    not, 2 on bad invocation, 3 when an item hit an internal error (a bug).

    \b
    Examples:
      incsym batch
      incsym batch rulebook/ --jobs 4 --junit report.xml --timeout 600
      incsym batch specs/stop_sign.yaml scenarios/yield_sign.yaml -v
      incsym batch --json - -q > batch.json
    """
    import time

    from incsym.atomic import atomic_write_text, check_writable
    from incsym.batch import (
        batch_json,
        default_paths,
        discover,
        failure_summary,
        junit_xml,
        progress_line,
        run_items,
        table,
    )

    roots = [Path(p) for p in paths] or default_paths()
    for f in (junit_file, json_file):
        if f and f != "-":
            check_writable(Path(f).parent if str(Path(f).parent) else Path("."))
            if Path(f).is_dir():
                raise click.UsageError(f"{f}: is a folder; give a file name")
    items, skipped = discover(roots)
    if not items:
        raise click.UsageError(f"no specs or scenarios under {', '.join(map(str, roots))}")
    to_stdout = json_file == "-"
    if verbose and not quiet:
        for sk in skipped:
            click.echo(f"skipped {sk.shown}: {sk.why}", err=True)
    done = 0

    def on_done(r: Any) -> None:
        nonlocal done
        done += 1
        if not quiet:
            click.echo(progress_line(done, len(items), r), err=True)

    t0 = time.perf_counter()
    results = run_items(items, _jobs(jobs), item_timeout, on_done, cache=not no_cache)
    seconds = time.perf_counter() - t0
    if junit_file:
        atomic_write_text(Path(junit_file), junit_xml(results, seconds))
    if json_file:
        text = batch_json(results, skipped, seconds)
        if to_stdout:
            click.echo(text, nl=False)
        else:
            atomic_write_text(Path(json_file), text)
    if not quiet and not to_stdout:
        click.echo(table(results, verbose), nl=False)
        for f in (junit_file, json_file):
            if f:
                click.echo(f"wrote {f}")
    bugs = [r for r in results if any(c.got == "internal error" for c in r.cases)]
    if bugs:
        click.echo(f"Error: internal error in {len(bugs)} of {len(results)} items ("
                   f"{', '.join(r.item.shown for r in bugs[:5])}); this is a bug in incsym "
                   f"{__version__}: please report it with the files (-v shows the traceback)",
                   err=True)
        sys.exit(3)
    if not all(r.ok for r in results):
        click.echo(f"Error: {_one_line(failure_summary(results))}", err=True)
        sys.exit(1)


@main.command()
@ANY_SPEC
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--json", "as_json", is_flag=True, help="Print the rows as JSON.")
@click.option("--max-states", "limit", type=click.IntRange(1), default=2000, show_default=True,
              metavar="N", help="Refuse more reachable perceptions (knowledge states, one row "
              "each) than N.")
@QUIET
@VERBOSE
@_errors
def table(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
          as_json: bool, limit: int) -> None:
    """The actions that keep a win possible at each reachable knowledge state.

    The most permissive safe choice (not the one the strategy picks): for each
    reachable perception, the actions allowed in every context that reaches it,
    and those allowed only in some contexts. For a gr1c or slugs file, the
    rows are the environment's values and the choices the system's.

    \b
    Examples:
      incsym table specs/stop_sign.yaml
      incsym table specs/traffic_signs.yaml --max-states 10000
      incsym table trivial_2var.spc --json
    """
    from incsym.analyze.table import format_table, permissive_table

    gr1 = _load(spec_file, baseline, fmt, gr1c_init)
    rows = permissive_table(gr1, limit)
    if as_json:
        click.echo(json.dumps([r.to_json() for r in rows], indent=2))
    else:
        click.echo(format_table(gr1, rows), nl=False)


@main.command()
@SPEC
@BASELINE
@click.option("--json", "as_json", is_flag=True, help="Print the results as JSON.")
@QUIET
@_verbose("List every candidate tried.")
@TIMEOUT
@_errors
def analyze(spec_file: str, baseline: bool, verbose: bool, as_json: bool) -> None:
    """How good must perception be? Smallest horizon, coarsest resolution.

    Searches, for the rule set and for the rule set without each sys_safety
    rule, the smallest horizon and then the coarsest per-distance resolution at
    which the spec stays realizable (and free of vacuity errors). Exit 0, 2 on
    bad input, 124 at --timeout.

    \b
    Examples:
      incsym analyze specs/stop_sign.yaml -v
      incsym analyze specs/traffic_signs.yaml --json --timeout 600
    """
    from incsym.analyze.depth import analyze as analyze_spec
    from incsym.analyze.depth import drivers, format_analysis
    from incsym.model import load_spec

    sp = load_spec(spec_file)
    results = analyze_spec(sp, _variant(baseline))
    if as_json:
        click.echo(json.dumps({
            "spec": sp.name, "variant": _variant(baseline),
            "results": [{"subject": a.subject, "outcome": a.outcome,
                         "min_horizon": a.min_horizon,
                         "coarsest_resolution": ([[d, k] for d, k in a.coarsest]
                                                 if a.coarsest else None),
                         "tried": [{"what": t.what, "outcome": t.outcome}
                                   for t in a.attempts]} for a in results],
            "drivers": drivers(results)}, indent=2))
    else:
        click.echo(format_analysis(sp, results, verbose), nl=False)


@main.command()
@click.argument("dest", required=False, metavar="[DIR]", type=click.Path(file_okay=False))
@click.option("--force", is_flag=True, help="Overwrite files in DIR that differ from the "
              "shipped ones.")
@click.option("--json", "as_json", is_flag=True, help="Print the list (or what was copied) "
              "as JSON.")
@QUIET
@VERBOSE
@_errors
def examples(dest: str | None, force: bool, as_json: bool, quiet: bool) -> None:
    """List the shipped specs, traces and scenarios, or copy them into DIR.

    DIR gets specs/ (with unrealizable/ and traces/), scenarios/ and
    schemas/ (the JSON Schemas that each copy's first line names), so every
    README command runs on the copies from inside DIR. Files already in DIR
    with other content are never overwritten without --force.

    \b
    Examples:
      incsym examples                 # what is shipped, and where
      incsym examples my-rulebook     # editable copies in my-rulebook/
      cd my-rulebook && incsym synth specs/stop_sign.yaml
    """
    from incsym.examples import copy_examples, list_examples, root

    items = list_examples()
    if dest is None:
        if as_json:
            click.echo(json.dumps({"root": str(root()), "examples": [
                {"kind": e.kind, "path": e.rel, "about": e.about} for e in items]}, indent=2))
        elif not quiet:
            w = max(len(e.rel) for e in items)
            for e in items:
                click.echo(f"{e.kind:<18} {e.rel:<{w}}  {e.about}")
            click.echo(f"shipped in {root()}; `incsym examples DIR` copies them into DIR")
        return
    written, unchanged = copy_examples(Path(dest), force)
    if as_json:
        click.echo(json.dumps({"written": [str(p) for p in written],
                               "unchanged": [str(p) for p in unchanged]}, indent=2))
    elif not quiet:
        click.echo(f"copied {len(written)} files into {dest}"
                   + (f" ({len(unchanged)} already there, unchanged)" if unchanged else ""))
        click.echo(f"next: cd {dest} && incsym synth specs/stop_sign.yaml")


@main.command()
@click.argument("kind", type=click.Choice(["spec", "scenario", "trace"]))
@click.option("-o", "--output", type=click.Path(dir_okay=False), metavar="FILE",
              help="Write the schema to FILE instead of printing it.")
@QUIET
@VERBOSE
@_errors
def schema(kind: str, output: str | None) -> None:
    """Print the JSON Schema (draft-07) of a spec, scenario or trace file.

    Editors with yaml-language-server (VS Code's YAML extension, most LSP
    editors) then check keys and types, complete them and show each key's
    meaning. Name the schema on a file's first line, relative to the file:

    \b
      # yaml-language-server: $schema=spec.schema.json

    The shipped files already do, and `incsym examples DIR` copies the
    schemas to DIR/schemas/. What the loader checks beyond the schema is
    listed in docs/yaml-reference.md.

    \b
    Examples:
      incsym schema spec                          # print it
      incsym schema spec -o spec.schema.json      # beside your own specs
      incsym schema scenario -o scenario.schema.json
    """
    from incsym.schema import schema_text

    _write_or_print(schema_text(cast(Any, kind)), output)


@main.command()
@click.argument("scenarios", nargs=-1, metavar="[SCENARIO.yaml ...]",
                type=click.Path(dir_okay=False))
@click.option("--trials", type=click.IntRange(1, 1_000_000), help="Override the trial count.")
@click.option("--seed", type=click.IntRange(0), help="Override the seed.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="incsym-out",
              show_default=True, help="Directory for results.json, trials.csv and figures.")
@click.option("--json", "as_json", is_flag=True, help="Print results.json instead of the table.")
@JOBS
@NO_CACHE
@QUIET
@VERBOSE
@TIMEOUT
@_errors
def compare(scenarios: tuple[str, ...], trials: int | None, seed: int | None, out_dir: str,
            as_json: bool, quiet: bool, jobs: int | None, no_cache: bool) -> None:
    """Compare the baseline and the incremental car on paired trials.

    With no SCENARIO arguments, runs the shipped default: both events of the
    paper's case study II (traffic light, yield sign), 100 trials each. The
    files in --out (results.json, trials.csv, one figure per event) are
    published together after the last trial: a reader finds the previous set
    or the new one, never a mix. Every SCENARIO is read before the first
    trial, and each bad one is reported (then nothing runs). Exit 0, 1
    unrealizable or vacuous, 2 bad input (--out is checked before the first
    trial), 124 at --timeout.

    \b
    Examples:
      incsym compare
      incsym compare scenarios/yield_sign.yaml --trials 1000 --seed 7 --out runs/y7
      incsym compare --json --timeout 600 > results.json
    """
    import time

    from incsym.examples import default_scenarios
    from incsym.sim.compare import report_text, results_json, run_compare

    paths = [Path(p) for p in scenarios] or default_scenarios()
    t0 = time.perf_counter()
    loaded: list[Any] = []
    failures: list[tuple[int, str]] = []  # every scenario is read before the first trial
    for p in paths:
        _per_input(failures, functools.partial(_load_into, loaded, p, trials, seed))
    if failures:
        for _, message in failures:
            click.echo(f"Error: {_one_line(message)}", err=True)
        sys.exit(worst([code for code, _ in failures]))
    total = sum(sc.trials for sc in loaded)
    show_bar = not quiet and not as_json and sys.stderr.isatty()
    with click.progressbar(length=total, label="trials", file=sys.stderr,
                           hidden=not show_bar) as bar:
        events, written = run_compare(loaded, trials, seed, Path(out_dir),
                                      progress=bar.update, jobs=_jobs(jobs),
                                      cache=not no_cache)
    if as_json:
        click.echo(results_json(events, seed, trials), nl=False)
        return
    if quiet:
        return
    click.echo(report_text(events), nl=False)
    click.echo(f"wrote {', '.join(str(p) for p in written)}")
    click.echo(f"time {time.perf_counter() - t0:.2f}s")


def _load_into(loaded: list[Any], path: Path, trials: int | None, seed: int | None) -> None:
    from incsym.scenario import load_scenario

    loaded.append(load_scenario(path, trials, seed))


@main.command()
@click.argument("scenario", metavar="SCENARIO.yaml", type=click.Path(dir_okay=False))
@click.option("--param", "params", multiple=True, required=True, metavar="KEY=V1,V2,...",
              help="A numeric key of the scenario (dotted, e.g. resolution.sign.sign_present.4) "
              "or of its spec (spec.perception.horizon) and its values; several make a grid.")
@click.option("--complement", "complements", multiple=True, metavar="ground_truth.TREE.ENTRY",
              help="Set this ground-truth entry to 1 minus its tree's other values at every "
              "point (e.g. ground_truth.traction.absent while sweeping "
              "ground_truth.traction.reduced_traction).")
@click.option("--trials", type=click.IntRange(1, 1_000_000),
              help="Paired trials per point (default: the scenario's).")
@click.option("--seed", type=click.IntRange(0), help="Seed (default: the scenario's).")
@PROCESSES
@click.option("--scheduler", metavar="local|tcp://HOST:PORT",
              help="Run on Dask: local starts a LocalCluster on 127.0.0.1 with --jobs "
              "workers; tcp://HOST:PORT uses a running scheduler (docs/sweep.md).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="incsym-out",
              show_default=True, help="Directory for sweep.csv, sweep.json and the figures.")
@click.option("--json", "as_json", is_flag=True, help="Print sweep.json instead of the table.")
@NO_CACHE
@QUIET
@_verbose("Also say what was synthesized and where the trials ran.")
@TIMEOUT
@_errors
def sweep(scenario: str, params: tuple[str, ...], complements: tuple[str, ...],
          trials: int | None, seed: int | None,
          jobs: int | None, scheduler: str | None, out_dir: str, as_json: bool, quiet: bool,
          verbose: bool, no_cache: bool) -> None:
    """Mean s of both systems over a grid of scenario or spec parameters.

    Each --param KEY=V1,V2,... names a number in SCENARIO.yaml by its dotted
    key (or one in its spec, after spec.); several make a Cartesian grid.
    Every point is a paired comparison with the same trial seeds (derived from
    --seed), so the numbers are identical for any --jobs and any scheduler.
    Controllers are synthesized once per distinct spec. A point the loader
    refuses (probabilities that no longer add up, a non-monotone resolution)
    or whose spec is unrealizable is reported as invalid; the others run.
    Writes sweep.csv, sweep.json and one figure per parameter
    (sweep-KEY.png, .svg) into --out, published together. Exit 0, 2 on bad
    input (also when no point is valid), 124 at --timeout.

    \b
    Examples:
      incsym sweep scenarios/yield_sign.yaml --param resolution.sign.sign_present.4=0.2,0.4,0.6
      incsym sweep sc.yaml --param spec.perception.horizon=4,5,6 --trials 1000
      incsym sweep sc.yaml --param faults.missed_detection.light=0,0.1,0.2 --scheduler local
      incsym sweep sc.yaml --param ground_truth.ice.on=0.3,0.7 --complement ground_truth.ice.absent
      incsym sweep sc.yaml --param ... --scheduler tcp://10.0.0.5:8786 --trials 100000
    """
    import time

    from incsym.atomic import check_writable
    from incsym.sweep import parse_params, run_sweep
    from incsym.sweep.output import report_text, sweep_json, write_outputs
    from incsym.sweep.params import parse_complements

    if scheduler is not None and scheduler != "local" and "://" not in scheduler:
        raise click.BadParameter(f'"{scheduler}": give local or a scheduler address such as '
                                 "tcp://127.0.0.1:8786", param_hint="'--scheduler'")
    t0 = time.perf_counter()
    prm = parse_params(params, Path(scenario))
    comp = parse_complements(complements, prm, Path(scenario))
    check_writable(Path(out_dir))

    def progress(line: str) -> None:
        if not quiet and (verbose or not line.startswith("synthesized")):
            click.echo(line, err=True)

    res = run_sweep(Path(scenario), prm, trials, seed, _jobs(jobs), scheduler, progress,
                    cache=not no_cache, complements=comp)
    if not any(p.ok for p in res.points):
        from incsym.errors import IncsymError

        raise IncsymError(f"{scenario}: no valid point in the grid; the first: "
                          f"{res.points[0].reason}")
    written = write_outputs(res, Path(out_dir))
    if as_json:
        click.echo(sweep_json(res), nl=False)
        return
    if quiet:
        return
    click.echo(report_text(res), nl=False)
    click.echo(f"wrote {', '.join(str(p) for p in written)}")
    if verbose:
        click.echo(f"ran on {res.executor} ({res.workers} worker"
                   f"{'s' if res.workers != 1 else ''}), {res.specs} distinct spec"
                   f"{'s' if res.specs != 1 else ''} synthesized")
    click.echo(f"time {time.perf_counter() - t0:.2f}s")


@main.command()
@click.argument("scenario_file", metavar="SC.yaml", type=click.Path(dir_okay=False))
@click.option("--scenario", "old_scenario", hidden=True, type=click.Path(dir_okay=False))
@BASELINE
@click.option("--trials", type=click.IntRange(1, 1_000_000), help="Override the trial count.")
@click.option("--seed", type=click.IntRange(0), help="Override the seed.")
@click.option("-o", "--output", "trace_file", type=click.Path(dir_okay=False),
              metavar="FILE.json", help="Also write every trial's steps (perception, actions) "
              "as JSON to FILE.json.")
@click.option("--json", "as_json", is_flag=True, help="Print the counts and statistics as "
              "JSON (the fields of one system in compare's results.json).")
@JOBS
@NO_CACHE
@QUIET
@VERBOSE
@_errors
def simulate(scenario_file: str, old_scenario: str | None, baseline: bool, trials: int | None,
             seed: int | None, trace_file: str | None, as_json: bool, jobs: int | None,
             no_cache: bool) -> None:
    """Simulate one system on the worlds of SC.yaml (its spec: the scenario's).

    The same worlds `incsym compare` draws, for the incremental car or, with
    --baseline, the baseline: counts of the action chosen at the first
    sensing, mean, median and 95% CI of s. Exit 0, 1 unrealizable or
    vacuous, 2 bad input.

    \b
    Examples:
      incsym simulate scenarios/yield_sign.yaml
      incsym simulate scenarios/traffic_light.yaml --baseline --trials 1000 --seed 7
      incsym simulate scenarios/yield_sign.yaml -o trials.json --json
    """
    from incsym.scenario import load_scenario
    from incsym.sim.compare import (
        run_system,
        s_range,
        system_json,
        system_text,
        system_trace_json,
    )

    if old_scenario is not None:  # the old form: simulate SPEC.yaml --scenario SC.yaml
        click.echo("Note: `incsym simulate SPEC --scenario SC` is now `incsym simulate SC` "
                   "(the scenario names its spec); the old form works until the next "
                   "release", err=True)
        spec_file, scenario_file = scenario_file, old_scenario
    else:
        spec_file = str(load_scenario(scenario_file, trials, seed).spec_path)
    run = run_system(spec_file, scenario_file, _variant(baseline), trials, seed,
                     keep_steps=trace_file is not None, jobs=_jobs(jobs), cache=not no_cache)
    if as_json:
        sc = run.scenario
        click.echo(json.dumps({"name": sc.name, "scenario": scenario_file,
                               "spec": str(sc.spec_path), "variant": run.variant,
                               "seed": sc.seed, "trials": len(run.trials),
                               **system_json(run.trials, list(sc.spec.actions.names),
                                             s_range(sc))}, indent=2))
    else:
        click.echo(system_text(run), nl=False)
    if trace_file:
        _write_or_print(system_trace_json(run), trace_file)


@main.group(invoke_without_command=True)
@click.option("--quick", is_flag=True, help="A small plan (a couple of minutes) instead of the "
              "full one (`make bench`).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="bench",
              show_default=True, help="Folder for results.json, RESULTS.md and "
              "time_vs_states.png.")
@click.option("--json", "as_json", is_flag=True, help="Print results.json instead of the "
              "targets table.")
@click.option("-q", "--quiet", is_flag=True, help="No progress lines (the files are still "
              "written).")
@click.option("-v", "--verbose", is_flag=True, help="Print RESULTS.md in full at the end.")
@click.option("--slugsin", "slugsin_dir", type=click.Path(file_okay=False, exists=True),
              metavar="DIR", help="Read <case>.slugsin for slugs from DIR when this incsym "
              "cannot export slugsin itself.")
@click.pass_context
@_errors
def bench(ctx: click.Context, quick: bool, out_dir: str, as_json: bool, quiet: bool,
          verbose: bool, slugsin_dir: str | None) -> None:
    """Measure incsym against the targets of its performance issue; write the report.

    Runs the benchmark family P(H, L, b, K) (see `incsym bench generate`), the
    shipped specs, controller steps, paired trials and `incsym compare` on
    this machine, side by side; TuLiP's enumerated path under a time cap; and
    slugs' symbolic strategy when a `slugs` binary is on PATH. Writes
    DIR/results.json, DIR/RESULTS.md and DIR/time_vs_states.png and prints
    the targets with what was measured. Exit 0 even when a target is missed
    (the report says which); 1 if a family member is not realizable,
    non-vacuous and verified.

    \b
    Examples:
      incsym bench --quick --out /tmp/b      # a couple of minutes
      make bench                             # the full plan, into bench/
      incsym bench generate --horizon 32 --depth 4 --branching 3 --objects 1 -o p.yaml
    """
    if ctx.invoked_subcommand is not None:
        return
    from incsym.bench.measure import BenchError
    from incsym.bench.run import FULL, QUICK, run_bench, write_outputs
    from incsym.errors import IncsymError

    def log(msg: str) -> None:
        if not quiet and not as_json:
            click.echo(msg, err=True)

    try:
        results = run_bench(QUICK if quick else FULL, log,
                            Path(slugsin_dir) if slugsin_dir else None)
    except BenchError as exc:
        raise IncsymError(str(exc)) from None
    paths = write_outputs(results, Path(out_dir))
    if as_json:
        click.echo(paths[0].read_text(), nl=False)
        return
    if verbose:
        click.echo(paths[1].read_text(), nl=False)
    else:
        for t in results["targets"]:
            met = {True: "met", False: "NOT MET", None: "n/a"}[t["met"]]
            click.echo(f"{t['id']:<3} {met:<8} {t['target']}: {t['measured']}")
    click.echo(f"wrote {', '.join(str(p) for p in paths)}")


@bench.command("generate")
@click.option("--horizon", "-H", type=click.IntRange(1, 4096), required=True,
              help="H: cells on the road (the horizon).")
@click.option("--depth", "-L", type=click.IntRange(0, 12), required=True,
              help="L: depth of the refinement tree.")
@click.option("--branching", "-b", type=click.IntRange(1, 16), required=True,
              help="b: children of every inner node.")
@click.option("--objects", "-K", type=click.IntRange(1, 8), default=1, show_default=True,
              help="K: objects of the tree in view at once.")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Write the spec to FILE instead of printing it.")
@QUIET
@VERBOSE
@_errors
def bench_generate(horizon: int, depth: int, branching: int, objects: int,
                   output: str | None) -> None:
    """Write the benchmark spec P(H, L, b, K) as ordinary spec YAML.

    A full tree of depth L and branching b, K objects in view, a straight road
    of H cells; every level resolvable everywhere, only presence guaranteed
    until the exact symbol at the line; the stop-sign rules. Every member is
    realizable and non-vacuous (incremental variant) and its controller
    verifies.

    \b
    Examples:
      incsym bench generate --horizon 128 --depth 5 --branching 4 -o p128.yaml
      incsym synth p128.yaml
    """
    from incsym.bench.family import family_spec

    text = family_spec(horizon, depth, branching, objects)
    if output is None:
        click.echo(text, nl=False)
    else:
        from incsym.atomic import atomic_write_text

        atomic_write_text(Path(output), text)
        click.echo(f"wrote {output}")


if __name__ == "__main__":  # pragma: no cover
    entry()
