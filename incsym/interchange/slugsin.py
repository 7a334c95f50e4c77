"""slugs' bit-level input format `.slugsin`: read it, and write any `GR1Spec` as one.

Format (slugs, ``src/synthesisContextBasics.cpp``): sections ``[INPUT]``,
``[OUTPUT]``, ``[ENV_INIT]``, ``[SYS_INIT]``, ``[ENV_TRANS]``, ``[SYS_TRANS]``,
``[ENV_LIVENESS]``, ``[SYS_LIVENESS]``; one Boolean variable per line in the
first two; one formula per line in the others, in prefix notation over ``!``,
``&``, ``|``, ``^``, the constants ``0``, ``1``, variables and primed
variables (``x'``), and memory buffers ``$ N f0 .. f(N-1)`` (the value of the
last formula) with recalls ``? i``. Lines starting with ``#`` are comments. The
conjunction of the lines of a section is taken; an empty liveness section is
``1``. Which variables each section may use is slugs' own rule:

    ENV_INIT      input
    SYS_INIT      input, output
    ENV_TRANS     input, output, next input
    SYS_TRANS     everything
    *_LIVENESS    everything (a liveness formula may mention next values)

slugs' game is Mealy, lets the system win once the environment breaks
``ENV_TRANS``, and is realizable iff every initial input satisfying
``ENV_INIT`` has an output with ``SYS_INIT`` in the winning region
(``GR1Context::checkRealizability``): TuLiP's ``moore=False``,
``plus_one=False``, ``qinit='\\A \\E'``.

`to_slugsin` writes integer variables bit-blasted as slugs' structured slugs
compiler does (``tools/StructuredSlugsParser/compiler.py``): ``x: lo...hi``
becomes ``x@0.lo.hi x@1 .. x@(n-1)``, the little-endian bits of ``x - lo``
with ``n`` the least number with ``2**n > hi - lo``.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Literal

from incsym.interchange.errors import ExportError, InterchangeError
from incsym.interchange.foreign import (
    ForeignFormula,
    ForeignSpec,
    ForeignVar,
    build,
    read_source,
)
from incsym.model.spec import PARTS, Part
from incsym.translate.formula import (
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
    conj,
    disj,
    variables,
)
from incsym.translate.gr1 import GR1Spec, VarInfo

SECTIONS: dict[str, Part | None] = {
    "[INPUT]": None,
    "[OUTPUT]": None,
    "[ENV_INIT]": "env_init",
    "[SYS_INIT]": "sys_init",
    "[ENV_TRANS]": "env_safety",
    "[SYS_TRANS]": "sys_safety",
    "[ENV_LIVENESS]": "env_prog",
    "[SYS_LIVENESS]": "sys_prog",
}
PART_SECTION = {p: s[1:-1] for s, p in SECTIONS.items() if p is not None}
# (owner, primed) pairs each section may mention
ALLOWED: dict[Part, set[tuple[str, bool]]] = {
    "env_init": {("env", False)},
    "sys_init": {("env", False), ("sys", False)},
    "env_safety": {("env", False), ("sys", False), ("env", True)},
    "sys_safety": {("env", False), ("sys", False), ("env", True), ("sys", True)},
    "env_prog": {("env", False), ("sys", False), ("env", True), ("sys", True)},
    "sys_prog": {("env", False), ("sys", False), ("env", True), ("sys", True)},
}
_OPERATORS = {"|", "&", "^", "!", "0", "1", "$", "?"}
MAX_TREE = 200_000  # operators a formula may expand to after memory recalls
MAX_NESTING = 500  # pending operators of one prefix formula


# --- writing ----------------------------------------------------------------
def nbits(info: VarInfo) -> int:
    """Bits slugs uses for an integer variable: the least n with 2**n > hi - lo."""
    return (info.hi - info.lo).bit_length()


def _valid_name(name: str) -> bool:
    return (bool(name) and name not in _OPERATORS and not any(c.isspace() for c in name)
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
    """The tokens of `f` in slugs' prefix notation."""
    match f:
        case Lit(value):
            return ["1" if value else "0"]
        case BVar(name, primed):
            return _bits(names, name, primed)
        case Cmp():
            return _cmp(gr1, names, f)
        case Same(name):
            now, nxt = _bits(names, name, False), _bits(names, name, True)
            if not now:
                return ["1"]
            return _chain("&", [["!", "^", a, b] for a, b in zip(now, nxt, strict=True)])
        case FNot(arg):
            inner = prefix(gr1, names, arg)
            return {"1": ["0"], "0": ["1"]}.get(" ".join(inner), ["!", *inner])
        case FAnd(args):
            return _chain("&", [prefix(gr1, names, a) for a in args])
        case FOr(args):
            return _chain("|", [prefix(gr1, names, a) for a in args])
        case FImp(left, right):
            return ["|", "!", *prefix(gr1, names, left), *prefix(gr1, names, right)]
        case FIff(left, right):
            return ["!", "^", *prefix(gr1, names, left), *prefix(gr1, names, right)]
    raise AssertionError(f)


