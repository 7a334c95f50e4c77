"""slugs' structured input format `.structuredslugs`, read as slugs' own compiler does.

The reader follows ``tools/StructuredSlugsParser/compiler.py`` and
``grammar.wi`` (slugs at a188d83):

- sections as in slugsin; a variable line is ``name`` (Boolean) or
  ``name: lo...hi`` (an integer, bit-blasted by the compiler with its range
  enforced in the owner's init and, primed, in its transitions);
- every formula line that is already valid slugsin (prefix notation over the
  Boolean variables and the integers' bit names ``x@0.lo.hi``, ``x@1``, ...)
  is taken as slugsin, exactly as the compiler passes it through;
- every other line is infix: ``!``/``~``, ``X``/``next``/``()`` (next) bind
  tightest, then ``&`` (``&&``, ``/\\``), ``|`` (``||``, ``\\/``), ``^``, ``->``
  (``-->``) and ``<->`` (``<-->``), each grouping to the left (so
  ``a -> b -> c`` is ``(a -> b) -> c``); ``x'`` is the next value; an infix
  ``^`` is refused, as the compiler cannot translate it;
  comparisons ``= != < <= > >=`` between sums of integer variables and
  numbers are exact integer arithmetic (the compiler's adders widen as
  needed). Subtraction, multiplication, ``LEASTSIGNIFICANTBITOVERWRITES`` and
  the temporal operators ``F G U W <> []`` are refused, as the compiler
  refuses them (or, for the last, as slugs cannot use them).

An integer's bit ``x@i`` is bit i of ``x - lo`` (`Bit`). A comparison of one
variable with a number is a condition on its value (an interval, e.g.
``x' <= 5``); any other comparison is built as the compiler builds it, from
the variables' bits: ripple-carry adders for each side (a coefficient k
adds the bits shifted by each set bit of k, plus the constant and the lower
bounds) and a comparator, sharing every carry, so ``y' = x + y`` over 16-bit
integers is a few hundred nodes, not 2**32 cases.
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path
from typing import Literal

from incsym.interchange.bitarith import add, compare_bits, holds, interval
from incsym.interchange.errors import InterchangeError
from incsym.interchange.foreign import (
    ForeignFormula,
    ForeignSpec,
    ForeignVar,
    build,
    read_source,
)
from incsym.interchange.infix import KEYWORDS, Infix, Sum, Tok
from incsym.interchange.slugs import PrefixReader, check_size, lines, permission
from incsym.model.spec import Part
from incsym.quiet import deep_recursion
from incsym.translate.formula import (
    FALSE,
    TRUE,
    Bit,
    BVar,
    F,
    disj,
)
from incsym.translate.gr1 import GR1Spec

_NAME = re.compile(r"^[a-zA-Z_.][a-zA-Z0-9_.]*$")
_OTHER_SECTIONS = {s: f"{s} is for slugs' incomplete-information modes, not GR(1); incsym "
                   "reads [INPUT] and [OUTPUT]"
                   for s in ("[OBSERVABLE_INPUT]", "[UNOBSERVABLE_INPUT]",
                             "[CONTROLLABLE_INPUT]")}



class _Structured:
    def __init__(self, file: str) -> None:
        self.file = file
        self.vars: dict[str, ForeignVar] = {}
        self.bool_aps: set[str] = set()
        self.bit_names: dict[str, tuple[str, int]] = {}  # x@0.lo.hi / x@i -> (x, i)
        self.reader = PrefixReader(file, self.prefix_atom)

    def declare(self, raw: str, lineno: int, owner: Literal["env", "sys"]) -> None:
        line = raw.strip()
        col = raw.index(line[0]) + 1

        def err(msg: str) -> InterchangeError:
            return InterchangeError(self.file, lineno, col, msg)

        if "'" in line or "@" in line:
            raise err(f'variable name "{line}": a name may not contain "\'" or "@" (slugs '
                      "marks next values and integer bits with them)")
        if ":" in line:
            parts = [p.strip() for p in line.split(":")]
            if len(parts) != 2:
                raise err(f'"{line}": too many ":"; an integer variable is name: lo...hi')
            rng = parts[1].split("...")
            if len(rng) != 2:
                raise err(f'"{line}": an integer variable is name: lo...hi, e.g. x: 0...3')
            try:
                lo, hi = int(rng[0]), int(rng[1])
            except ValueError:
                raise err(f'"{line}": the bounds of lo...hi must be numbers') from None
            if lo > hi:
                raise err(f'"{line}": the lower bound {lo} exceeds the upper bound {hi}')
            if lo < 0:
                raise err(f'"{line}": slugs\' compiler handles only nonnegative bounds')
            name = parts[0]
            kind: Literal["bool", "int"] = "int"
        else:
            name, kind, lo, hi = line, "bool", 0, 1
        if not _NAME.match(name) or name in KEYWORDS:
            raise err(f'variable name "{name}": use letters, digits, "_" and "." (starting with '
                      "a letter), and none of X F G U W next TRUE FALSE")
        if name in self.vars:
            raise err(f'variable "{name}" declared twice (first at line {self.vars[name].line})')
        self.vars[name] = ForeignVar(name, owner, kind, lo, hi, lineno)
        if kind == "bool":
            self.bool_aps.update((name, name + "'"))
        else:
            for i in range(self.width(name)):
                bit = f"{name}@0.{lo}.{hi}" if i == 0 else f"{name}@{i}"
                self.bit_names[bit] = (name, i)
                self.bool_aps.add(bit)

    def width(self, var: str) -> int:
        """The compiler's number of bits of an integer: the least n with 2**n > hi - lo."""
        v = self.vars[var]
        return (v.hi - v.lo).bit_length()

    # --- atoms ---------------------------------------------------------
    def prefix_atom(self, tok: str, line: int, col: int, part: Part) -> F:
        """A variable or integer bit of a line that is already slugsin."""
        name, primed = (tok[:-1], True) if tok.endswith("'") else (tok, False)
        var, index = self.bit_names.get(name, (name, -1))
        if var not in self.vars or (index < 0 and self.vars[var].kind != "bool"):
            known = ", ".join(sorted(n for n in self.bool_aps if not n.endswith("'")))
            raise InterchangeError(self.file, line, col, f'undeclared variable "{tok}"; '
                                   f"Booleans and integer bits: {known or '(none)'}")
        why = permission(part, self.vars[var].owner, primed, tok)
        if why:
            raise InterchangeError(self.file, line, col, why)
        return Bit(var, index, primed) if index >= 0 else BVar(var, primed)

    def _check(self, name: str, primed: bool, part: Part, t: Tok, p: Infix) -> None:
        why = permission(part, self.vars[name].owner, primed, t.text)
        if why:
            raise p.error(t, why)

    def bool_atom(self, t: Tok, primed: bool, p: Infix) -> F:
        name, here = (t.text[:-1], True) if t.text.endswith("'") else (t.text, False)
        if here and primed:
            raise p.error(t, f'"{t.text}" is primed inside a next operator')
        primed = primed or here
        if name in self.bit_names:
            var, i = self.bit_names[name]
            self._check(var, primed, p.part, t, p)
            return Bit(var, i, primed)
        self._check(name, primed, p.part, t, p)
        return BVar(name, primed)

    def int_term(self, t: Tok, primed: bool, p: Infix) -> Sum:
        name, here = (t.text[:-1], True) if t.text.endswith("'") else (t.text, False)
        if name not in self.vars:
            known = ", ".join(n for n, v in self.vars.items() if v.kind == "int") or "none"
            raise p.error(t, f'undeclared variable "{name}" (integer variables: {known})')
        if here and primed:
            raise p.error(t, f'"{t.text}" is primed inside a next operator (slugs\' compiler '
                          "refuses it)")
        self._check(name, primed or here, p.part, t, p)
        return Sum({(name, primed or here): 1}, 0)

    # --- comparisons -----------------------------------------------------
    def compare(self, left: Sum, op: str, right: Sum) -> F:
        """``left op right`` over the integers, exact on the declared ranges."""
        lt, rt = dict(left.terms), dict(right.terms)
        for k in set(lt) & set(rt):  # the same term on both sides cancels
            c = min(lt[k], rt[k])
            lt[k] -= c
            rt[k] -= c
        lt = {k: c for k, c in lt.items() if c}
        rt = {k: c for k, c in rt.items() if c}
        lc, rc = left.const, right.const
        if not lt and not rt:
            return TRUE if holds(lc, op, rc) else FALSE
        if len(lt) + len(rt) == 1:
            return self._single(lt, rt, lc, op, rc)
        a = self._sum_bits(lt, lc)
        b = self._sum_bits(rt, rc)
        return compare_bits(a, op, b)

    def _single(self, lt: dict[tuple[str, bool], int], rt: dict[tuple[str, bool], int],
                lc: int, op: str, rc: int) -> F:
        """``c * v + lc op rc`` (or the mirror), as the values of v it holds for."""
        if rt:  # lc op c * v + rc  ==  c * v + rc op' lc
            (key, c), = rt.items()
            lc, rc = rc, lc
            op = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "=": "=", "!=": "!="}[op]
        else:
            (key, c), = lt.items()
        name, primed = key
        v = self.vars[name]
        k = rc - lc  # c * v op k
        lo, hi = v.lo, v.hi
        if op in ("=", "!="):
            hit = k // c if k % c == 0 and lo <= k // c <= hi else None
            if op == "=":
                return FALSE if hit is None else interval(name, hit, hit, primed)
            if hit is None:
                return TRUE
            return disj([interval(name, a, b, primed)
                         for a, b in ((lo, hit - 1), (hit + 1, hi)) if a <= b])
        # c * v < k  <=>  v <= ceil(k / c) - 1;  c * v <= k  <=>  v <= floor(k / c)
        if op in ("<", "<="):
            top = (k - 1) // c if op == "<" else k // c
            first, last = lo, min(hi, top)
        else:
            bottom = k // c + 1 if op == ">" else -((-k) // c)
            first, last = max(lo, bottom), hi
        if first > last:
            return FALSE
        if first == lo and last == hi:
            return TRUE  # the declared range is enforced
        return interval(name, first, last, primed)

    def _sum_bits(self, terms: dict[tuple[str, bool], int], const: int) -> list[F]:
        """The bits (least significant first) of ``sum(c * v) + const``."""
        total = const
        vectors: list[list[F]] = []
        for (name, primed), c in sorted(terms.items()):
            v = self.vars[name]
            total += c * v.lo  # v = lo + (its bits)
            bits: list[F] = [Bit(name, i, primed) for i in range(self.width(name))]
            for shift in range(c.bit_length()):
                if (c >> shift) & 1:
                    vectors.append([FALSE] * shift + bits)
        vectors.append([TRUE if (total >> i) & 1 else FALSE for i in range(total.bit_length())])
        acc: list[F] = []
        for vec in vectors:
            acc = add(acc, vec)
        return acc



