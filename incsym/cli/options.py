"""The options and arguments shared by several commands, as click decorators."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar

import click

from incsym.interchange import FORMATS, GR1C_INITS

F = TypeVar("F", bound=Callable[..., Any])

DEFAULT_OUT = "incsym-out"

SPEC = click.argument("spec_file", metavar="SPEC.yaml", type=click.Path(dir_okay=False))
ANY_SPEC = click.argument("spec_file", metavar="SPEC", type=click.Path(dir_okay=False))
SPECS = click.argument("spec_files", nargs=-1, required=True, metavar="SPEC...",
                       type=click.Path(dir_okay=False))
BASELINE = click.option("--baseline", is_flag=True,
                        help="Perception exposes only exact (ground) symbols.")
FORMAT = click.option("--from", "fmt", type=click.Choice(FORMATS),
                      help="Read SPEC as this format (default: from the extension: .yaml, "
                      ".spc (gr1c), .slugsin, .structuredslugs).")


def quiet_option(text: str = "Print nothing on stdout (files are still written; a failure "
                 "still prints its Error: line and exit code).") -> Callable[[F], F]:
    """-q/--quiet (the guard `command_errors` silences stdout with it)."""
    return click.option("-q", "--quiet", is_flag=True, help=text)


def verbose_option(text: str = "More detail (the same output where this command has no more "
                   "to say).") -> Callable[[F], F]:
    """-v/--verbose, with what it adds on this command."""
    return click.option("-v", "--verbose", is_flag=True, help=text)


class OutputPath(click.Path):
    """A path to write (a file, or with ``file_okay=False`` a folder); an empty name is
    refused (``--out ''`` was taken as the working folder, ``-o ''`` as ``.``)."""

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> Any:
        if isinstance(value, str) and not value:
            if self.file_okay:
                self.fail("an empty file name; give a file", param, ctx)
            self.fail(f"an empty folder name; give a folder (leave --out out for "
                      f"{DEFAULT_OUT})", param, ctx)
        return super().convert(value, param, ctx)


def out_option(text: str, default: str = DEFAULT_OUT) -> Callable[[F], F]:
    """--out DIR (the parameter `out_dir`): the folder a command writes its files into."""
    return click.option("--out", "out_dir", type=OutputPath(file_okay=False), default=default,
                        show_default=True, help=text)


def output_option(text: str, dest: str = "output",
                  metavar: str | None = "FILE") -> Callable[[F], F]:
    """-o/--output FILE: write one file instead of printing (or beside the printed text)."""
    return click.option("-o", "--output", dest, type=OutputPath(dir_okay=False),
                        metavar=metavar, help=text)


def json_option(text: str) -> Callable[[F], F]:
    """--json (the parameter `as_json`): print JSON instead of text."""
    return click.option("--json", "as_json", is_flag=True, help=text)


def trials_option(text: str = "Override the trial count.") -> Callable[[F], F]:
    """--trials N: paired trials (1 to 1,000,000)."""
    return click.option("--trials", type=click.IntRange(1, 1_000_000), help=text)


#: The largest seed: a scenario's `seed:` takes the same range.
MAX_SEED = 2**63 - 1


def seed_option(text: str = "Override the seed.") -> Callable[[F], F]:
    """--seed N: the seed every trial's draws derive from (0 to 2^63 - 1, as `seed:`)."""
    return click.option("--seed", type=click.IntRange(0, MAX_SEED), help=text)


#: The longest --timeout: a year (setitimer and the supervisor's deadline overflowed
#: on `inf` and 1e308).
MAX_TIMEOUT_SECONDS = 365 * 24 * 3600


