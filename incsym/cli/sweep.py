"""`incsym sweep`: mean s of both systems over a grid of parameters."""

from __future__ import annotations

from pathlib import Path

import click

from incsym.cli.command import Command
from incsym.cli.common import (
    jobs_or_cores,
)
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    NO_CACHE,
    PROCESSES,
    QUIET,
    TIMEOUT,
    json_option,
    out_option,
    seed_option,
    trials_option,
    verbose_option,
)


@click.command(cls=Command)
@click.argument("scenario", metavar="SCENARIO.yaml", type=click.Path(dir_okay=False))
@click.option("--param", "params", multiple=True, required=True, metavar="KEY=V1,V2,...",
              help="A numeric key of the scenario (dotted, e.g. resolution.sign.sign_present.4) "
              "or of its spec (spec.perception.horizon) and its values; several make a grid.")
@click.option("--complement", "complements", multiple=True, metavar="ground_truth.TREE.ENTRY",
              help="Set this ground-truth entry to 1 minus its tree's other values at every "
              "point (e.g. ground_truth.traction.absent while sweeping "
              "ground_truth.traction.reduced_traction).")
@trials_option("Paired trials per point (default: the scenario's).")
@click.option("--drive", "drive", is_flag=True,
              help="Run every point in Eclipse SUMO as `incsym drive` does (implied by a "
              "drive.* --param, needs incsym[sumo]).")
@click.option("--episodes", type=click.IntRange(1, 1_000_000), metavar="N",
              help="Paired SUMO episodes per point of a drive sweep (default: the drive: "
              "block's).")
@seed_option("Seed (default: the scenario's).")
@PROCESSES
@click.option("--scheduler", metavar="local|tcp://HOST:PORT",
              help="Run on Dask: local starts a LocalCluster on 127.0.0.1 with --jobs "
              "workers; tcp://HOST:PORT uses a running scheduler (docs/sweep.md).")
@out_option("Directory for sweep.csv, sweep.json and the figures.")
@json_option("Print sweep.json instead of the table.")
@click.option("--on-violation", type=click.Choice(("error", "hold")), default="error",
              show_default=True,
              help="The run-time monitor's policy for a scenario with sensor faults (see "
              "simulate; docs/faults.md): each point then also reports, per car, the share of "
              "trials finished and the bad actions by the ground truth.")
@NO_CACHE
@QUIET
@verbose_option("Also say what was synthesized and where the trials ran.")
@TIMEOUT
@command_errors
def sweep(scenario: str, params: tuple[str, ...], complements: tuple[str, ...],
          trials: int | None, drive: bool, episodes: int | None, seed: int | None,
          jobs: int | None, scheduler: str | None, out_dir: str, as_json: bool, quiet: bool,
          verbose: bool, on_violation: str, no_cache: bool) -> None:
    """Mean s of both systems over a grid of scenario or spec parameters.

    Each --param KEY=V1,V2,... names a number in SCENARIO.yaml by its dotted
    key (or one in its spec, after spec.); several make a Cartesian grid.
    Every point is a paired comparison with the same trial seeds (derived from
    --seed), so the numbers are identical for any --jobs and any scheduler.
    Controllers are synthesized once per distinct spec. A point the loader
    refuses (probabilities that no longer add up, a non-monotone resolution)
    or whose spec is unrealizable is reported as invalid; the others run.
    A drive.* key (the SUMO world of `incsym drive`: drive.cell_length,
    drive.traffic.0.vehs_per_hour, drive.junction.program.0.duration) or
    --drive makes every point a paired run in SUMO, with s in metres and the
    collisions and violations counted per point (docs/drive.md).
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
      incsym sweep scenarios/traffic_light.yaml --param drive.cell_length=20,25 --episodes 50
    """
    import time

    from incsym.atomic import check_writable
    from incsym.present.sweep import report_text, sweep_json, write_outputs
    from incsym.sweep import parse_params, run_sweep
    from incsym.sweep.params import parse_complements

    if scheduler is not None and scheduler != "local":
        scheme, sep, where = scheduler.partition("://")
        if not sep or not where:
            raise click.BadParameter(f'"{scheduler}": give local or a scheduler address such '
                                     "as tcp://127.0.0.1:8786", param_hint="'--scheduler'")
        if scheme != "tcp":  # tls:// was "internal error (TypeError ...)": no certificates
            raise click.BadParameter(f'"{scheduler}": incsym connects to Dask schedulers over '
                                     f"tcp:// only ({scheme}:// would need certificates and "
                                     "settings incsym does not take); give tcp://HOST:PORT "
                                     "or local", param_hint="'--scheduler'")
    t0 = time.perf_counter()
    prm = parse_params(params, Path(scenario))
    from incsym.sweep.drive import is_drive

    in_sumo = drive or is_drive(prm)
    if in_sumo and trials is not None:
        raise click.BadParameter("a drive sweep runs SUMO episodes: give --episodes",
                                 param_hint="'--trials'")
    if not in_sumo and episodes is not None:
        raise click.BadParameter("--episodes is for a drive sweep (a drive.* --param, or "
                                 "--drive); give --trials", param_hint="'--episodes'")
    comp = parse_complements(complements, prm, Path(scenario))
    check_writable(Path(out_dir))

    def progress(line: str) -> None:
        if not quiet and (verbose or not line.startswith("synthesized")):
            click.echo(line, err=True)

    res = run_sweep(Path(scenario), prm, episodes if in_sumo else trials, seed,
                    jobs_or_cores(jobs), scheduler, progress, cache=not no_cache,
                    complements=comp, drive=in_sumo, on_violation=on_violation)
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