def _valid_slugsin(line: str, aps: set[str]) -> bool:
    """The compiler's test (isValidRecursiveSlugsProperty): already a slugsin line?"""
    tokens = [t for t in line.strip().split(" ") if t != ""]
    if "$" in tokens:
        return True
    stack = 0
    for t in reversed(tokens):
        if t in ("|", "&", "^"):
            if stack < 2:
                return False
            stack -= 1
        elif t == "!":
            pass
        elif t in ("1", "0"):
            stack += 1
        else:
            if t.endswith("'"):
                t = t[:-1]
            if t not in aps:
                return False
            stack += 1
    return stack == 1


def parse_structuredslugs(text: str, file: str) -> ForeignSpec:
    """Read structured slugs text; every fault is an `InterchangeError` at its line and column."""
    with deep_recursion():
        return _parse_structuredslugs(text, file)


def _parse_structuredslugs(text: str, file: str) -> ForeignSpec:
    sp = _Structured(file)
    pending = []  # formula lines, read after every declaration
    for ln in lines(text, file, _OTHER_SECTIONS):
        if ln.part is None:
            sp.declare(ln.raw, ln.lineno, "env" if ln.section == "[INPUT]" else "sys")
        else:
            pending.append(ln)
    formulas: list[ForeignFormula] = []
    counts: dict[str, int] = {}
    for ln in pending:
        assert ln.part is not None
        if _valid_slugsin(ln.text, sp.bool_aps):
            f = sp.reader.formula(ln.raw, ln.lineno, ln.part)
        else:
            f = Infix(ln.raw, ln.lineno, 1, sp, ln.part).parse()
            check_size(f, file, ln.lineno)
        counts[ln.section] = counts.get(ln.section, 0) + 1
        formulas.append(ForeignFormula(ln.part, f, ln.section[1:-1], counts[ln.section],
                                       ln.lineno, ln.text))
    return ForeignSpec(Path(file).stem, file, hashlib.sha256(text.encode()).hexdigest(),
                       "structuredslugs", "slugs", "qinit", "\\A \\E", list(sp.vars.values()),
                       formulas)


def load_structuredslugs(path: str | Path) -> GR1Spec:
    """The `GR1Spec` of a structured slugs file."""
    return build(parse_structuredslugs(read_source(path), str(path)))