class Seconds(click.ParamType[float, Any]):
    """A time limit: a finite number of seconds above 0, at most `MAX_TIMEOUT_SECONDS`."""

    name = "seconds"

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> float:
        if isinstance(value, float):
            seconds = value
        else:
            try:
                seconds = float(str(value).strip())
            except ValueError:
                self.fail(f"{value!r} is not a number of seconds", param, ctx)
        if not math.isfinite(seconds) or not 0 < seconds <= MAX_TIMEOUT_SECONDS:
            self.fail(f"{value!r} is not a time limit: give seconds above 0 and at most "
                      f"{MAX_TIMEOUT_SECONDS} (a year); leave the option out for no limit",
                      param, ctx)
        return seconds


def resilience_option(text: str) -> Callable[[F], F]:
    """--resilience K: the glitch budget (0..MAX_RESILIENCE; docs/semantics.md, section 14)."""
    from incsym.limits import MAX_RESILIENCE

    return click.option("--resilience", type=click.IntRange(0, MAX_RESILIENCE), metavar="K",
                        help=text)


def _glitch_kinds(ctx: click.Context, param: click.Parameter, value: str | None
                  ) -> tuple[str, ...] | None:
    from incsym.model.spec import GLITCH_KINDS

    if value is None:
        return None
    kinds = [k.strip() for k in value.split(",") if k.strip()]
    bad = [k for k in kinds if k not in GLITCH_KINDS]
    if bad or not kinds:
        raise click.BadParameter(f"{value!r}: give a comma-separated list of "
                                 f"{', '.join(GLITCH_KINDS)}")
    return tuple(sorted(set(kinds), key=GLITCH_KINDS.index))


GLITCHES = click.option("--glitches", metavar="KIND,...", callback=_glitch_kinds,
                        help="With --resilience: the kinds of assumptions a glitch may break "
                        "(persistence, motion, appearance, stationary, dynamic, rules, lines; "
                        "default: the spec's synthesis.glitches, else all).")

QUIET = quiet_option()
VERBOSE = verbose_option()
GR1C_INIT = click.option("--gr1c-init", type=click.Choice(GR1C_INITS, case_sensitive=False),
                         metavar="|".join(GR1C_INITS),
                         help="gr1c's initial condition, as gr1c -n: ALL_ENV_EXIST_SYS_INIT "
                         "(gr1c's default) or ALL_INIT (gr1c files only).")


ON_VIOLATION = click.option(
    "--on-violation", type=click.Choice(("error", "hold", "fallback")), default="error",
    show_default=True,
    help="What the run-time monitor does with a perception that breaks the spec's "
    "assumptions (a scenario's faults:): error stops the trial there (not finished); hold "
    "keeps each tree's last admitted knowledge until a consistent perception arrives; "
    "fallback hands over to the controller of the spec's fallback: block (checked first to "
    "take over from every reachable state). See docs/faults.md.")
ON_VIOLATION_PLAY = click.option(
    "--on-violation", type=click.Choice(("error", "hold")), default="error", show_default=True,
    help="A perception the spec's assumptions forbid: error stops the play there; hold plays "
    "the last admitted perception instead (its objects moved along the layout as the car "
    "moves; the row is marked held) when that one is admitted. See docs/faults.md.")
NO_CACHE = click.option("--no-cache", "no_cache", is_flag=True,
                        help="Synthesize the controller even if incsym's cache holds it, and "
                        "do not store it (cache: $INCSYM_CACHE_DIR, else "
                        "$XDG_CACHE_HOME/incsym or ~/.cache/incsym).")
JOBS = click.option("--jobs", "-j", type=click.IntRange(1), default=None, metavar="N",
                    help="Worker processes for the trials (default: all cores; runs of "
                    "fewer than 1000 trials use one). Results do not depend on N.")
TIMEOUT = click.option("--timeout", type=Seconds(), metavar="SECONDS",
                       help="Stop after this many seconds of the whole command: exit 124, "
                       "nothing written, earlier outputs unchanged.")


PROCESSES = click.option("--jobs", "-j", type=click.IntRange(1), metavar="N",
                         help="Processes to run at once (default: every core this process "
                         "may use). Results do not depend on N.")