def check_exportable(gr1: GR1Spec, tool: str) -> None:
    """Refuse settings the peer tools do not have (both are Mealy, plus_one=False)."""
    s = gr1.settings
    if s.moore or s.plus_one:
        raise ExportError(f"{gr1.name}: {tool} solves Mealy games in which the system wins once "
                          f"the environment breaks its safety (moore=False, plus_one=False); "
                          f"this spec has moore={s.moore}, plus_one={s.plus_one}")


def to_slugsin(gr1: GR1Spec) -> str:
    """slugsin text of `gr1`: the same game under slugs' semantics, integers bit-blasted.

    Requires the peers' semantics (moore=False, plus_one=False) and an initial
    condition slugs has (qinit '\\A \\E'; not gr1c's ALL_INIT), and an
    `env_init` over environment variables only (slugs' ``ENV_INIT`` rule).
    """
    check_exportable(gr1, "slugs")
    if gr1.init_rule == "gr1c_all_init" or gr1.settings.qinit != "\\A \\E":
        raise ExportError(f"{gr1.name}: slugs decides realizability for every initial input "
                          f"with some initial output (qinit '\\A \\E'); this spec has "
                          f"{_init_name(gr1)}")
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
    return "\n".join(lines) + "\n"


def _init_name(gr1: GR1Spec) -> str:
    if gr1.init_rule == "gr1c_all_init":
        return "gr1c's ALL_INIT"
    return f"qinit '{gr1.settings.qinit}'"


# --- reading ----------------------------------------------------------------
def _tokens(line: str) -> list[tuple[str, int]]:
    """Whitespace-separated tokens with their 1-based columns."""
    out: list[tuple[str, int]] = []
    i = 0
    while i < len(line):
        if line[i].isspace():
            i += 1
            continue
        j = i
        while j < len(line) and not line[j].isspace():
            j += 1
        out.append((line[i:j], i + 1))
        i = j
    return out


