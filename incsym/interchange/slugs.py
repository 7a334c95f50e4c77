"""What slugs' two input formats share: sections, variable permissions, prefix formulas.

Both ``.slugsin`` and ``.structuredslugs`` (slugs, ``src/synthesisContextBasics.cpp``,
``tools/StructuredSlugsParser/compiler.py``) have the sections ``[INPUT]``,
``[OUTPUT]``, ``[ENV_INIT]``, ``[SYS_INIT]``, ``[ENV_TRANS]``, ``[SYS_TRANS]``,
``[ENV_LIVENESS]``, ``[SYS_LIVENESS]``; lines starting with ``#`` are comments.
Which variables each section may use is slugs' own rule:

    ENV_INIT      input
    SYS_INIT      input, output
    ENV_TRANS     input, output, next input
    SYS_TRANS     everything
    *_LIVENESS    everything (a liveness formula may mention next values)

A prefix formula (slugsin, and a structured slugs line that is already
slugsin) is ``!``, ``&``, ``|``, ``^``, ``0``, ``1``, variables, primed
variables (``x'``), and memory buffers ``$ N f0 .. f(N-1)`` (the value of the
last formula) with recalls ``? i``. A recall shares the stored formula: the
result is a DAG of at most `MAX_NODES` distinct nodes, never expanded into
the tree it stands for.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

from incsym.interchange.errors import InterchangeError
from incsym.model.spec import Part
from incsym.translate.formula import FALSE, TRUE, F, FAnd, FIff, FNot, FOr, Lit, dag_size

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
OPERATORS = {"|", "&", "^", "!", "0", "1", "$", "?"}
MAX_NESTING = 500  # pending operators of one prefix formula
MAX_NODES = 1_000_000  # distinct nodes of one formula (memory buffers and adders share them)


def _kind(owner: str, primed: bool) -> str:
    return f"{'next ' if primed else ''}{'input' if owner == 'env' else 'output'}"


def permission(part: Part, owner: str, primed: bool, tok: str) -> str | None:
    """Why section `part` may not mention `tok` (a variable of `owner`), or None."""
    if (owner, primed) in ALLOWED[part]:
        return None
    kind = _kind(owner, primed)
    article = "an" if kind[0] in "aeiou" else "a"
    allowed = ", ".join(_kind(o, p) for o, p in sorted(ALLOWED[part]))
    return (f"[{PART_SECTION[part]}] may not mention {tok} ({article} {kind} variable); it may "
            f"mention: {allowed}")


@dataclass(frozen=True)
class Line:
    """A non-comment line of a slugs file, after its section header."""

    section: str  # e.g. [SYS_TRANS]
    part: Part | None  # None for [INPUT] and [OUTPUT]
    lineno: int
    col: int  # of the first non-blank character
    raw: str
    text: str  # stripped


def lines(text: str, file: str, refused: dict[str, str] | None = None) -> Iterator[Line]:
    """The lines of `text` in their sections; a header not in `SECTIONS` is refused
    (with `refused[header]` as the reason, if given)."""
    section: str | None = None
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        col = raw.index(line[0]) + 1
        if line.startswith("["):
            if refused and line in refused:
                raise InterchangeError(file, lineno, col, refused[line])
            if line not in SECTIONS:
                raise InterchangeError(file, lineno, col, f"unknown section {line}; slugs' "
                                       f"sections: {', '.join(SECTIONS)}")
            section = line
            continue
        if section is None:
            raise InterchangeError(file, lineno, col, "a line before the first section; start "
                                   "with [INPUT] or another section header")
        yield Line(section, SECTIONS[section], lineno, col, raw, line)


def tokens(line: str) -> list[tuple[str, int]]:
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


Atom = Callable[[str, int, int, Part], F]
"""Reads a variable token (its text, line, column and the section's part) as a leaf."""


class PrefixReader:
    """slugs' prefix formulas, one line at a time, with the variables `atom` knows."""

    def __init__(self, file: str, atom: Atom) -> None:
        self.file = file
        self.atom = atom

    def error(self, line: int, col: int, msg: str) -> InterchangeError:
        return InterchangeError(self.file, line, col, msg)

    def formula(self, text: str, line: int, part: Part) -> F:
        """Parse one prefix formula (iteratively: lines can nest deeply)."""
        toks = tokens(text)
        # frames: [op, needed, args, col]; a "$" frame's args are its memory
        stack: list[list[object]] = []
        pos = 0
        result: F | None = None
        stored: set[int] = set()  # formulas in a memory buffer: shared, so never flattened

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
                operand = self.atom(tok, line, col, part)
            while operand is not None:
                if not stack:
                    result = operand
                    break
                frame = stack[-1]
                args = frame[2]
                assert isinstance(args, list)
                args.append(operand)
                if frame[0] == "$":
                    stored.add(id(operand))
                operand = None
                if len(args) < int(str(frame[1])):
                    break
                stack.pop()
                if frame[0] == "$":
                    operand = args[-1]
                elif frame[0] == "!":
                    operand = FNot(args[0])
                elif frame[0] in ("&", "|"):
                    operand = _join(frame[0] == "&", args[0], args[1], stored)
                else:
                    operand = FNot(FIff(args[0], args[1]))
        if pos < len(toks):
            raise self.error(line, toks[pos][1], f'stray characters after the formula: '
                             f'"{toks[pos][0]}"')
        check_size(result, self.file, line)
        return result


def _join(conjunction: bool, a: F, b: F, stored: set[int]) -> F:
    """``a & b`` (``a | b``) with constants folded and chains flattened (same meaning),
    except a formula kept in a memory buffer, which stays one shared node."""
    cls = FAnd if conjunction else FOr
    unit, zero = (TRUE, FALSE) if conjunction else (FALSE, TRUE)
    if zero in (a, b):
        return zero
    if a == unit:
        return b
    if b == unit:
        return a
    out: list[F] = []
    for x in (a, b):
        if isinstance(x, cls) and id(x) not in stored:
            out.extend(x.args)
        else:
            out.append(x)
    return cls(tuple(out))


def check_size(f: F, file: str, line: int) -> None:
    """Refuse a formula of more than `MAX_NODES` distinct nodes (the safety net)."""
    if dag_size(f) > MAX_NODES:
        raise InterchangeError(file, line, 1, f"this formula has more than {MAX_NODES} "
                               "distinct subformulas (incsym's size bound)")
