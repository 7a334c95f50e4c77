"""The conjuncts of a dynamic level: changes while standing and moving, fairness, dwell.

`SlotDynamics` emits, for one object slot of a tree with `dynamic:`, the
formulas of docs/semantics.md, section 3.1: P3 for static knowledge and D1
for the knowledge that may change while the car stands still, P5 with
leaving, P6 with changes, the fairness D2 and the dwell counter D3 to D6.
`next_dwell` computes the counter from the knowledge, for traces and the
simulator, which never give it.
"""

from __future__ import annotations

from typing import Protocol

from incsym.errors import Location
from incsym.model.spec import Dynamic, Part, Tree
from incsym.translate.formula import (
    F,
    Same,
    conj,
    disj,
    eq,
    imp,
    in_set,
    neg,
)
from incsym.translate.origin import Origin


class Emitter(Protocol):
    """What `SlotDynamics` writes to: the translation's context (`translate.gr1`)."""

    def add(self, part: Part, f: F, origin: Origin) -> None: ...


def _names(items: tuple[str | None, ...] | list[str | None]) -> str:
    shown = ["none" if b is None else b for b in items]
    return shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " or " + shown[-1]


class SlotDynamics:
    """The dynamic-level formulas of one slot `slot` of `tree` (which has `dynamic`)."""

    def __init__(self, ctx: Emitter, slot: str, tree: Tree) -> None:
        assert tree.dynamic is not None
        self.ctx = ctx
        self.slot = slot
        self.tree = tree
        self.dyn: Dynamic = tree.dynamic
        idx = tree.index
        dyn = self.dyn
        self.members = [idx[m] for m in dyn.members]
        # Leave: members that may leave and their ancestors
        leave: list[str] = []
        for a in dyn.members:
            if dyn.gone(a):
                for n in tree.ancestors(a):
                    if n not in leave:
                        leave.append(n)
        self.leave = sorted(idx[n] for n in leave)
        self.leave_nodes = set(leave)
        # X: the knowledge that may change while the car stands still, in pre-order
        self.changing = [n for n in tree.nodes
                         if n in self.leave_nodes or (n in dyn.members and dyn.next(n))]

    def _origin(self, detail: str, loc: Location | None = None) -> Origin:
        return Origin("dynamic", self.tree.name, loc if loc is not None else self.dyn.loc,
                      detail)

    def stationary(self, stationary: F, movement: Origin) -> None:
        """P3 for static knowledge and D1 for each node of X."""
        ctx, k, c = self.ctx, self.slot, f"{self.slot}_cell"
        idx = self.tree.index
        changing = [idx[n] for n in self.changing]
        ctx.add("env_safety", imp(conj([stationary, neg(in_set(k, changing))]),
                                  conj([Same(c), Same(k)])), movement)
        for n in self.changing:
            nxt = self.dyn.next(n) if n in self.dyn.members else ()
            stay = conj([Same(c), in_set(k, [idx[n], *(idx[b] for b in nxt)], True)])
            options: list[F] = [stay]
            gone = n in self.leave_nodes
            if gone:
                options.append(conj([eq(c, 0, True), eq(k, 0, True)]))
            what = [f"{n} stays"]
            if nxt:
                what.append(f"changes to {_names(list(nxt))}")
            if gone:
                what.append("leaves")
            detail = "standing still: " + (", ".join(what[:-1]) + " or " + what[-1]
                                           if len(what) > 1 else what[0])
            ctx.add("env_safety", imp(conj([stationary, eq(k, idx[n])]), disj(options)),
                    self._origin(detail))

    def motion(self, nxt: F, detail: str) -> tuple[F, str]:
        """P5 from a non-target cell: the object may also leave (if some member may)."""
        if not self.leave:
            return nxt, detail
        k, c = self.slot, f"{self.slot}_cell"
        return (disj([nxt, conj([eq(c, 0, True), in_set(k, self.leave)])]),
                f"{detail} (or leaves)")

    def persistence(self, node: str, moving: F) -> bool:
        """P6 for a member with changes (True), or False: the static P6 applies."""
        if node not in self.dyn.members:
            return False
        nxt = self.dyn.next(node)
        if not nxt:
            return False
        ctx, k, c = self.ctx, self.slot, f"{self.slot}_cell"
        idx = self.tree.index
        ctx.add("env_safety",
                imp(conj([moving, eq(k, idx[node]), neg(eq(c, 0, True))]),
                    in_set(k, [idx[node], *(idx[b] for b in nxt)], True)),
                self._origin(f"moving: {node} stays or changes to {_names(list(nxt))}"))
        return True

    def extra(self) -> None:
        """The fairness D2 and the dwell counter D3 to D6."""
        ctx, k, c = self.ctx, self.slot, f"{self.slot}_cell"
        dyn, idx = self.dyn, self.tree.index
        if dyn.eventually:
            others = [m for m in dyn.members if m not in dyn.eventually]
            ctx.add("env_prog", neg(in_set(k, [idx[m] for m in others])),
                    self._origin(f"fairness: {self.slot} does not stay at "
                                 f"{_names(list(others))} for ever (eventually: "
                                 f"{_names(list(dyn.eventually))})", dyn.eventually_loc))
        h = self.tree.dwell_var(self.slot)
        if h is None:
            return
        top = dyn.dwell - 1
        loc = dyn.dwell_loc
        ctx.add("env_init", imp(eq(c, 0), eq(h, 0)),
                self._origin("dwell: no object, the counter rests at 0", loc))
        ctx.add("env_safety", imp(neg(in_set(k, self.members, True)), eq(h, 0, True)),
                self._origin("dwell: not at the dynamic level, the counter is 0", loc))
        changes = [conj([eq(k, idx[a]), in_set(k, [idx[b] for b in dyn.next(a)], True)])
                   for a in dyn.members if dyn.next(a)]
        ctx.add("env_safety", imp(disj(changes), conj([eq(h, top), eq(h, 0, True)])),
                self._origin(f"dwell: a change needs the state held {dyn.dwell} steps", loc))
        count = conj([imp(eq(h, v), eq(h, min(v + 1, top), True)) for v in range(top + 1)])
        ctx.add("env_safety", imp(conj([in_set(k, self.members), Same(k)]), count),
                self._origin(f"dwell: holding, the counter counts up to {top}", loc))


def next_dwell(dyn: Dynamic, index: dict[str, int], k: int, h: int, k_next: int) -> int:
    """The dwell counter after the step from knowledge `k` (counter `h`) to `k_next`.

    Exactly what D3 to D6 allow, choosing ``dwell - 1`` where they leave it
    free (entering the dynamic level: the most permissive value).
    """
    members = {index[m] for m in dyn.members}
    top = dyn.dwell - 1
    if k_next not in members:
        return 0
    if k not in members:
        return top
    if k_next == k:
        return min(h + 1, top)
    return 0
