"""`Compiled`: a BDD copied into flat lists, for evaluation without CUDD calls.

A controller step or a simulated guarantee check asks one question of a BDD
at a concrete assignment. Through dd and omega that costs a cofactor with a
cube built from a dict (and, through omega, integer-to-bit conversion with
string formatting); here it is a walk down one path of plain Python lists.

An assignment is a list of values, one per *slot*: a slot is a variable name,
``x`` or ``x'``; the layout is fixed when compiling. Node ``i`` tests bit
``shift[i]`` of ``values[slot[i]]``. Edges are ``2 * node + complemented``;
node 0 is the constant True.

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
        slot = [0]
        shift = [0]
        lo = [0]
        hi = [0]
        free_flag = [False]
        free_set = set(free_bits)
        ids: dict[int, int] = {}
        # iterative DFS over regular nodes; children are numbered before parents
        def regular(f: Any) -> Any:
            return ~f if f.negated else f

        root = regular(u)
        stack: list[tuple[Any, bool]] = [(root, False)]
        while stack:
            f, done = stack.pop()
            key = int(f)
            if key in ids:
                continue
            if f.var is None:
                ids[key] = 0
                continue
            if not done:
                stack.append((f, True))
                for c in (f.low, f.high):
                    r = regular(c)
                    if int(r) not in ids:
                        stack.append((r, False))
                continue
            bit = f.var
            if bit not in where:
                raise ValueError(f"bit {bit} of the BDD is not in the slot layout")
            k, i = where[bit]
            edges = []
            for c in (f.low, f.high):
                r = regular(c)
                edges.append(2 * ids[int(r)] + (1 if c.negated else 0))
            ids[key] = len(slot)
            slot.append(k)
            shift.append(i)
            lo.append(edges[0])
            hi.append(edges[1])
            free_flag.append(bit in free_set)
        self.root = 2 * ids[int(root)] + (1 if u.negated else 0)
        self.slot, self.shift, self.lo, self.hi = slot, shift, lo, hi
        self.is_free = free_flag
        self.size = len(slot) - 1
        # for the walk: children at 2*i (bit 0) and 2*i + 1 (bit 1), bit masks
        self.kids = [e for pair in zip(lo, hi, strict=True) for e in pair]
        self.mask = [1 << k for k in shift]

    def __call__(self, values: Sequence[int]) -> bool:
        """The BDD's value at `values` (one value per slot; free slots unused)."""
        e = self.root
        neg = e & 1
        i = e >> 1
        slot, mask, kids = self.slot, self.mask, self.kids
        while i:
            e = kids[2 * i + 1] if values[slot[i]] & mask[i] else kids[2 * i]
            neg ^= e & 1
            i = e >> 1
        return not neg

    def pick(self, values: list[int]) -> bool:
        """Fill the free slots of `values` with the least satisfying choice.

        Returns False (and leaves `values` alone) when no choice satisfies the
        BDD at the known slots.
        """
        slot, mask, kids, is_free = self.slot, self.mask, self.kids, self.is_free
        # depth first, low before high at free nodes, known bits followed; an
        # edge of a free node found unsatisfiable under the known bits is
        # remembered as dead
        dead: set[int] = set()
        frames: list[int] = []  # edges of the free nodes on the path, low branch
        chosen: list[int] = []  # 0 low, 1 high, for each of those
        e = self.root
        while True:
            i = e >> 1
            if i:
                if is_free[i]:
                    if e not in dead:
                        frames.append(e)
                        chosen.append(0)
                        e = kids[2 * i] ^ (e & 1)
                        continue
                else:
                    e = (kids[2 * i + 1] if values[slot[i]] & mask[i] else kids[2 * i]) ^ (e & 1)
                    continue
            elif not e & 1:
                break  # reached True
            # a dead end: back up to the last free node whose high branch is untried
            while True:
                if not frames:
                    return False
                if chosen[-1] == 0:
                    chosen[-1] = 1
                    fe = frames[-1]
                    e = kids[2 * (fe >> 1) + 1] ^ (fe & 1)
                    break
                dead.add(frames.pop())
                chosen.pop()
        for k in self.free_slots:
            values[k] = 0
        for fe, c in zip(frames, chosen, strict=True):
            if c:
                j = fe >> 1
                values[slot[j]] |= mask[j]
        return True
