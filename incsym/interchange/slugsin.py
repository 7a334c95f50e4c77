"""slugs' bit-level input format `.slugsin`: read it, and write any `GR1Spec` as one.

Format (slugs, ``src/synthesisContextBasics.cpp``): the sections of
`incsym.interchange.slugs`; one Boolean variable per line in ``[INPUT]`` and
``[OUTPUT]``; one prefix formula per line in the others. The conjunction of
the lines of a section is taken; an empty liveness section is ``1``.

slugs' game is Mealy, lets the system win once the environment breaks
``ENV_TRANS``, and is realizable iff every initial input satisfying
``ENV_INIT`` has an output with ``SYS_INIT`` in the winning region
(``GR1Context::checkRealizability``): TuLiP's ``moore=False``,
``plus_one=False``, ``qinit='\\A \\E'``.

`to_slugsin` writes integer variables bit-blasted as slugs' structured slugs
compiler does (``tools/StructuredSlugsParser/compiler.py``): ``x: lo...hi``
becomes ``x@0.lo.hi x@1 .. x@(n-1)``, the little-endian bits of ``x - lo``
with ``n`` the least number with ``2**n > hi - lo``. A formula with shared
parts (an imported file's memory buffers or adders) is written with one memory
buffer, its shared parts stored once and recalled.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Literal

from incsym.interchange.errors import ExportError
from incsym.interchange.foreign import ForeignFormula, ForeignSpec, ForeignVar, build, read_source
from incsym.interchange.slugs import OPERATORS, PART_SECTION, PrefixReader, lines, permission
from incsym.interchange.writers import check_exportable
from incsym.model.spec import PARTS, Part
from incsym.synth.initial import satisfiable
from incsym.translate.formula import (
    Bit,
    BVar,
    Cmp,
    F,
    FAnd,
    FIff,
    FImp,
    FNot,
    FOr,
    Lit,
    Same,
    fold,
    shared,
    variables,
)
from incsym.translate.gr1 import GR1Spec, VarInfo


# --- writing ----------------------------------------------------------------
def nbits(info: VarInfo) -> int:
    """Bits slugs uses for an integer variable: the least n with 2**n > hi - lo."""
    return (info.hi - info.lo).bit_length()


def _valid_name(name: str) -> bool:
    return (bool(name) and name not in OPERATORS and not any(c.isspace() for c in name)
            and "'" not in name and name[0] not in "#[")


def export_names(gr1: GR1Spec) -> dict[str, list[str]]:
    """The slugs names of each variable: itself, or its bits (least significant first)."""

    def names_for(var: str, base: str) -> list[str]:
        info = gr1.variables[var]
        if info.kind == "bool":
            return [base]
        n = nbits(info)
        return [f"{base}@0.{info.lo}.{info.hi}" if i == 0 else f"{base}@{i}" for i in range(n)]

    def assign(use_labels: bool) -> dict[str, list[str]]:
        return {v: names_for(v, info.shown if use_labels and _valid_name(info.shown) else v)
                for v, info in gr1.variables.items()}

    for use_labels in (True, False):
        out = assign(use_labels)
        tokens = [t for ts in out.values() for t in ts]
        if len(set(tokens)) == len(tokens) and all(_valid_name(t) for t in tokens):
            return out
    raise ExportError(f"{gr1.name}: no collision-free slugs names for its variables")


def _bits(names: dict[str, list[str]], var: str, primed: bool) -> list[str]:
    return [b + "'" if primed else b for b in names[var]]


def _chain(op: str, parts: list[list[str]]) -> list[str]:
    unit, zero = (["1"], ["0"]) if op == "&" else (["0"], ["1"])
    if zero in parts:
        return zero
    parts = [p for p in parts if p != unit]
    if not parts:
        return unit
    out: list[str] = []
    for p in parts[:-1]:
        out.append(op)
        out += p
    out += parts[-1]
    return out


def _le(bits: list[str], value: int) -> list[str]:
    """Prefix formula of "the unsigned number `bits` is at most `value`"."""
    if value < 0:
        return ["0"]
    if value >= (1 << len(bits)) - 1:
        return ["1"]
    u = ["1"]  # compares the bits below i, built from the least significant up
    for i, b in enumerate(bits):
        u = ["|", "!", b, *u] if (value >> i) & 1 else ["&", "!", b, *u]
    return u


def _cmp(gr1: GR1Spec, names: dict[str, list[str]], f: Cmp) -> list[str]:
    info = gr1.variables[f.name]
    if info.kind == "bool":
        raise ExportError(f"{gr1.name}: comparison of the Boolean variable {info.shown}")
    bits = _bits(names, f.name, f.primed)
    c = f.value - info.lo
    if f.op == "=":
        if not 0 <= c < (1 << len(bits)):
            return ["0"]
        if not bits:
            return ["1"]
        return _chain("&", [[b] if (c >> i) & 1 else ["!", b] for i, b in enumerate(bits)])
    if f.op == "<=":
        return _le(bits, c)
    assert f.op == ">=", f.op
    if c <= 0:
        return ["1"]
    le = _le(bits, c - 1)
    return {"1": ["0"], "0": ["1"]}.get(" ".join(le), ["!", *le])


def prefix(gr1: GR1Spec, names: dict[str, list[str]], f: F) -> list[str]:
    """The tokens of `f` in slugs' prefix notation.

    Shared composite parts are stored once in a memory buffer ``$ N ...`` (in the
    order they are completed, `f` itself last) and recalled with ``? i``.
    """
    named = shared(f)
    entries: list[list[str]] = []

    def leaf(g: F) -> list[str]:
        match g:
            case Lit(value):
                return ["1" if value else "0"]
            case BVar(name, primed):
                return _bits(names, name, primed)
            case Cmp():
                return _cmp(gr1, names, g)
            case Same(name):
                now, nxt = _bits(names, name, False), _bits(names, name, True)
                if not now:
                    return ["1"]
                return _chain("&", [["!", "^", a, b] for a, b in zip(now, nxt, strict=True)])
            case Bit(name, index, primed):
                bits = _bits(names, name, primed)
                return [bits[index]] if index < len(bits) else ["0"]
        raise AssertionError(g)

    def node(g: F, kids: list[list[str]]) -> list[str]:
        match g:
            case FNot():  # "! ! f" is f (kids[0] is one whole formula)
                out = (kids[0][1:] if kids[0][0] == "!" else
                       {"1": ["0"], "0": ["1"]}.get(" ".join(kids[0]), ["!", *kids[0]]))
            case FAnd():
                out = _chain("&", kids)
            case FOr():
                out = _chain("|", kids)
            case FImp():
                out = ["|", "!", *kids[0], *kids[1]]
            case FIff():
                out = ["!", "^", *kids[0], *kids[1]]
            case _:
                raise AssertionError(g)
        if id(g) in named and len(out) > 1:  # stored once, recalled where used
            entries.append(out)
            return ["?", str(len(entries) - 1)]
        return out

    body = fold(f, leaf, node)
    if not entries:
        return body
    return ["$", str(len(entries) + 1), *(t for e in entries for t in e), *body]


def to_slugsin(gr1: GR1Spec) -> str:
    """slugsin text of `gr1`: the same game under slugs' semantics, integers bit-blasted.

    Requires the peers' semantics (moore=False, plus_one=False) and an initial
    condition slugs has (qinit '\\A \\E'; not gr1c's ALL_INIT), and an
    `env_init` over environment variables only (slugs' ``ENV_INIT`` rule).
    A spec read under gr1c's default rule whose SYSINIT cannot hold (realizable
    for gr1c: no initial state) gets ``ENV_INIT`` ``0``: no initial state in
    slugs either (`incsym.interchange.writers`).
    """
    check_exportable(gr1, "slugs")
    if gr1.init_rule == "gr1c_all_init" or gr1.settings.qinit != "\\A \\E":
        raise ExportError(f"{gr1.name}: slugs decides realizability for every initial input "
                          f"with some initial output (qinit '\\A \\E'); this spec has "
                          f"{_init_name(gr1)}")
    no_start = gr1.init_rule == "gr1c" and not satisfiable(gr1, "sys_init")
    names = export_names(gr1)
    lines = [f"# {gr1.name} ({gr1.variant}), written by incsym from {gr1.file or gr1.name}",
             "# slugs semantics: Mealy; the system wins once the environment breaks ENV_TRANS"]
    for v, info in gr1.variables.items():
        if info.kind == "int":
            bits = " ".join(names[v]) or "(no bits: one value)"
            lines.append(f"# {info.shown}: {info.lo}..{info.hi} as {bits} "
                         f"(the bits of {info.shown} - {info.lo}, least significant first)")
    for section, owner in (("[INPUT]", "env"), ("[OUTPUT]", "sys")):
        lines += ["", section]
        lines += [b for v, info in gr1.variables.items() if info.owner == owner
                  for b in names[v]]
    for part in PARTS:
        lines += ["", f"[{PART_SECTION[part]}]"]
        for t in gr1.part(part):
            if part == "env_init":
                bad = [v for v, p in variables(t.formula) if gr1.variables[v].owner != "env"]
                if bad:
                    raise ExportError(
                        f"{gr1.name}: slugs' ENV_INIT may mention only input (environment) "
                        f"variables; {t.origin} mentions {gr1.label(bad[0])}")
            lines.append("# " + " ".join(f"{part}: {t.origin}".split()))
            lines.append(" ".join(prefix(gr1, names, t.formula)))
        if part == "env_init" and no_start:
            lines += ["# gr1c's ALL_ENV_EXIST_SYS_INIT: SYSINIT cannot hold, so gr1c finds no "
                      "initial state and calls the spec realizable; ENV_INIT 0 says the same "
                      "to slugs", "0"]
    return "\n".join(lines) + "\n"


def _init_name(gr1: GR1Spec) -> str:
    if gr1.init_rule == "gr1c_all_init":
        return "gr1c's ALL_INIT"
    return f"qinit '{gr1.settings.qinit}'"


# --- reading ----------------------------------------------------------------
def parse_slugsin(text: str, file: str) -> ForeignSpec:
    """Read slugsin text; every fault is an `InterchangeError` at its line and column."""
    declared: dict[str, ForeignVar] = {}
    taken: set[str] = set()  # slugs' variable names: each declared one and its primed twin

    def atom(tok: str, line: int, col: int, part: Part) -> F:
        if tok in declared:
            name, primed = tok, False
        elif tok.endswith("'") and tok[:-1] in declared:
            name, primed = tok[:-1], True
        else:
            raise reader.error(line, col, f'undeclared variable "{tok}"; declared: '
                               f"{', '.join(declared) or '(none)'}")
        why = permission(part, declared[name].owner, primed, tok)
        if why:
            raise reader.error(line, col, why)
        return BVar(name, primed)

    reader = PrefixReader(file, atom)
    formulas: list[ForeignFormula] = []
    counts: dict[str, int] = {}
    for ln in lines(text, file):
        if ln.part is None:
            name = ln.text
            if name in taken or name + "'" in taken:
                raise reader.error(ln.lineno, ln.col, f'variable "{name}" declared twice (slugs '
                                   "also names the next value of each variable with a \"'\": "
                                   f'"{name}\'")')
            owner: Literal["env", "sys"] = "env" if ln.section == "[INPUT]" else "sys"
            declared[name] = ForeignVar(name, owner, "bool", line=ln.lineno)
            taken.update((name, name + "'"))
            continue
        counts[ln.section] = counts.get(ln.section, 0) + 1
        f = reader.formula(ln.raw, ln.lineno, ln.part)
        formulas.append(ForeignFormula(ln.part, f, ln.section[1:-1], counts[ln.section],
                                       ln.lineno, ln.text))
    return ForeignSpec(Path(file).stem, file, hashlib.sha256(text.encode()).hexdigest(),
                       "slugsin", "slugs", "qinit", "\\A \\E", list(declared.values()),
                       formulas)


def load_slugsin(path: str | Path) -> GR1Spec:
    """The `GR1Spec` of a slugsin file."""
    return build(parse_slugsin(read_source(path), str(path)))
