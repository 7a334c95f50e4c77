"""`incsym verify`: check saved controllers and counter-strategies independently."""

from __future__ import annotations

import functools
import sys
from pathlib import Path
from typing import Any

import click

from incsym.cli.command import Command
from incsym.cli.common import (
    advise_synth,
    command_line,
    load_any,
)
from incsym.cli.failures import command_errors, one_line, per_input, worst
from incsym.cli.options import (
    BASELINE,
    FORMAT,
    GR1C_INIT,
    QUIET,
    SPECS,
    TIMEOUT,
    VERBOSE,
    json_option,
    out_option,
    resilience_option,
    seed_option,
)


@click.command(cls=Command)
@SPECS
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--counter", is_flag=True,
              help="Check the environment's counter-strategy that `incsym synth` saved for an "
              "unrealizable SPEC, instead of a controller.")
@click.option("--controller", "ctrl_file", type=click.Path(dir_okay=False),
              help="The saved file to check (default: the one in --out; one SPEC only).")
@click.option("--code", "code_file", type=click.Path(dir_okay=False), metavar="FILE",
              help="Check code written by `incsym export` (a .c, .h or .py file) against the "
              "controller instead: every reachable (state, perception) pair of the closed "
              "loop (10^6 seeded random ones when there are more), and perceptions the "
              "assumptions forbid (one SPEC only; the controller: --controller, else the one "
              "in --out, else synthesized now).")
@click.option("--sanitize", is_flag=True,
              help="With --code on C: compile with -fsanitize=address,undefined.")
@seed_option("With --code: the seed of the sampled pairs (default 0).")
@out_option("Where `incsym synth` saved controllers.")
@json_option("Print the checks as JSON (a list for several SPECs).")
@resilience_option("Let the environment break its safety assumptions up to K times (default: "
                   "the glitch budget the controller was synthesized for; docs/semantics.md, "
                   "section 14).")
@QUIET
@VERBOSE
@TIMEOUT
@command_errors
def verify(spec_files: tuple[str, ...], baseline: bool, fmt: str | None,
           gr1c_init: str | None, counter: bool, ctrl_file: str | None, code_file: str | None,
           sanitize: bool, seed: int | None, out_dir: str, as_json: bool,
           resilience: int | None) -> None:
    """Check a saved controller against each SPEC, independently of the solver.

    Checks the initial answers, every reachable step against the safety
    guarantees, dead ends, and liveness (no fair cycle avoids a goal). With
    --counter, checks instead that the saved counter-strategy defeats every
    controller: from its initial choices, against every system answer, the
    environment keeps its assumptions and forces a broken guarantee or a play
    that meets every environment goal and misses a system goal for ever.
    A spec with a fallback: block (docs/faults.md) is also checked to let its
    fallback controller take over from every state the controller reaches
    (else the state is named and the outcome is 1). Every SPEC is checked;
    the exit code is the worst outcome: 0 verified, 1 with a counterexample
    or a fallback that cannot take over, 2 bad input, 3 internal error.

    \b
    Examples:
      incsym verify specs/stop_sign.yaml
      incsym verify specs/traffic_light.yaml specs/yield_sign.yaml --out ctl
      incsym verify specs/unrealizable/stop_sign_contradiction.yaml --counter
      incsym verify trivial_un.spc --counter --out results --json
      incsym verify specs/stop_sign.yaml --code ctl/stop_sign.c
      incsym verify specs/traffic_light.yaml --resilience 2
    """
    if ctrl_file and len(spec_files) != 1:
        raise click.UsageError("--controller names the file of one SPEC; give one SPEC")
    if code_file is not None:
        if len(spec_files) != 1 or counter:
            raise click.UsageError("--code checks the code of one SPEC's controller; give one "
                                   "SPEC and no --counter")
        _verify_code(spec_files[0], baseline, fmt, gr1c_init, ctrl_file, out_dir, code_file,
                     sanitize, seed or 0, as_json)
        return
    if sanitize or seed is not None:
        raise click.UsageError("--sanitize and --seed go with --code")
    failures: list[tuple[int, str]] = []
    printed = False
    results: list[dict[str, Any]] = []
    for spec_file in spec_files:
        out = _Captured()
        before = len(failures)
        per_input(failures, functools.partial(
            _verify_one, spec_file, baseline, fmt, gr1c_init, counter, ctrl_file, out_dir,
            resilience, failures, out))
        if out.json is not None:
            results.append(out.json)
        elif len(failures) > before:
            results.append({"file": spec_file, "error": failures[-1][1],
                            "exit_code": failures[-1][0]})
        if out.lines and not as_json:
            click.echo("\n" * printed + "\n".join(out.lines))
            printed = True
    if as_json:  # one document, one entry per SPEC, also for one
        from incsym.jsondoc import dumps

        click.echo(dumps("verify", {"results": results}), nl=False)
    for _, message in failures:
        click.echo(f"Error: {one_line(message)}", err=True)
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
                counter: bool, ctrl_file: str | None, out_dir: str, resilience: int | None,
                failures: list[tuple[int, str]], echo: _Captured) -> None:
    from incsym.errors import ControllerFileError
    from incsym.synth.controller import Controller, controller_path
    from incsym.verify.check import format_counterexample
    from incsym.verify.check import verify as verify_controller

    gr1 = load_any(spec_file, baseline, fmt, gr1c_init)
    synth = command_line("synth", spec_file, baseline=baseline, fmt=fmt, gr1c_init=gr1c_init,
                         out_dir=str(Path(ctrl_file).parent) if ctrl_file else out_dir)
    if counter:
        if resilience is not None:
            raise click.UsageError("--resilience checks a controller; a counter-strategy is "
                                   "checked for the glitch budget it was computed for")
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
    with advise_synth(synth):
        ctrl = Controller.load(path, gr1)
    rep = verify_controller(ctrl, resilience)
    cex = rep.counterexample
    echo.json = {"file": spec_file, "variant": gr1.variant, "controller": str(path),
                 "resilience": ctrl.resilience, "glitches_checked": rep.resilience,
                 "checks": rep.checks, "reachable_states": rep.reachable_states,
                 "seconds": round(rep.seconds, 6), "verified": cex is None,
                 "counterexample": None if cex is None else {"kind": cex.kind,
                                                              "message": cex.message}}
    for name, ok in rep.checks.items():
        echo(f"{name:<16}{'ok' if ok else 'FAILED'}")
    if rep.resilience or ctrl.resilience:
        echo(f"glitches        up to {rep.resilience} steps breaking env_safety, counted by the "
             f"checker (the controller was synthesized for {ctrl.resilience})")
    echo(f"reachable       {rep.reachable_states} closed-loop states")
    echo(f"time            {rep.seconds:.3f}s")
    if rep.counterexample is not None:
        echo(f"counterexample  {rep.counterexample.kind}: {rep.counterexample.message}")
        echo(format_counterexample(ctrl, rep.counterexample))
        failures.append((1, f"{path}: the controller does not satisfy {spec_file}"))
        return
    echo(f"verified        {path} satisfies {spec_file} ({gr1.variant})")
    spec = gr1.spec
    if spec is not None and spec.fallback is not None:
        from incsym.assess.fallback import check_fallback

        _, where = check_fallback(spec, ctrl, gr1.variant)
        echo.json["fallback"] = {"takes_over": where is None, "state": where}
        if where is None:
            echo("fallback        ok: its strategy can take over from every state the "
                 "controller reaches")
        else:
            echo(f"fallback        FAILED: it cannot take over at {where}")
            failures.append((1, f"{spec_file}: the fallback cannot take over at {where} "
                                f"({gr1.variant})"))


