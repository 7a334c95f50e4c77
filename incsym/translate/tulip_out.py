"""Emit the neutral GR(1) spec as a `tulip.spec.GRSpec` and as plain text."""

from __future__ import annotations

from typing import Any

from incsym.model.spec import PARTS
from incsym.quiet import import_tulip
from incsym.translate.gr1 import GR1Spec


def to_grspec(gr1: GR1Spec, expand_same: bool = False,
              names: dict[str, str] | None = None) -> Any:
    """Return the TuLiP `GRSpec` (settings moore, plus_one, qinit set explicitly).

    With `expand_same`, ``x' = x`` becomes a disjunction over x's values, for
    back ends (gr1c, gr1py) whose grammar compares variables only to numbers.
    `names` renames variables (gr1py gets ``yield_kw`` for ``yield``,
    `incsym.names.gr1py_names`).
    """
    from incsym.translate import formula

    tspec, _ = import_tulip()
    names = names or {}
    env_vars: dict[str, Any] = {}
    sys_vars: dict[str, Any] = {}
    for name, info in gr1.variables.items():
        dom: Any = "boolean" if info.kind == "bool" else (info.lo, info.hi)
        (env_vars if info.owner == "env" else sys_vars)[names.get(name, name)] = dom
    ranges = {n: (v.lo, v.hi) for n, v in gr1.variables.items() if v.kind == "int"}

    def text(t: Any) -> str:
        f = formula.expand_bits(t.formula, ranges)  # TuLiP has no bits of integers
        if expand_same:
            f = formula.expand_same(f, ranges)
        size = formula.tree_size(f)
        if size > formula.TEXT_NODES:
            from incsym.errors import IncsymError

            raise IncsymError(f"{gr1.file or gr1.name}: {t.origin} is {size} operators written "
                              f"out, more than the {formula.TEXT_NODES} incsym hands to TuLiP "
                              "(TuLiP's text has no shared subformulas); use the omega engine")
        return formula.to_text(f, names=names)

    parts = {p: [text(t) for t in gr1.part(p)] for p in PARTS}
    return tspec.GRSpec(
        env_vars=env_vars,
        sys_vars=sys_vars,
        env_init=parts["env_init"],
        env_safety=parts["env_safety"],
        env_prog=parts["env_prog"],
        sys_init=parts["sys_init"],
        sys_safety=parts["sys_safety"],
        sys_prog=parts["sys_prog"],
        moore=gr1.settings.moore,
        plus_one=gr1.settings.plus_one,
        qinit=gr1.settings.qinit,
    )


def to_text(gr1: GR1Spec) -> str:
    """Human-readable GR(1) spec: variables, settings, then each part with origins."""
    from incsym.translate import formula

    s = gr1.settings
    lines = [
        f"-- incsym GR(1) spec: {gr1.name} ({gr1.variant})",
        f"-- settings: moore={s.moore} plus_one={s.plus_one} qinit={s.qinit}",
        "-- variables",
    ]
    labels = {v: i.label for v, i in gr1.variables.items() if i.label}
    if gr1.source_format != "yaml":
        lines[0] += f" read from {gr1.source_format} {gr1.file}; variables by the file's names"
    for info in gr1.variables.values():
        shown = info.shown
        note = "  -- monitor of a liveness formula over next values" if info.aux else ""
        if info.kind == "bool":
            lines.append(f"{info.owner} {shown} : boolean{note}")
        elif info.values:
            names = ", ".join(f"{i}={v}" for i, v in enumerate(info.values))
            lines.append(f"{info.owner} {shown} : {info.lo}..{info.hi}  -- {names}")
        else:
            lines.append(f"{info.owner} {shown} : {info.lo}..{info.hi}")
    for p in PARTS:
        items = gr1.part(p)
        lines.append(f"-- {p} ({len(items)})")
        for t in items:
            lines.append(t.text if not labels else formula.to_text(t.formula, names=labels))
            lines.append(f"    -- {t.origin}")
    return "\n".join(lines) + "\n"


def to_json(gr1: GR1Spec) -> str:
    """Machine-readable GR(1) spec with origins."""
    s = gr1.settings
    payload = {
        "name": gr1.name,
        "variant": gr1.variant,
        "settings": {"moore": s.moore, "plus_one": s.plus_one, "qinit": s.qinit},
        "variables": {
            k: {"owner": v.owner, "type": v.kind, "lo": v.lo, "hi": v.hi,
                "values": list(v.values), **({"label": v.label} if v.label else {}),
                **({"aux": True} if v.aux else {})}
            for k, v in gr1.variables.items()
        },
        "formulas": [
            {"part": t.part, "formula": t.text, "origin": t.origin.to_json()}
            for t in gr1.formulas
        ],
        "sha256": gr1.digest(),
    }
    from incsym.jsondoc import dumps

    return dumps("spec", payload)
