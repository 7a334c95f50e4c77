"""Helpers of several commands: loading a spec file, advice as command lines, writing."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from incsym.cli.options import DEFAULT_OUT


def jobs_or_cores(jobs: int | None) -> int:
    from incsym.sim.simulate import available_cores

    return available_cores() if jobs is None else jobs


def variant_of(baseline: bool) -> Any:
    return "baseline" if baseline else "incremental"


def load_any(spec_file: str, baseline: bool, fmt: str | None = None,
          gr1c_init: str | None = None) -> Any:
    """The GR1Spec of any spec file (YAML, gr1c, slugsin, structured slugs)."""
    from incsym.interchange import load_gr1

    return load_gr1(spec_file, variant_of(baseline), fmt, gr1c_init)


def command_line(name: str, *args: str, baseline: bool = False, fmt: str | None = None,
                 gr1c_init: str | None = None, out_dir: str | None = None) -> str:
    """An `incsym` command line to print as advice: it runs as printed (paths quoted).

    Carries the options that decide which game is meant (--baseline, --from,
    --gr1c-init) and --out when it is not the default folder.
    """
    import shlex

    words = ["incsym", name, *args]
    if baseline:
        words.append("--baseline")
    if fmt:
        words += ["--from", fmt]
    if gr1c_init:
        words += ["--gr1c-init", gr1c_init.upper()]
    if out_dir is not None and Path(out_dir) != Path(DEFAULT_OUT):
        words += ["--out", out_dir]
    return shlex.join(words)


AGAIN = "run `incsym synth` again"  # the library's advice, made concrete by `advise_synth`


class advise_synth:
    """Turn a saved file's "run `incsym synth` again" into the command that remakes it.

    `command` is the full `incsym synth` line (`command_line`), with the --out
    folder that holds the file.
    """

    def __init__(self, command: str) -> None:
        self.command = command

    def __enter__(self) -> None:
        return None

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 _tb: Any) -> None:
        from incsym.errors import IncsymError

        if isinstance(exc, IncsymError) and AGAIN in str(exc):
            new = type(exc)(str(exc).replace(AGAIN, f"run `{self.command}` again"))
            raise new from None


def check_output_file(output: str | None, *inputs: str) -> None:
    """Refuse ``-o FILE`` before any work is done: a file `atomic.output_target` would
    refuse, among them one of `inputs` (recorded as inputs first) or an input read so far."""
    if output is None:
        return
    from incsym.atomic import output_target
    from incsym.inputs import note_input

    for path in inputs:
        note_input(Path(path))
    output_target(Path(output))


def write_or_print(text: str, output: str | None) -> None:
    """Print `text`, or write it to `output` (atomically) and say so."""
    if output is None:
        click.echo(text, nl=False)
        return
    from incsym.atomic import atomic_write_text

    atomic_write_text(Path(output), text)
    click.echo(f"wrote {output}")
