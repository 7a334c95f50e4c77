"""`incsym simulate`: one system on the worlds of a scenario."""

from __future__ import annotations

import click

from incsym.cli.command import Command
from incsym.cli.common import (
    check_output_file,
    jobs_or_cores,
    variant_of,
    write_or_print,
)
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    BASELINE,
    JOBS,
    NO_CACHE,
    ON_VIOLATION,
    QUIET,
    VERBOSE,
    json_option,
    output_option,
    seed_option,
    trials_option,
)


@click.command(cls=Command)
@click.argument("scenario_file", metavar="SC.yaml", type=click.Path(dir_okay=False))
@click.option("--scenario", "old_scenario", hidden=True, type=click.Path(dir_okay=False))
@BASELINE
@trials_option()
@seed_option()
@output_option("Also write every trial's steps (perception, actions) as JSON to FILE.json.",
               dest="trace_file", metavar="FILE.json")
@json_option("Print the counts and statistics as JSON (the fields of one system in compare's "
             "results.json).")
@ON_VIOLATION
@JOBS
@NO_CACHE
@QUIET
@VERBOSE
@command_errors
def simulate(scenario_file: str, old_scenario: str | None, baseline: bool, trials: int | None,
             seed: int | None, trace_file: str | None, as_json: bool, jobs: int | None,
             on_violation: str, no_cache: bool) -> None:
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
      incsym simulate faulty.yaml --on-violation hold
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
    check_output_file(trace_file, scenario_file, spec_file)  # before the trials run
    run = run_system(spec_file, scenario_file, variant_of(baseline), trials, seed,
                     keep_steps=trace_file is not None, jobs=jobs_or_cores(jobs),
                     cache=not no_cache, on_violation=on_violation)
    if as_json:
        sc = run.scenario
        from incsym.jsondoc import dumps

        click.echo(dumps("simulate", {"name": sc.name, "scenario": scenario_file,
                                      "spec": str(sc.spec_path), "variant": run.variant,
                                      "seed": sc.seed, "trials": len(run.trials),
                                      **system_json(run.trials, list(sc.spec.actions.names),
                                                    s_range(sc))}), nl=False)
    else:
        click.echo(system_text(run), nl=False)
    if trace_file:
        write_or_print(system_trace_json(run), trace_file)