class _Reader:
    def __init__(self, file: str) -> None:
        self.file = file
        self.vars: dict[str, ForeignVar] = {}

    def error(self, line: int, col: int, msg: str) -> InterchangeError:
        return InterchangeError(self.file, line, col, msg)

    def var(self, tok: str, line: int, col: int, part: Part) -> F:
        if tok in self.vars:
            name, primed = tok, False
        elif tok.endswith("'") and tok[:-1] in self.vars:
            name, primed = tok[:-1], True
        else:
            raise self.error(line, col, f'undeclared variable "{tok}"; declared: '
                             f"{', '.join(self.vars) or '(none)'}")
        owner = self.vars[name].owner
        if (owner, primed) not in ALLOWED[part]:
            what = f"{'next ' if primed else ''}{'input' if owner == 'env' else 'output'}"
            allowed = ", ".join(f"{'next ' if p else ''}{'input' if o == 'env' else 'output'}"
                                for o, p in sorted(ALLOWED[part]))
            raise self.error(line, col, f"[{PART_SECTION[part]}] may not mention {tok} (a "
                             f"{what} variable); it may mention: {allowed}")
        return BVar(name, primed)

    def formula(self, text: str, line: int, part: Part) -> F:
        """Parse one prefix formula (iteratively: lines can nest deeply)."""
        toks = _tokens(text)
        # frames: [op, needed, args, col]; a "$" frame's args are its memory
        stack: list[list[object]] = []
        pos = 0
        result: F | None = None

        def number(after: str, col: int) -> int:
            nonlocal pos
            if pos >= len(toks) or not toks[pos][0].isdigit():
                raise self.error(line, toks[pos][1] if pos < len(toks) else len(text) + 1,
                                 f'expected a number after "{after}" (column {col})')
            n = int(toks[pos][0])
            pos += 1
            return n

        while result is None:
            if pos >= len(toks):
                raise self.error(line, len(text) + 1, "premature end of line: an operator "
                                 "lacks an operand")
            tok, col = toks[pos]
            pos += 1
            operand: F | None = None
            if len(stack) > MAX_NESTING:
                raise self.error(line, col, f"formula nested deeper than {MAX_NESTING} operators")
            if tok in ("|", "&", "^"):
                stack.append([tok, 2, [], col])
            elif tok == "!":
                stack.append([tok, 1, [], col])
            elif tok == "$":
                n = number("$", col)
                if n < 1:
                    raise self.error(line, col, "a memory buffer needs at least one formula")
                stack.append(["$", n, [], col])
            elif tok == "?":
                n = number("?", col)
                frame = next((fr for fr in reversed(stack) if fr[0] == "$"), None)
                if frame is None:
                    raise self.error(line, col, '"?" recalls from a memory buffer: use it '
                                     'inside "$ N ..."')
                mem = frame[2]
                assert isinstance(mem, list)
                if n >= len(mem):
                    raise self.error(line, col, f"recall ? {n} of a formula not stored yet "
                                     f"({len(mem)} stored so far)")
                operand = mem[n]
            elif tok in ("0", "1"):
                operand = Lit(tok == "1")
            else:
                operand = self.var(tok, line, col, part)
            while operand is not None:
                if not stack:
                    result = operand
                    break
                frame = stack[-1]
                args = frame[2]
                assert isinstance(args, list)
                args.append(operand)
                operand = None
                if len(args) < int(str(frame[1])):
                    break
                stack.pop()
                if frame[0] == "$":
                    operand = args[-1]
                elif frame[0] == "!":
                    operand = FNot(args[0])
                elif frame[0] == "&":
                    operand = conj([args[0], args[1]])  # flat chains, same meaning
                elif frame[0] == "|":
                    operand = disj([args[0], args[1]])
                else:
                    operand = FNot(FIff(args[0], args[1]))
        if pos < len(toks):
            raise self.error(line, toks[pos][1], f'stray characters after the formula: '
                             f'"{toks[pos][0]}"')
        if _tree_size(result) > MAX_TREE:
            raise self.error(line, 1, f"the memory buffers of this formula expand to more than "
                             f"{MAX_TREE} operators")
        return result


def _tree_size(f: F) -> int:
    memo: dict[int, int] = {}

    def size(g: F) -> int:
        key = id(g)
        if key not in memo:
            match g:
                case FNot(arg):
                    memo[key] = 1 + size(arg)
                case FAnd(args) | FOr(args):
                    memo[key] = 1 + sum(size(a) for a in args)
                case FImp(left, right) | FIff(left, right):
                    memo[key] = 1 + size(left) + size(right)
                case _:
                    memo[key] = 1
        return memo[key]

    return size(f)


def parse_slugsin(text: str, file: str) -> ForeignSpec:
    """Read slugsin text; every fault is an `InterchangeError` at its line and column."""
    rd = _Reader(file)
    section: str | None = None
    formulas: list[ForeignFormula] = []
    counts: dict[str, int] = {}
    taken: set[str] = set()  # slugs' variable names: each declared one and its primed twin
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        col = raw.index(line[0]) + 1
        if line.startswith("["):
            if line not in SECTIONS:
                raise rd.error(lineno, col, f"unknown section {line}; slugs' sections: "
                               f"{', '.join(SECTIONS)}")
            section = line
            continue
        if section is None:
            raise rd.error(lineno, col, "a line before the first section; start with [INPUT] "
                           "or another section header")
        part = SECTIONS[section]
        if part is None:
            owner: Literal["env", "sys"] = "env" if section == "[INPUT]" else "sys"
            if line in taken or line + "'" in taken:
                raise rd.error(lineno, col, f'variable "{line}" declared twice (slugs also '
                               f"names the next value of each variable with a \"'\": "
                               f'"{line}\'")')
            rd.vars[line] = ForeignVar(line, owner, "bool", line=lineno)
            taken.update((line, line + "'"))
            continue
        counts[section] = counts.get(section, 0) + 1
        f = rd.formula(raw, lineno, part)
        formulas.append(ForeignFormula(part, f, section[1:-1], counts[section], lineno, line))
    return ForeignSpec(Path(file).stem, file, hashlib.sha256(text.encode()).hexdigest(),
                       "slugsin", "slugs", "qinit", "\\A \\E", list(rd.vars.values()),
                       formulas)


def load_slugsin(path: str | Path) -> GR1Spec:
    """The `GR1Spec` of a slugsin file."""
    return build(parse_slugsin(read_source(path), str(path)))
