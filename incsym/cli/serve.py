"""`incsym serve`: a controller behind a JSON line protocol, on stdin or a loopback socket."""

from __future__ import annotations

import sys

import click

from incsym.cli.command import Command
from incsym.cli.common import load_any
from incsym.cli.failures import command_errors
from incsym.cli.options import (
    BASELINE,
    FORMAT,
    GR1C_INIT,
    NO_CACHE,
    QUIET,
    VERBOSE,
    out_option,
)


@click.command(cls=Command)
@click.argument("spec_file", metavar="SPEC|CONTROLLER", type=click.Path(dir_okay=False))
@BASELINE
@FORMAT
@GR1C_INIT
@click.option("--controller", "ctrl_file", type=click.Path(dir_okay=False),
              help="The controller to serve, saved by `incsym synth` (default: the one in "
              "--out, else synthesize now).")
@out_option("Where `incsym synth` saved controllers.")
@click.option("--socket", "port", type=click.IntRange(0, 65535), metavar="PORT",
              help="Serve on the loopback TCP port PORT (127.0.0.1; 0: a free port) instead "
              "of stdin/stdout; every connection is its own session. Prints `listening "
              "127.0.0.1:PORT` once ready, and runs until Ctrl-C or SIGTERM.")
@NO_CACHE
@QUIET
@VERBOSE
@command_errors
def serve(spec_file: str, baseline: bool, fmt: str | None, gr1c_init: str | None,
          ctrl_file: str | None, out_dir: str, port: int | None, no_cache: bool) -> None:
    """Serve the controller of SPEC over a line protocol, for any robot stack.

    Given a CONTROLLER file that `incsym synth` saved (`*.controller.json`)
    instead of a SPEC, serves that controller, with the spec and variant its
    header names (the spec file must still be where synth read it, with the
    same content).

    Each request line is one JSON perception in the spec's terms, as a trace
    step (`{"sign": "sign_red@c3"}`); each answer line is one JSON object: the
    status (ok, violation, no_answer or error), the step, the knowledge, the
    actions, the goal counter and the monitor's verdict with the broken
    environment assumptions. A refused perception leaves the controller's
    state as it was; a malformed line is answered with status error and the
    session goes on. The messages' JSON Schemas: `incsym schema
    serve-request` and `incsym schema serve-answer`; docs/deploy.md has a
    ROS 2 node.

    \b
    Examples:
      incsym serve specs/stop_sign.yaml                # JSON lines on stdin and stdout
      incsym serve specs/stop_sign.yaml --socket 7878
      incsym serve specs/yield_sign.yaml --out ctl     # the controller synth saved there
      incsym serve ctl/yield_sign.incremental.controller.json --socket 0
    """
    from incsym.cli.export import load_controller
    from incsym.play.serve import serve_stream, serve_tcp

    if spec_file.endswith(".controller.json"):
        if ctrl_file or baseline or fmt or gr1c_init:
            raise click.UsageError("a CONTROLLER names its spec and variant: give no "
                                   "--controller, --baseline, --from or --gr1c-init with it")
        ctrl_file = spec_file
        spec_file, baseline, gr1c_init = spec_of_controller(spec_file)
    gr1 = load_any(spec_file, baseline, fmt, gr1c_init)
    ctrl = load_controller(spec_file, gr1, baseline, fmt, gr1c_init, ctrl_file, out_dir,
                           no_cache)
    _ = ctrl.stepper  # compile the relations before the first request
    if port is None:
        serve_stream(ctrl, sys.stdin.buffer, sys.stdout.buffer)
        return

    def ready(actual: int) -> None:
        click.echo(f"listening 127.0.0.1:{actual}")
        sys.stdout.flush()

    serve_tcp(ctrl, port, ready)


def spec_of_controller(path: str) -> tuple[str, bool, str | None]:
    """The spec file, --baseline and --gr1c-init a saved controller's header names."""
    import json
    from pathlib import Path

    from incsym.errors import ControllerFileError

    try:
        header = json.loads(Path(path).read_bytes()[:64 * 1024 * 1024])
    except FileNotFoundError:
        raise ControllerFileError(f"{path}: no such controller") from None
    except (OSError, ValueError) as exc:
        raise ControllerFileError(f"{path}: not an incsym controller ({exc})") from None
    spec = header.get("spec_file") if isinstance(header, dict) else None
    variant = header.get("variant") if isinstance(header, dict) else None
    if not isinstance(spec, str) or not spec or not isinstance(variant, str):
        raise ControllerFileError(f"{path}: not an incsym controller (no spec_file and variant "
                                  "in its header)")
    if not Path(spec).is_file():
        raise ControllerFileError(f"{path}: names its spec {spec}, which is not there (from "
                                  "this folder); give the spec: `incsym serve SPEC "
                                  f"--controller {path}`")
    return spec, variant == "baseline", "ALL_INIT" if variant == "gr1c_all_init" else None
