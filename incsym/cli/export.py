"""`incsym export`: a controller as standalone C99 or Python code, checked before it is written."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from incsym.cli.command import Command
from incsym.cli.common import load_any
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    ANY_SPEC,
    BASELINE,
    FORMAT,
    GR1C_INIT,
    NO_CACHE,
    QUIET,
    json_option,
    out_option,
    output_option,
    seed_option,
    verbose_option,
)
from incsym.jsondoc import dumps


@click.command(cls=Command)
@ANY_SPEC
@click.option("--to", "target", required=True, metavar="c|python",
              help="The target: c (a C99 header/source pair, libc only) or python (one "
              "module, standard library only).")
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--controller", "ctrl_file", type=click.Path(dir_okay=False),
              help="The controller to export, saved by `incsym synth` (default: the one in "
              "--out, else synthesize now).")
@out_option("The folder to write the code into (and where `incsym synth` saved "
            "controllers).")
@output_option("Write the code as FILE instead (the C header beside it, FILE's stem with .h).")
@click.option("--no-check", "no_check", is_flag=True,
              help="Write the code without comparing it with the controller first (check "
              "it later with `incsym verify SPEC --code FILE`).")
@seed_option("The seed of the sampled pairs, when the closed loop has more than 10^6 "
             "(default 0).")
@json_option("Print what was written and checked as JSON.")
@NO_CACHE
@QUIET
@verbose_option("Also print the time of each part of the check (reference, load or compile, "
                "run).")
@command_errors
def export(spec_file: str, target: str, baseline: bool, fmt: str | None,
           gr1c_init: str | None, ctrl_file: str | None, out_dir: str, output: str | None,
           no_check: bool, seed: int | None, as_json: bool, no_cache: bool,
           verbose: bool) -> None:
    """Export the controller of SPEC as standalone code with the monitor inside.

    The code is a decision table of the controller: typed enumerations of the
    cells, knowledge symbols and actions (the spec's names), a step function
    (state and perception in, actions or a status out) and the perception
    monitor, which names the environment assumptions a perception breaks.
    It embeds the SHA-256 of the spec and of the controller (C: the
    <name>_identity() function or `-D<NAME>_MAIN` and `--identity`; Python:
    IDENTITY, or `python FILE --identity`). Before anything is written, the
    code runs beside Controller.step on every reachable (state, perception)
    pair of the closed loop (10^6 seeded random ones when there are more) and
    on perceptions the assumptions forbid; code that differs is never written
    (exit 3). A controller over 64 state bits is refused (exit 2).

    \b
    Examples:
      incsym export specs/stop_sign.yaml --to c --out ctl
      incsym export specs/traffic_light.yaml --to python -o traffic_light.py
      incsym export specs/stop_sign.yaml --baseline --to c --out ctl --json
    """
    from incsym.export import TARGETS, ExportError, export_code
    from incsym.export.tables import check_size

    if target not in TARGETS:
        raise ExportError(f'--to: unknown target "{target}"; targets: {", ".join(TARGETS)}')
    gr1 = load_any(spec_file, baseline, fmt, gr1c_init)
    check_size(gr1)
    ctrl = load_controller(spec_file, gr1, baseline, fmt, gr1c_init, ctrl_file, out_dir,
                           no_cache)
    done = export_code(ctrl, target, spec_file, out_dir=Path(out_dir),
                       output=Path(output) if output else None, check=not no_check,
                       seed=seed or 0)
    rep = done.report
    if rep is not None and rep.difference is not None:
        from incsym.export.equivalence import CodeMismatch

        raise CodeMismatch(f"the generated {target} code differs from the controller, so "
                           f"nothing was written; this is a bug in incsym: "
                           f"{rep.difference.message}")
    ident = done.tables.identity
    if as_json:
        click.echo(dumps("export", {"file": spec_file, "variant": gr1.variant,
                                    "target": target,
                                    "written": [str(p) for p in done.files],
                                    "identity": ident,
                                    "check": None if rep is None else check_json(rep)}),
                   nl=False)
        return
    click.echo(f"wrote      {', '.join(str(p) for p in done.files)}")
    click.echo(f"spec       {ident['spec_file'] or ident['spec']} ({gr1.variant}), SHA-256 "
               f"{ident['spec_sha256']}")
    click.echo(f"controller SHA-256 {ident['controller_sha256']}")
    t = done.tables
    click.echo(f"tables     {len(t.strategy.nodes)} strategy nodes, {len(t.answers)} answers, "
               f"{len(t.monitor.nodes)} monitor nodes ({len(t.assumptions)} assumptions), "
               f"{t.state_bits()} state bits")
    if rep is None:
        click.echo("checked    no (--no-check)")
    else:
        click.echo(f"checked    {check_line(rep)}")
        if verbose:
            click.echo("timings    " + ", ".join(f"{k} {v:.3f}s" for k, v in rep.timings.items()))


def load_controller(spec_file: str, gr1: Any, baseline: bool, fmt: str | None,
                    gr1c_init: str | None, ctrl_file: str | None, out_dir: str,
                    no_cache: bool) -> Any:
    """The controller `--controller` names, else the one `incsym synth` saved in
    `out_dir`, else one synthesized now (through the cache)."""
    from incsym.assess import controller_of
    from incsym.cli.common import advise_synth, command_line
    from incsym.errors import UnrealizableError
    from incsym.synth.controller import Controller, controller_path

    path = Path(ctrl_file) if ctrl_file else controller_path(Path(out_dir), gr1)
    if ctrl_file or path.is_file():
        with advise_synth(command_line("synth", spec_file, baseline=baseline, fmt=fmt,
                                       gr1c_init=gr1c_init, out_dir=str(path.parent))):
            return Controller.load(path, gr1)
    try:
        return controller_of(gr1, spec_file, cache=not no_cache)
    except UnrealizableError as exc:
        why = command_line("explain", spec_file, baseline=baseline, fmt=fmt,
                           gr1c_init=gr1c_init)
        raise UnrealizableError(f"{exc}: there is no controller; `{why}` says why") from None


def check_line(rep: Any) -> str:
    """One line of what `check_code` compared."""
    how = "all" if rep.exhaustive else "a seeded sample"
    mon = "all" if rep.monitor_exhaustive else "a seeded sample"
    return (f"equal to Controller.step on {rep.pairs} closed-loop pairs ({how}, "
            f"{rep.reachable_states} reachable states) and {rep.monitor_pairs} monitor pairs "
            f"({mon}) in {rep.seconds:.2f}s")


def check_json(rep: Any) -> dict[str, Any]:
    return {"equal": rep.difference is None, "pairs": rep.pairs,
            "exhaustive": rep.exhaustive, "reachable_states": rep.reachable_states,
            "monitor_pairs": rep.monitor_pairs, "monitor_exhaustive": rep.monitor_exhaustive,
            "seconds": round(rep.seconds, 6),
            "difference": None if rep.difference is None else rep.difference.message}
