"""`Space`: the bit encoding of a spec's variables in one CUDD manager.

Every variable is declared twice, current (``x``) and next (``x'``), in an
`incsym.symbolic.automaton.Automaton` (the variable table and BDD manager in
omega's shape; omega itself is imported only when something asks for omega's
own methods, and omega's parser is never used here). An integer ``x`` in
``lo..hi`` (``lo >= 0``) is stored as the unsigned binary number ``x`` in
``max(1, hi.bit_length())`` bits named ``x_0`` (least significant) ... and
``x_0'`` ... for ``x'``; a Boolean is one bit named after the variable. Bit
patterns above ``hi`` exist: the translator bounds every integer with domain
conjuncts.

Two orders matter:

- the *level order* of the BDD manager, chosen for speed: each bit is
  followed by its next-state copy, environment integers most significant bit
  first (a comparison or an increment then decides on the high bits first),
  system integers and the goal counter least significant bit first. Dynamic
  reordering is off, so the order never changes;
- the *canonical order* in which assignments are picked and listed: omega's
  declaration order (variables in declaration order; for each, the bits of
  ``x`` least significant first, then those of ``x'``). `pick` returns the
  least assignment in that order (False before True), which is what omega's
  ``pick`` returns on a manager that was never reordered. So picks do not
  depend on the level order.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from incsym.lazyimport import import_cudd

Value = int | bool


@dataclass(frozen=True)
class VarBits:
    """One variable's encoding: its bits (least significant first) and primes."""

    name: str
    kind: str  # bool | int
    lo: int
    hi: int
    bits: tuple[str, ...]
    pbits: tuple[str, ...]

    @property
    def width(self) -> int:
        return len(self.bits)


def _base(name: str) -> tuple[str, bool]:
    return (name[:-1], True) if name.endswith("'") else (name, False)


