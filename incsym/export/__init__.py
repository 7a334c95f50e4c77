"""`incsym export`: a verified controller as standalone C or Python code.

* `tables.py`: `build_tables` turns a `Controller` into fixed-size decision
  tables (strategy, answers, monitor), the input of every target;
* `c.py`: the C99 header/source pair (libc only, no allocation);
* `python.py`: one module that imports only the standard library;
* `cnames.py`: C identifiers (mangling of reserved names), literals;
* `equivalence.py`: `check_code`, the code against `Controller.step` on the
  closed loop's reachable pairs and on perceptions the assumptions forbid.

`export_code` writes the files (a consistent set: the C pair is published
at once) after checking the code against the controller, so code that is not
the controller is never written.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

from incsym.atomic import OutputSet, atomic_write_text
from incsym.export import c as c_target
from incsym.export import python as py_target
from incsym.export.equivalence import CodeReport, check_code
from incsym.export.tables import MAX_NODES, MAX_STATE_BITS, ExportError, Tables, build_tables
from incsym.synth.controller import Controller

__all__ = ["MAX_NODES", "MAX_STATE_BITS", "TARGETS", "ExportError", "Exported", "export_code",
           "file_names", "render"]

TARGETS = ("c", "python")


@dataclass
class Exported:
    """What `export_code` wrote, and how it was checked."""

    files: list[Path]
    tables: Tables
    report: CodeReport | None  # None with check=False


def render(ctrl: Controller, target: str) -> tuple[Tables, dict[str, str]]:
    """The tables and the files' texts by file name (`ExportError` for a bad target)."""
    if target not in TARGETS:
        raise ExportError(f'unknown target "{target}"; targets: {", ".join(TARGETS)}')
    tables = build_tables(ctrl, target)
    if target == "c":
        header, source, prefix = c_target.render(tables)
        return tables, {f"{prefix}.c": source, f"{prefix}.h": header}
    text, name = py_target.render(tables)
    return tables, {f"{name}.py": text}


def file_names(texts: dict[str, str], output: Path | None) -> dict[str, str]:
    """The files' names under `-o FILE` (the main file's name; a C header beside it
    with its stem), or as generated."""
    if output is None:
        return dict(texts)
    main = next(iter(texts))
    out = {output.name: texts[main]}
    for name, text in texts.items():
        if name != main:
            out[output.stem + Path(name).suffix] = text
    if len(texts) > 1:  # the source includes its header by name
        old = f'#include "{Path(next(n for n in texts if n != main)).name}"'
        out[output.name] = out[output.name].replace(
            old, f'#include "{output.stem}.h"', 1)
    return out


def export_code(ctrl: Controller, target: str, spec_file: str, *, out_dir: Path | None = None,
                output: Path | None = None, check: bool = True, seed: int = 0,
                limit: int | None = None, monitor: int | None = None) -> Exported:
    """Write `ctrl` as `target` code into `out_dir` (or as the file `output`).

    With `check` (the default) the code is first written to a private folder and
    compared with the controller (`check_code`); a difference is returned in the
    report and nothing is written.
    """
    from incsym.export import equivalence

    tables, texts = render(ctrl, target)
    texts = file_names(texts, output)
    report = None
    if check:
        with tempfile.TemporaryDirectory(prefix="incsym-export-") as tmp:
            for name, text in texts.items():
                (Path(tmp) / name).write_text(text)
            main = Path(tmp) / next(iter(texts))
            try:
                report = check_code(ctrl, main, spec_file, seed=seed,
                                    limit=equivalence.LIMIT if limit is None else limit,
                                    monitor=equivalence.MONITOR if monitor is None else monitor)
            except equivalence.CompileError as exc:
                # name the file as it would be written, never the private folder
                where = str(output.parent if output is not None else out_dir or Path("."))
                text = str(exc).replace(tmp, where)
                if exc.refused:  # incsym's own code does not compile: a bug
                    raise equivalence.CodeMismatch(
                        f"{text}; this is a bug in incsym: nothing was written") from None
                raise equivalence.CompileError(text) from None
        if report.difference is not None:
            return Exported([], tables, report)
        report.file = (output if output is not None else
                       (out_dir or Path(".")) / next(iter(texts)))
    if output is not None and len(texts) == 1:
        atomic_write_text(output, texts[output.name])
        return Exported([output], tables, report)
    folder = output.parent if output is not None else (out_dir or Path("."))
    # one set per target and file stem: the C pair and the Python module of a spec
    # live side by side (a set's publish replaces that set's earlier members only)
    set_name = f"{Path(next(iter(texts))).stem}.{target}-code"
    with OutputSet(folder, set_name) as out:
        for name, text in texts.items():
            out.write_text(name, text)
        written = out.publish()
    return Exported(written, tables, report)
