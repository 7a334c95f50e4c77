"""Interchange with the peer GR(1) tools: read gr1c and slugs files, write them.

`load_gr1` is the one entry point for every spec file a command takes: an
incsym YAML spec (translated for the incremental or the baseline car), a
gr1c ``.spc``, a slugs ``.slugsin`` or a structured slugs ``.structuredslugs``
file. The format comes from the file's extension unless given.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from incsym.errors import IncsymError

if TYPE_CHECKING:
    from incsym.translate.gr1 import GR1Spec

from incsym.interchange.formats import EXPORT_FORMATS, EXTENSIONS, FORMATS, GR1C_INITS

__all__ = ["EXPORT_FORMATS", "EXTENSIONS", "FORMATS", "GR1C_INITS", "check_state_bits",
           "detect_format", "export", "load_gr1"]


def detect_format(path: str | Path, fmt: str | None = None) -> str:
    """`fmt`, or the format the extension of `path` names."""
    if fmt is not None:
        if fmt not in FORMATS:
            raise IncsymError(f"unknown format {fmt!r}; formats: {', '.join(FORMATS)}")
        return fmt
    ext = Path(path).suffix.lower()
    if ext in EXTENSIONS:
        return EXTENSIONS[ext]
    known = ", ".join(f"{e} ({f})" for e, f in EXTENSIONS.items())
    raise IncsymError(f"{path}: cannot tell the format from the extension {ext or '(none)'!r}; "
                      f"known extensions: {known}; or give --from "
                      f"{'|'.join(FORMATS)}")


def load_gr1(path: str | Path, variant: str = "incremental", fmt: str | None = None,
             gr1c_init: str | None = None) -> GR1Spec:
    """The `GR1Spec` of any spec file (YAML, gr1c, slugsin, structured slugs).

    `variant` (``incremental``/``baseline``) applies to YAML specs only;
    `gr1c_init` (ALL_ENV_EXIST_SYS_INIT, the default, or ALL_INIT) to gr1c
    files only.
    """
    kind = detect_format(path, fmt)
    if gr1c_init is not None:
        gr1c_init = gr1c_init.upper()
        if gr1c_init not in GR1C_INITS:
            raise IncsymError(f"unknown gr1c initial condition {gr1c_init!r}; give "
                              f"{' or '.join(GR1C_INITS)}")
        if kind != "gr1c":
            raise IncsymError(f"{path}: --gr1c-init applies to gr1c files (.spc); this is a "
                              f"{kind} file")
    if kind == "yaml":
        from incsym.model import load_spec
        from incsym.translate import translate

        if variant not in ("incremental", "baseline"):
            raise ValueError(variant)
        return translate(load_spec(path), "baseline" if variant == "baseline" else "incremental")
    if variant == "baseline":
        raise IncsymError(f"{path}: --baseline applies to incsym's YAML specs (refinement trees); "
                          f"this is a {kind} file")
    if kind == "gr1c":
        from incsym.interchange.gr1c import load_gr1c

        return check_state_bits(load_gr1c(path, gr1c_init or "ALL_ENV_EXIST_SYS_INIT"))
    if kind == "slugsin":
        from incsym.interchange.slugsin import load_slugsin

        return check_state_bits(load_slugsin(path))
    from incsym.interchange.structured import load_structuredslugs

    return check_state_bits(load_structuredslugs(path))


def export(gr1: GR1Spec, fmt: str) -> str:
    """`gr1` as slugsin or gr1c text, with the same verdict under the target's rules.

    What both writers share is in `incsym.interchange.writers`.
    """
    if fmt == "slugsin":
        from incsym.interchange.slugsin import to_slugsin

        return to_slugsin(gr1)
    if fmt == "gr1c":
        from incsym.interchange.gr1c import to_gr1c

        return to_gr1c(gr1)
    raise ValueError(fmt)


def check_state_bits(gr1: GR1Spec) -> GR1Spec:
    """`gr1`, or an error if its state bits exceed the budget, naming the widest variables.

    For games read from gr1c or slugs files; a YAML spec is checked at load
    (`incsym.model.loader`), before translation.
    """
    from incsym.errors import Location, SpecError
    from incsym.limits import current

    budget = current().max_state_bits
    total = gr1.bits()
    if total <= budget:
        return gr1
    widths = sorted(((1 if v.kind == "bool" else max(1, (v.hi - v.lo).bit_length()), name)
                     for name, v in gr1.variables.items()), key=lambda e: (-e[0], e[1]))
    top = ", ".join(f"{gr1.label(n)} {b}" for b, n in widths[:3])
    raise SpecError(Location(gr1.file, 0, ""), f"the game needs {total} state bits, more than "
                    f"the budget of {budget}, over {len(widths)} variables (widest: {top}); "
                    "raise the budget with `incsym --max-state-bits N ...` (or "
                    "INCSYM_MAX_STATE_BITS)")