def _verify_counter(gr1: Any, spec_file: str, ctrl_file: str | None, out_dir: str,
                    synth: str, failures: list[tuple[int, str]], echo: _Captured) -> None:
    from incsym.certify.store import CertificateFileError, counter_path, load
    from incsym.verify.counter import format_failure
    from incsym.verify.resilience import check_certificate

    path = Path(ctrl_file) if ctrl_file else counter_path(Path(out_dir), gr1)
    if not path.exists():
        raise CertificateFileError(f"{path}: no such counter-strategy; run `{synth}` first "
                                   "(it saves one for an unrealizable spec)")
    with advise_synth(synth):
        cert = load(path, gr1)
    rep = check_certificate(cert.game, cert.init, cert.move, cert.update, cert.memory,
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
    k = cert.game.gr1.resilience
    glitches = f" with up to {k} glitch{'es' if k > 1 else ''}" if k else ""
    echo(f"certified       {path}: {spec_file} is unrealizable ({gr1.variant}){glitches}")


def _verify_code(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
                 ctrl_file: str | None, out_dir: str, code_file: str, sanitize: bool,
                 seed: int, as_json: bool) -> None:
    """`incsym verify SPEC --code FILE`: the exported code against the controller."""
    from incsym.cli.export import check_json, check_line, load_controller
    from incsym.export.equivalence import CodeDiffers, check_code

    gr1 = load_any(spec_file, baseline, fmt, gr1c_init)
    ctrl = load_controller(spec_file, gr1, baseline, fmt, gr1c_init, ctrl_file, out_dir,
                           no_cache=False)
    rep = check_code(ctrl, Path(code_file), spec_file, seed=seed, sanitize=sanitize)
    if as_json:
        from incsym.jsondoc import dumps

        click.echo(dumps("verify", {"results": [{"file": spec_file, "variant": gr1.variant,
                                                 "code": code_file, "target": rep.target,
                                                 **check_json(rep)}]}), nl=False)
    elif rep.difference is None:
        click.echo(f"code       {code_file} ({rep.target})")
        click.echo(f"checked    {check_line(rep)}")
        click.echo(f"verified   {code_file} is the controller of {spec_file} ({gr1.variant})")
    if rep.difference is not None:
        raise CodeDiffers(rep.difference.message)
