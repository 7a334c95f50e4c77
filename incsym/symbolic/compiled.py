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

    def __call__(self, values: Sequence[int]) -> bool:
        """The BDD's value at `values` (one value per slot; free slots unused)."""
        e = self.root
        neg = e & 1
        i = e >> 1
        slot, shift, lo, hi = self.slot, self.shift, self.lo, self.hi
        while i:
            e = hi[i] if (values[slot[i]] >> shift[i]) & 1 else lo[i]
            neg ^= e & 1
            i = e >> 1
        return not neg

    def pick(self, values: list[int]) -> bool:
        """Fill the free slots of `values` with the least satisfying choice.

        Returns False (and leaves `values` alone) when no choice satisfies the
        BDD at the known slots.
        """
        slot, shift, lo, hi, is_free = self.slot, self.shift, self.lo, self.hi, self.is_free
        # depth first, low before high at free nodes, known bits followed; an
        # edge found unsatisfiable under the known bits is remembered as dead
        dead: set[int] = set()
        frames: list[tuple[int, int]] = []  # (edge, 0 low tried | 1 high tried | 2 known)
        e = self.root
        while True:
            i = e >> 1
            if i == 0:
                if not e & 1:
                    break  # reached True
            elif e not in dead:
                if is_free[i]:
                    frames.append((e, 0))
                    e = lo[i] ^ (e & 1)
                else:
                    frames.append((e, 2))
                    e = (hi[i] if (values[slot[i]] >> shift[i]) & 1 else lo[i]) ^ (e & 1)
                continue
            # the edge `e` is unsatisfiable: back up to the last untried high branch
            while True:
                dead.add(e)
                if not frames:
                    return False
                pe, stage = frames.pop()
                if stage == 0:
                    frames.append((pe, 1))
                    e = hi[pe >> 1] ^ (pe & 1)
                    break
                e = pe
        for k in self.free_slots:
            values[k] = 0
        for pe, stage in frames:
            if stage == 1:
                j = pe >> 1
                values[slot[j]] |= 1 << shift[j]
        return True
