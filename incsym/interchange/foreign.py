"""From a parsed gr1c or slugs file to incsym's `GR1Spec`.

The parsers hand over the file's variables and formulas under the file's own
names. `build` then

- maps every name to a collision-free internal name ``v<i>_<name>`` (the file
  may use names such as ``X``, ``next`` or ``x_0`` that clash with omega's
  keywords or with the bit names omega generates), keeping the file's name as
  the variable's label for every message, trace and output;
- enforces each declared integer range: ``lo <= x <= hi`` in the owner's init
  and, primed, in the owner's safety, as gr1c's ``expand_nonbool_GR1`` and the
  structured slugs compiler do (omega's bit encoding alone admits every bit
  pattern);
- turns a liveness formula that mentions next values (slugs allows
  ``[]<>`` over a step) into a state goal on an auxiliary system variable
  ``m<k>`` with the monitor ``m<k>' <-> phi(v, v')`` in `sys_safety`: the
  variable records whether the step just taken satisfied the formula, so
  ``[]<> m<k>`` holds exactly when infinitely many steps satisfy it.

Every formula keeps its origin: the section, its number in the section and
its line in the file.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from incsym.errors import Location
from incsym.interchange.errors import InterchangeError
from incsym.model.spec import Part, Settings
from incsym.translate.formula import (
    Bit,
    BVar,
    Cmp,
    F,
    FIff,
    Same,
    conj,
    map_leaves,
    prime,
)
from incsym.translate.formula import variables as formula_variables
from incsym.translate.gr1 import GR1Spec, InitRule, Origin, Tagged, VarInfo

_UNSAFE = re.compile(r"[^A-Za-z0-9_]")


@dataclass(frozen=True)
class ForeignVar:
    """A declared variable under the file's own name."""

    name: str
    owner: Literal["env", "sys"]
    kind: Literal["bool", "int"]
    lo: int = 0
    hi: int = 1
    line: int = 0


@dataclass(frozen=True)
class ForeignFormula:
    """One conjunct of a section, over the file's own names."""

    part: Part
    formula: F
    section: str  # the file's section name, e.g. SYSTRANS or SYS_LIVENESS
    index: int  # 1-based number within the section
    line: int
    text: str  # the formula as written


@dataclass
class ForeignSpec:
    """A parsed gr1c or slugs file."""

    name: str
    file: str
    sha256: str
    fmt: str  # gr1c | slugsin | structuredslugs
    variant: str  # gr1c | gr1c_all_init | slugs
    init_rule: InitRule
    qinit: str
    variables: list[ForeignVar]
    formulas: list[ForeignFormula]


def read_source(path: str | Path) -> str:
    """The text of a foreign spec file (a file that is not UTF-8 is a located error)."""
    from incsym.model.yamlsrc import read_input

    raw = read_input(Path(path))  # at most the input limit, before parsing
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        col = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise InterchangeError(str(path), line, col, "not a text file (invalid UTF-8 byte "
                               f"0x{raw[exc.start]:02x})") from None


def rename(f: F, names: dict[str, str]) -> F:
    """`f` with every variable renamed through `names` (shared parts stay shared)."""
    def leaf(g: F) -> F:
        match g:
            case BVar(name, primed):
                return BVar(names[name], primed)
            case Cmp(name, op, value, primed):
                return Cmp(names[name], op, value, primed)
            case Same(name):
                return Same(names[name])
            case Bit(name, index, primed):
                return Bit(names[name], index, primed)
        return g

    return map_leaves(f, leaf)


def internal_names(names: list[str]) -> dict[str, str]:
    """Collision-free omega identifiers ``v<i>_<name>`` for the file's names.

    The index before the first underscore makes them unique, and no name can
    equal a bit name ``v<i>_<name>_<k>`` of another variable (its index differs).
    """
    return {n: f"v{i}_{_UNSAFE.sub('_', n)}" for i, n in enumerate(names)}


def build(fs: ForeignSpec) -> GR1Spec:
    """The `GR1Spec` of a parsed file (see the module docstring)."""
    names = internal_names([v.name for v in fs.variables])
    variables: dict[str, VarInfo] = {}
    out: list[Tagged] = []
    for v in fs.variables:
        owner, kind = v.owner, v.kind
        variables[names[v.name]] = VarInfo(names[v.name], owner, kind, v.lo, v.hi,
                                           label=v.name)
        if kind != "int":
            continue
        n = names[v.name]
        rng = (Cmp(n, "=", v.lo) if v.lo == v.hi
               else conj([Cmp(n, ">=", v.lo), Cmp(n, "<=", v.hi)]))
        o = Origin("domain", v.name, Location(fs.file, v.line, ""), f"{v.lo}..{v.hi}")
        out.append(Tagged("env_init" if owner == "env" else "sys_init", rng, o))
        out.append(Tagged("env_safety" if owner == "env" else "sys_safety", prime(rng), o))
    aux = 0
    for ff in fs.formulas:
        f = rename(ff.formula, names)
        label = f"{ff.section}#{ff.index}"
        loc = Location(fs.file, ff.line, "")
        origin = Origin("source", label, loc, ff.text)
        if ff.part in ("env_prog", "sys_prog") and any(p for _, p in formula_variables(f)):
            m = f"m{aux}"
            aux += 1
            variables[m] = VarInfo(m, "sys", "bool", label=f"[{label}]", aux=True)
            out.append(Tagged("sys_safety", FIff(BVar(m, True), f),
                              Origin("monitor", label, loc,
                                     f"[{label}] records whether a step satisfies {ff.text}")))
            f = BVar(m)
        out.append(Tagged(ff.part, f, origin))
    return GR1Spec(fs.name, fs.variant, variables, out,
                   Settings(moore=False, plus_one=False, qinit=fs.qinit), None, {},
                   fs.file, fs.sha256, fs.fmt, fs.init_rule)

