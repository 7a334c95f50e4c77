"""`incsym compare`: the paired comparison of the baseline and the incremental car."""

from __future__ import annotations

import functools
import sys
from pathlib import Path
from typing import Any

import click

from incsym.cli.command import Command
from incsym.cli.common import (
    jobs_or_cores,
)
from incsym.cli.failures import command_errors, one_line, per_input, worst
from incsym.cli.options import (
    JOBS,
    NO_CACHE,
    ON_VIOLATION,
    QUIET,
    TIMEOUT,
    VERBOSE,
    json_option,
    out_option,
    seed_option,
    trials_option,
)


@click.command(cls=Command)
@click.argument("scenarios", nargs=-1, metavar="[SCENARIO.yaml ...]",
                type=click.Path(dir_okay=False))
@trials_option()
@seed_option()
@out_option("Directory for results.json, trials.csv and figures.")
@json_option("Print results.json instead of the table.")
@click.option("--summary-only", is_flag=True,
              help="Leave out the per-trial data: results.json without the arrays s and "
              "chosen of each system, and no trials.csv (for runs of many trials).")
@ON_VIOLATION
@JOBS
@NO_CACHE
@QUIET
@VERBOSE
@TIMEOUT
@command_errors
def compare(scenarios: tuple[str, ...], trials: int | None, seed: int | None, out_dir: str,
            as_json: bool, summary_only: bool, quiet: bool, jobs: int | None,
            on_violation: str, no_cache: bool) -> None:
    """Compare the baseline and the incremental car on paired trials.

    With no SCENARIO arguments, runs the shipped default: both events of the
    paper's case study II (traffic light, yield sign), 100 trials each. The
    files in --out (results.json, trials.csv, one figure per event) are
    published together after the last trial: a reader finds the previous set
    or the new one, never a mix. Every SCENARIO is read before the first
    trial, and each bad one is reported (then nothing runs). Exit 0, 1
    unrealizable or vacuous, 2 bad input (--out is checked before the first
    trial), 124 at --timeout. Progress goes to stderr: a bar on a terminal,
    else a line every 10 seconds of a longer run. A scenario with sensor faults
    (docs/faults.md) also runs both cars under every --on-violation policy on
    the same worlds and reports, per car and policy, the trials finished, the
    bad actions by the ground truth, the deviations and the held steps.

    \b
    Examples:
      incsym compare
      incsym compare scenarios/yield_sign.yaml --trials 1000 --seed 7 --out runs/y7
      incsym compare scenarios/yield_sign.yaml --trials 200000 --summary-only
      incsym compare --json --timeout 600 > results.json
    """
    import time

    from incsym.examples import default_scenarios
    from incsym.present.progress import ProgressLines
    from incsym.sim.compare import report_text, results_json, run_compare

    paths = [Path(p) for p in scenarios] or default_scenarios()
    t0 = time.perf_counter()
    loaded: list[Any] = []
    failures: list[tuple[int, str]] = []  # every scenario is read before the first trial
    for p in paths:
        per_input(failures, functools.partial(_load_into, loaded, p, trials, seed))
    if failures:
        for _, message in failures:
            click.echo(f"Error: {one_line(message)}", err=True)
        sys.exit(worst([code for code, _ in failures]))
    total = sum(sc.trials for sc in loaded)
    tty = sys.stderr.isatty()
    with click.progressbar(length=total, label="trials", file=sys.stderr,
                           hidden=quiet or as_json or not tty) as bar:
        lines = ProgressLines(total, "compare", "trials", sys.stderr)
        progress = bar.update if tty or quiet else lines.update
        events, written = run_compare(loaded, trials, seed, Path(out_dir), progress=progress,
                                      jobs=jobs_or_cores(jobs), cache=not no_cache,
                                      per_trial=not summary_only, on_violation=on_violation)
    if as_json:
        click.echo(results_json(events, seed, trials, per_trial=not summary_only), nl=False)
        return
    if quiet:
        return
    click.echo(report_text(events), nl=False)
    click.echo(f"wrote {', '.join(str(p) for p in written)}")
    click.echo(f"time {time.perf_counter() - t0:.2f}s")


def _load_into(loaded: list[Any], path: Path, trials: int | None, seed: int | None) -> None:
    from incsym.scenario import load_scenario

    loaded.append(load_scenario(path, trials, seed))