class Space:
    """Bit-level operations over one omega automaton's variables."""

    def __init__(self, aut: Any, canonical: Sequence[str] | None = None) -> None:
        self.aut = aut
        self.bdd = aut.bdd
        self.true = aut.bdd.true
        self.false = aut.bdd.false
        self.vars: dict[str, VarBits] = {}
        self._read_vars()
        if canonical is None:
            canonical = [self.bdd.var_at_level(i) for i in range(len(self.bdd.vars))]
        self.canonical = list(canonical)
        self.rank = {b: i for i, b in enumerate(self.canonical)}
        self._lits: dict[str, Any] = {}
        self._bv_cache: dict[tuple[str, Value], dict[str, bool]] = {}
        self._bits_cache: dict[tuple[str, ...], list[str]] = {}
        self._ren_cache: dict[tuple[tuple[str, ...], bool], dict[str, str]] = {}

    def _read_vars(self) -> list[VarBits]:
        """Add the automaton's variables not known yet; return them."""
        new: list[VarBits] = []
        for name, d in self.aut.vars.items():
            if name.endswith("'") or name in self.vars:
                continue
            if d["type"] == "bool":
                v = VarBits(name, "bool", 0, 1, (name,), (f"{name}'",))
            else:
                lo, hi = d["dom"]
                v = VarBits(name, "int", int(lo), int(hi), tuple(d["bitnames"]),
                            tuple(self.aut.vars[f"{name}'"]["bitnames"]))
            self.vars[name] = v
            new.append(v)
        return new

    def sync(self) -> None:
        """Take in variables declared in the automaton after this space was made
        (e.g. a counter-strategy's memory): their bits come last in the
        canonical order, as in omega's declaration order."""
        for v in self._read_vars():
            for b in (*v.bits, *v.pbits):
                self.rank[b] = len(self.canonical)
                self.canonical.append(b)

    # --- declaration ---------------------------------------------------------
    @classmethod
    def declare(cls, variables: Sequence[tuple[str, str, int, int, bool]],
                levels: Sequence[str | tuple[str, ...]] | None = None) -> Space:
        """A new manager with `variables` as (name, kind, lo, hi, msb_first).

        The variables are declared (canonical order) in the order given; the
        level order takes them in the order of `levels` (default: the same),
        each bit followed by its next-state copy. `msb_first` puts an
        integer's most significant bit highest (environment integers);
        otherwise least significant first. An entry of `levels` that is a
        tuple of integers interleaves them by significance, least significant
        bits first (bit 0 of each, then bit 1 of each, ...): the order in
        which an adder or a comparison of those integers is linear in their
        width (one after the other, ``z' = x + y`` of 16 bits took 1.4 million
        nodes).
        """
        cudd = import_cudd()

        bdd = cudd.BDD(memory_estimate=MEMORY_TARGET, initial_cache_size=INITIAL_CACHE)
        by_name = {v[0]: v for v in variables}
        entries = list(levels) if levels is not None else [v[0] for v in variables]
        names = [n for e in entries for n in ((e,) if isinstance(e, str) else e)]
        if sorted(names) != sorted(by_name):
            raise ValueError("levels must list every declared variable once")

        def width(name: str) -> int:
            return max(1, int(by_name[name][3]).bit_length())  # omega's unsigned encoding

        order: list[str] = []
        for entry in entries:
            if not isinstance(entry, str):
                if any(by_name[n][1] != "int" for n in entry):
                    raise ValueError("only integers are interleaved")
                for i in range(max(map(width, entry))):
                    order += [b for n in entry if i < width(n)
                              for b in (f"{n}_{i}", f"{n}_{i}'")]
                continue
            name = entry
            _, kind, _, hi, msb = by_name[name]
            if kind == "bool":
                order += [name, f"{name}'"]
                continue
            idx = list(range(width(name)))
            if msb:
                idx.reverse()
            for i in idx:
                order += [f"{name}_{i}", f"{name}_{i}'"]
        # declared here first, in the level order; the declaration below then
        # finds every bit already there (and adds none)
        for b in order:
            bdd.add_var(b)
        from incsym.symbolic.automaton import Automaton

        aut = Automaton(bdd)
        decl: dict[str, Any] = {}
        for name, kind, lo, hi, _ in variables:
            decl[name] = "bool" if kind == "bool" else (lo, hi)
        aut.declare_variables(**decl)
        # omega's declaration order: each variable's bits, then those of its prime
        canonical = [b for name in decl for v in (name, f"{name}'")
                     for b in aut.vars[v].get("bitnames", [v])]
        if len(bdd.vars) != len(order) or sorted(canonical) != sorted(order):
            raise AssertionError("the declared bits differ from the level order's")
        bdd.configure(reordering=False)
        aut.sealed = True
        return cls(aut, canonical)

    # --- bits ----------------------------------------------------------------
    def var(self, name: str) -> VarBits:
        base = _base(name)[0]
        if base not in self.vars:
            self.sync()
        return self.vars[base]

    def bits_of(self, name: str) -> tuple[str, ...]:
        """The bits of `name` (``x`` or ``x'``), least significant first."""
        v = self.var(name)
        return v.pbits if name.endswith("'") else v.bits

    def bits(self, names: Iterable[str]) -> list[str]:
        key = tuple(names)
        out = self._bits_cache.get(key)
        if out is None:
            out = [b for n in key for b in self.bits_of(n)]
            self._bits_cache[key] = out
        return out

    def lit(self, bit: str) -> Any:
        """The BDD of one bit (a Boolean variable or one bit of an integer)."""
        u = self._lits.get(bit)
        if u is None:
            u = self.bdd.var(bit)
            self._lits[bit] = u
        return u

    def bit_values(self, name: str, value: Value) -> dict[str, bool]:
        """The bits of `name` (``x`` or ``x'``) that encode `value` (do not mutate)."""
        key = (name, value)
        out = self._bv_cache.get(key)
        if out is None:
            out = self._bit_values(name, value)
            self._bv_cache[key] = out
        return out

    def _bit_values(self, name: str, value: Value) -> dict[str, bool]:
        bits = self.bits_of(name)
        if self.var(name).kind == "bool":
            return {bits[0]: bool(value)}
        v = int(value)
        if not 0 <= v < (1 << len(bits)):
            raise ValueError(f"{name} = {v} does not fit in {len(bits)} bits")
        return {b: bool((v >> i) & 1) for i, b in enumerate(bits)}

    # --- building ------------------------------------------------------------
    def boolean(self, name: str, primed: bool = False) -> Any:
        return self.lit(f"{name}'" if primed else name)

    def cmp(self, name: str, op: str, value: int, primed: bool = False) -> Any:
        """`name op value` (op one of =, <=, >=) on the unsigned bits."""
        names = self.bits_of(f"{name}'" if primed else name)
        top = (1 << len(names)) - 1
        if op == "=":
            if not 0 <= value <= top:
                return self.false
            return self.bdd.cube({b: bool((value >> i) & 1) for i, b in enumerate(names)})
        bits = [self.lit(b) for b in names]
        if op == ">=":
            return ~self.cmp(name, "<=", value - 1, primed)
        if op != "<=":
            raise ValueError(f"unknown comparison {op!r}")
        if value < 0:
            return self.false
        if value >= top:
            return self.true
        u = self.true  # comparison of the bits below i, from the least significant up
        for i, b in enumerate(bits):
            u = (~b | u) if (value >> i) & 1 else (~b & u)
        return u

    def same(self, name: str) -> Any:
        """``name' = name``."""
        v = self.vars[name]
        u = self.true
        for b, bp in zip(v.bits, v.pbits, strict=True):
            u &= self.lit(b).equiv(self.lit(bp))
        return u

    def cube(self, values: Mapping[str, Value]) -> Any:
        """The conjunction of `name = value` over `values` (names may be primed)."""
        bits: dict[str, bool] = {}
        for k, v in values.items():
            bits.update(self.bit_values(k, v))
        return self.bdd.cube(bits) if bits else self.true

    # --- operations ----------------------------------------------------------
    def let(self, values: Mapping[str, Value], u: Any) -> Any:
        """`u` with the variables in `values` replaced by those values."""
        bits: dict[str, bool] = {}
        for k, v in values.items():
            bits.update(self.bit_values(k, v))
        return self.bdd.let(bits, u) if bits else u

    def holds(self, u: Any, values: Mapping[str, Value]) -> bool:
        """Whether `u` is true at `values` (which must fix its support)."""
        return bool(self.let(values, u) == self.true)

    def exist(self, names: Iterable[str], u: Any) -> Any:
        bits = self.bits(names)
        return self.bdd.exist(bits, u) if bits else u

    def forall(self, names: Iterable[str], u: Any) -> Any:
        bits = self.bits(names)
        return self.bdd.forall(bits, u) if bits else u

    def and_exist(self, u: Any, v: Any, names: Iterable[str]) -> Any:
        """``\\E names: u /\\ v`` in one pass (CUDD's relational product)."""
        cudd = import_cudd()

        bits = self.bits(names)
        return cudd.and_exists(u, v, bits) if bits else u & v

    def and_exist_bits(self, u: Any, v: Any, bits: Sequence[str]) -> Any:
        """`and_exist` over the bits `bits` (names of BDD variables)."""
        cudd = import_cudd()

        return cudd.and_exists(u, v, list(bits)) if bits else u & v

    def _renaming(self, names: Iterable[str], to_primed: bool) -> dict[str, str]:
        key = (tuple(names), to_primed)
        ren = self._ren_cache.get(key)
        if ren is None:
            ren = {}
            for n in key[0]:
                v = self.vars[n]
                pairs = zip(v.bits, v.pbits, strict=True)
                ren.update({a: b for a, b in pairs} if to_primed else {b: a for a, b in pairs})
            self._ren_cache[key] = ren
        return ren

    def prime(self, u: Any, names: Iterable[str]) -> Any:
        """`u` with each variable of `names` replaced by its next value."""
        ren = self._renaming(names, True)
        return self.bdd.let(ren, u) if ren else u

    def unprime(self, u: Any, names: Iterable[str]) -> Any:
        """`u` with each next value of `names` replaced by the current one."""
        ren = self._renaming(names, False)
        return self.bdd.let(ren, u) if ren else u

    def image(self, states: Any, trans: Any, names: Sequence[str]) -> Any:
        """Successors of `states` under `trans` (over `names` and their primes)."""
        return self.unprime(self.and_exist(states, trans, names), names)

    def preimage(self, states: Any, trans: Any, names: Sequence[str]) -> Any:
        """States with a `trans` step (over `names`) into `states`."""
        return self.and_exist(trans, self.prime(states, names),
                              [f"{n}'" for n in names])

    # --- assignments ---------------------------------------------------------
    def support(self, u: Any) -> set[str]:
        """Bits `u` depends on."""
        return set(self.bdd.support(u))

    def _decode(self, bits: Mapping[str, bool]) -> dict[str, Value]:
        """Typed values of every variable (or prime) with a bit in `bits`."""
        bools: dict[str, Value] = {}
        ints: dict[str, Value] = {}
        for v in self.vars.values():
            for name, vbits in ((v.name, v.bits), (f"{v.name}'", v.pbits)):
                if not any(b in bits for b in vbits):
                    continue
                if v.kind == "bool":
                    bools[name] = bits[vbits[0]]
                else:
                    ints[name] = sum(1 << i for i, b in enumerate(vbits) if bits.get(b))
        # omega's order: Booleans first, then integers, each in declaration order
        return {**bools, **ints}

    def pick(self, u: Any, names: Iterable[str]) -> dict[str, Value] | None:
        """The least assignment of `u` over `names` in the canonical order, or None.

        Bits of `u`'s support outside `names` are picked too (as omega does), so
        the result is a full path of `u`.
        """
        if u == self.false:
            return None
        care = set(self.bits(names)) | self.support(u)
        if not care <= self.rank.keys():
            self.sync()
        chosen: dict[str, bool] = {}
        let = self.bdd.let
        false = self.false
        for b in sorted(care, key=self.rank.__getitem__):
            u0 = let({b: False}, u)
            if u0 != false:
                chosen[b] = False
                u = u0
            else:
                chosen[b] = True
                u = let({b: True}, u)
        return self._decode(chosen)

    def pick_iter(self, u: Any, names: Iterable[str]) -> Iterator[dict[str, Value]]:
        """Every assignment of `u` over `names` (other bits quantified away), in
        the canonical order."""
        bits = self.bits(names)
        others = self.support(u) - set(bits)
        if others:
            u = self.bdd.exist(others, u)
        order = sorted(bits, key=self.rank.__getitem__)
        let = self.bdd.let
        false = self.false

        def walk(u: Any, i: int, acc: dict[str, bool]) -> Iterator[dict[str, Value]]:
            if i == len(order):
                yield self._decode(acc)
                return
            b = order[i]
            for val in (False, True):
                w = let({b: val}, u)
                if w != false:
                    acc[b] = val
                    yield from walk(w, i + 1, acc)
                    del acc[b]

        if u != false:
            yield from walk(u, 0, {})

    def count(self, u: Any, names: Iterable[str]) -> int:
        """Number of assignments of `names` that satisfy `u` (support within)."""
        return int(self.bdd.count(u, len(self.bits(names))))

    def conj(self, items: Sequence[Any]) -> Any:
        """Balanced conjunction (never a long chain of growing intermediates)."""
        return _balanced(list(items), self.true, lambda a, b: a & b)

    def disj(self, items: Sequence[Any]) -> Any:
        return _balanced(list(items), self.false, lambda a, b: a | b)


# CUDD's computed table starts this small and grows on demand (dd's default,
# 2**18 entries, costs about 8 ms to allocate per manager, which is most of the
# time of a small spec's whole synthesis).
INITIAL_CACHE = 2 ** 14
# CUDD's *soft* memory target (dd's default: 1 GiB): it sizes the reserve CUDD
# sets aside at start, the unique tables' fast growth and when garbage
# collection turns eager; it is not a limit (CUDD's hard limit stays
# unlimited). With 1 GiB a manager costs about 3 ms to create, with 128 MiB
# about 0.4 ms (measured here); the largest bench spec peaks at under 100 MB.
MEMORY_TARGET = 2 ** 27


def _balanced(items: list[Any], unit: Any, op: Any) -> Any:
    if not items:
        return unit
    while len(items) > 1:
        nxt = [op(items[i], items[i + 1]) for i in range(0, len(items) - 1, 2)]
        if len(items) % 2:
            nxt.append(items[-1])
        items = nxt
    return items[0]
