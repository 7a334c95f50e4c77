"""`Compiled`: a BDD copied into flat lists, for evaluation without CUDD calls.

A controller step or a simulated guarantee check asks one question of a BDD
at a concrete assignment. Through dd and omega that costs a cofactor with a
cube built from a dict (and, through omega, integer-to-bit conversion with
string formatting); here it is a walk down one path of plain Python lists.

An assignment is a list of values, one per *slot*: a slot is a variable name,
``x`` or ``x'``; the layout is fixed when compiling. The BDD is copied without
complemented edges: each CUDD node reached with both polarities becomes two
nodes here (a negated node's children are its children negated), so a walk
never tracks a sign (on the shipped controllers this adds at most a few
nodes, and it made a controller step about 40% faster). Node 0 is False,
node 1 is True; node ``n > 1`` tests bit ``mask[n]`` of ``values[slot[n]]``
and goes on to ``hi[n]`` when it is set, else to ``lo[n]``.

`pick` restricts the BDD to the known slots and returns the least assignment
of the *free* slots in the level order, with False before True: the same
choice as `Space.pick` whenever the free bits keep their canonical relative
order in the level order, which `Space.declare` guarantees for system
variables and the goal counter (`Compiled` checks it).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from incsym.symbolic.core import Space


class Compiled:
    """One BDD over a fixed slot layout."""

    def __init__(self, space: Space, u: Any, slots: Sequence[str],
                 free: Sequence[str] = ()) -> None:
        self.slots = list(slots)
        self.free = list(free)
        where: dict[str, tuple[int, int]] = {}
        for k, name in enumerate(self.slots):
            for i, b in enumerate(space.bits_of(name)):
                where[b] = (k, i)
        free_bits = [b for n in self.free for b in space.bits_of(n)]
        self.free_slots = [self.slots.index(n) for n in self.free]
        by_level = sorted(free_bits, key=space.bdd.level_of_var)
        by_rank = sorted(free_bits, key=space.rank.__getitem__)
        if by_level != by_rank:
            raise ValueError("the free bits are not in canonical order in the level order")
        free_set = set(free_bits)

        # CUDD's regular nodes, children before parents (iterative DFS)
        def regular(f: Any) -> Any:
            return ~f if f.negated else f

        post: list[Any] = []
        seen: set[int] = set()
        stack: list[tuple[Any, bool]] = [(regular(u), False)]
        while stack:
            f, done = stack.pop()
            if done:
                post.append(f)
                continue
            if int(f) in seen or f.var is None:
                continue
            seen.add(int(f))
            stack.append((f, True))
            stack.extend((regular(c), False) for c in (f.high, f.low))
        # (regular node, negated) -> node here; children are numbered first
        ids: dict[tuple[int, bool], int] = {}
        slot, mask, lo, hi, is_free = [0, 0], [0, 0], [0, 0], [0, 0], [False, False]
        one = int(regular(u).bdd.true)

        def node(f: Any, neg: bool) -> int:
            """The node here of CUDD edge `f` taken with extra negation `neg`."""
            r = regular(f)
            sign = neg != f.negated
            if int(r) == one:
                return 0 if sign else 1
            return ids[(int(r), sign)]

        for f in post:
            bit = f.var
            if bit not in where:
                raise ValueError(f"bit {bit} of the BDD is not in the slot layout")
            k, i = where[bit]
            for sign in (False, True):
                ids[(int(f), sign)] = len(slot)
                slot.append(k)
                mask.append(1 << i)
                lo.append(node(f.low, sign))
                hi.append(node(f.high, sign))
                is_free.append(bit in free_set)
        root = node(u, False)
        # keep only the nodes reachable from the root, renumbered children first
        keep: list[int] = []
        seen_n: set[int] = set()
        nstack: list[tuple[int, bool]] = [(root, False)]
        while nstack:
            n, done = nstack.pop()
            if done:
                keep.append(n)
                continue
            if n <= 1 or n in seen_n:
                continue
            seen_n.add(n)
            nstack += [(n, True), (hi[n], False), (lo[n], False)]
        new = {0: 0, 1: 1, **{n: j + 2 for j, n in enumerate(keep)}}
        self.slot = [0, 0, *(slot[n] for n in keep)]
        self.mask = [0, 0, *(mask[n] for n in keep)]
        self.lo = [0, 0, *(new[lo[n]] for n in keep)]
        self.hi = [0, 0, *(new[hi[n]] for n in keep)]
        self.is_free = [False, False, *(is_free[n] for n in keep)]
        self.root = new[root]
        self.size = len(seen)  # CUDD's nodes, as `dd` counts them (terminal excluded)

    def __call__(self, values: Sequence[int]) -> bool:
        """The BDD's value at `values` (one value per slot; free slots unused)."""
        n = self.root
        slot, mask, lo, hi = self.slot, self.mask, self.lo, self.hi
        while n > 1:
            n = hi[n] if values[slot[n]] & mask[n] else lo[n]
        return n == 1

    def pick(self, values: list[int]) -> bool:
        """Fill the free slots of `values` with the least satisfying choice.

        Returns False (and leaves `values` alone) when no choice satisfies the
        BDD at the known slots.
        """
        slot, mask, lo, hi, is_free = self.slot, self.mask, self.lo, self.hi, self.is_free
        # depth first, low before high at free nodes, known bits followed; a
        # free node found unsatisfiable under the known bits is remembered as dead
        dead: set[int] = set()
        frames: list[int] = []  # the free nodes on the path
        chosen: list[int] = []  # 0 low, 1 high, for each of those
        n = self.root
        while True:
            if n > 1:
                if is_free[n]:
                    if n not in dead:
                        frames.append(n)
                        chosen.append(0)
                        n = lo[n]
                        continue
                else:
                    n = hi[n] if values[slot[n]] & mask[n] else lo[n]
                    continue
            elif n:
                break  # reached True
            # a dead end: back up to the last free node whose high branch is untried
            while True:
                if not frames:
                    return False
                if chosen[-1] == 0:
                    chosen[-1] = 1
                    n = hi[frames[-1]]
                    break
                dead.add(frames.pop())
                chosen.pop()
        for k in self.free_slots:
            values[k] = 0
        for f, c in zip(frames, chosen, strict=True):
            if c:
                values[slot[f]] |= mask[f]
        return True
