"""`incsym bench` and `incsym bench generate`: measure incsym against its targets."""

from __future__ import annotations

from pathlib import Path

import click

from incsym.cli.failures import command_errors
from incsym.cli.options import (
    QUIET,
    VERBOSE,
    json_option,
    out_option,
    output_option,
    quiet_option,
    verbose_option,
)


@click.group(invoke_without_command=True)
@click.option("--quick", is_flag=True, help="A small plan (a couple of minutes) instead of the "
              "full one (`make bench`).")
@out_option("Folder for results.json, RESULTS.md and time_vs_states.png.", default="bench")
@json_option("Print results.json instead of the targets table.")
@quiet_option("No progress lines (the files are still written).")
@verbose_option("Print RESULTS.md in full at the end.")
@click.option("--slugsin", "slugsin_dir", type=click.Path(file_okay=False, exists=True),
              metavar="DIR", help="Read <case>.slugsin for slugs from DIR when this incsym "
              "cannot export slugsin itself.")
@click.pass_context
@command_errors
def bench(ctx: click.Context, quick: bool, out_dir: str, as_json: bool, quiet: bool,
          verbose: bool, slugsin_dir: str | None) -> None:
    """Time incsym against its speed and size targets (listed in RESULTS.md).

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
      incsym bench --quick --out bench-quick  # a couple of minutes
      make bench                              # the full plan, into bench/
      incsym bench generate --horizon 32 --depth 4 --branching 3 --objects 1 -o p.yaml
    """
    if ctx.invoked_subcommand is not None:
        return
    from incsym.bench.measure import BenchError
    from incsym.bench.run import FULL, QUICK, run_bench
    from incsym.errors import IncsymError
    from incsym.present.bench import write_outputs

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
@output_option("Write the spec to FILE instead of printing it.", metavar=None)
@QUIET
@VERBOSE
@command_errors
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
