"""`incsym drive`: both controllers of a scenario driven in Eclipse SUMO, paired per episode."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from incsym.cli.command import Command
from incsym.cli.common import jobs_or_cores
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    NO_CACHE,
    QUIET,
    TIMEOUT,
    json_option,
    out_option,
    seed_option,
    verbose_option,
)


@click.command(cls=Command)
@click.argument("scenario", metavar="SCENARIO.yaml", type=click.Path(dir_okay=False))
@click.option("--episodes", type=click.IntRange(1, 1_000_000), metavar="N",
              help="Paired episodes (default: the drive: block's episodes, else the "
              "scenario's trials).")
@seed_option("Override the seed (every episode's draws and SUMO's seed derive from it).")
@click.option("--jobs", "-j", type=click.IntRange(1), default=None, metavar="N",
              help="Worker processes for the episodes (default: all cores; libsumo runs one "
              "simulation per process). Results do not depend on N.")
@click.option("--backend", type=click.Choice(("libsumo", "traci")), default="libsumo",
              show_default=True,
              help="The SUMO interface: libsumo (SUMO inside each worker process) or traci "
              "(a sumo process per run, driven over a loopback socket, slower).")
@out_option("Directory for results.json, episodes.csv and the figures.")
@click.option("--no-figures", is_flag=True, help="Write results.json and episodes.csv only.")
@json_option("Print results.json instead of the table.")
@NO_CACHE
@QUIET
@verbose_option("Also list every failed run and the SUMO throughput.")
@TIMEOUT
@command_errors
def drive(scenario: str, episodes: int | None, seed: int | None, jobs: int | None,
          backend: str, out_dir: str, no_figures: bool, as_json: bool, quiet: bool,
          verbose: bool, no_cache: bool) -> None:
    """Drive the baseline and the incremental car in Eclipse SUMO, paired.

    SCENARIO.yaml has a drive: block (docs/drive.md): the road, the junction
    (a traffic light and its program, a stop sign, a yield junction), the
    crossing traffic, the car, the length of a cell in metres and what each
    action commands. incsym builds the network with SUMO's netconvert and
    drives both cars of episode i through the same network, traffic, light
    phase and perception draws; the controller answers each time the car
    enters a new cell. Reports collisions, red-light and stop-sign
    violations, conflicts at the junction, SUMO failures (each counted, never
    dropped), s in metres, time to pass, peak deceleration and jerk, with
    paired differences. Writes results.json, episodes.csv and two figures
    (the speed of both cars in one episode; the metrics' distributions) into
    --out, published together. Needs the extra: pip install "incsym[sumo]".
    Exit 0, 1 unrealizable or vacuous, 2 bad input or SUMO missing, 124 at
    --timeout.

    \b
    Examples:
      incsym drive scenarios/traffic_light.yaml
      incsym drive scenarios/yield_sign.yaml --episodes 1000 --seed 7 --jobs 2 --out runs/y7
      incsym drive scenarios/stop_sign.yaml --episodes 20 --json -q
    """
    import time

    from incsym.atomic import check_writable
    from incsym.drive import sumo
    from incsym.drive.run import run_drive
    from incsym.present.drive import report_text, results_json, write_outputs

    t0 = time.perf_counter()
    sumo.require()
    check_writable(Path(out_dir))
    from incsym.drive.world import load_drive

    world = load_drive(scenario, episodes, seed)
    show_bar = not quiet and not as_json and sys.stderr.isatty()
    with click.progressbar(length=world.episodes, label="episodes", file=sys.stderr,
                           hidden=not show_bar) as bar:
        res = run_drive(world, jobs=jobs_or_cores(jobs), backend=backend,  # type: ignore[arg-type]
                        cache=not no_cache, progress=bar.update)
    written = write_outputs(res, Path(out_dir), figures=not no_figures)
    if as_json:
        click.echo(results_json(res), nl=False)
        return
    click.echo(report_text(res, every_failure=verbose), nl=False)
    click.echo(f"wrote {', '.join(str(p) for p in written)}")
    if verbose:
        per_core = res.steps / res.cpu_seconds if res.cpu_seconds > 0 else 0.0
        click.echo(f"SUMO {res.sumo_version} ({res.backend}) on {res.jobs} worker"
                   f"{'s' if res.jobs != 1 else ''}: {res.steps} steps in "
                   f"{res.seconds:.2f} s, {per_core:.0f} steps/s per core with the "
                   "controller in the loop")
    click.echo(f"time {time.perf_counter() - t0:.2f}s")
