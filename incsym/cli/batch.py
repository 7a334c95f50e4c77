"""`incsym batch`: check every spec and scenario under some paths against its expectations."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import click

from incsym import __version__
from incsym.cli.command import Command
from incsym.cli.common import (
    jobs_or_cores,
)
from incsym.cli.failures import command_errors, one_line
from incsym.cli.options import (
    NO_CACHE,
    PROCESSES,
    QUIET,
    OutputPath,
    Seconds,
    verbose_option,
)


@click.command(cls=Command)
@click.argument("paths", nargs=-1, type=click.Path(), metavar="[PATH ...]")
@PROCESSES
@click.option("--junit", "junit_file", type=OutputPath(dir_okay=False), metavar="FILE",
              help="Write JUnit XML: one testcase per item and variant, the reason in each "
              "failure.")
@click.option("--json", "json_file", type=OutputPath(dir_okay=False, allow_dash=True),
              metavar="FILE", help="Write the results as JSON to FILE (- prints them instead "
              "of the table).")
@click.option("--timeout", "item_timeout", type=Seconds(),
              metavar="SECONDS", help="Stop an item that runs longer than this; it fails, "
              "the others go on.")
@NO_CACHE
@QUIET
@verbose_option("Show each failure's detail (minimal core, counterexample table) and the skipped "
          "files.")
@command_errors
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
    (min_mean_s, max_mean_s, min_paired_difference, max_count, min_count,
    min_mean_wait, max_mean_wait).

    Items run in parallel, each in its own process: a crash or --timeout
    fails that item only. A line per finished item goes to stderr, the table
    to stdout. Exit 0 when every item met its expectations, 1 when some did
    not, 2 on bad invocation or when a file cannot be used (it fails to load:
    a JUnit <error>, not a <failure>), 3 when an item hit an internal error
    (a bug).

    \b
    Examples:
      incsym batch
      incsym batch rulebook/ --jobs 4 --junit report.xml --timeout 600
      incsym batch specs/stop_sign.yaml scenarios/yield_sign.yaml -v
      incsym batch --json - -q > batch.json
    """
    import time

    from incsym.atomic import atomic_write_text, check_writable
    from incsym.batch import BAD_INPUT, default_paths, discover, run_items
    from incsym.present.batch import batch_json, failure_summary, junit_xml, progress_line, table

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
    results = run_items(items, jobs_or_cores(jobs), item_timeout, on_done, cache=not no_cache)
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
    unread = [r for r in results if any(c.got == BAD_INPUT for c in r.cases)]
    if unread:
        click.echo(f"Error: {len(unread)} of {len(results)} items could not be used (bad "
                   f"input: {', '.join(r.item.shown for r in unread[:5])}"
                   f"{f' and {len(unread) - 5} more' if len(unread) > 5 else ''}); "
                   "their reasons are in the table" + (
                       f"; {one_line(failure_summary(results))}"
                       if any(not r.ok for r in results if r not in unread) else ""),
                   err=True)
        sys.exit(2)
    if not all(r.ok for r in results):
        click.echo(f"Error: {one_line(failure_summary(results))}", err=True)
        sys.exit(1)
