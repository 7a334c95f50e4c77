"""Value objects of a loaded spec. The loader validates; these trust their inputs.

References: Kamale, Haesaert, Vasile, "Cautious Planning with Incremental
Symbolic Perception", ICRA 2023, Def. 1-3 (trees), Sec. IV-B (TS_C, TS_T).
"""

from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Literal

from incsym.errors import Location
from incsym.expr.ast import Expr

if TYPE_CHECKING:
    import networkx as nx

Symbol = str
CellId = str
Action = str
Part = Literal["env_init", "env_safety", "env_prog", "sys_init", "sys_safety", "sys_prog"]
PARTS: tuple[Part, ...] = (
    "env_init",
    "env_safety",
    "env_prog",
    "sys_init",
    "sys_safety",
    "sys_prog",
)


@dataclass(frozen=True)
class Dynamic:
    """A tree's dynamic group: leaves whose true value the world changes between steps.

    `members` are sibling leaves (or every node of one level, all leaves);
    `changes` are the allowed changes ``(a, b)``, ``b`` None when the object
    leaves; `eventually` the fairness set (None standing for ``none``), empty
    without fairness; `dwell` the least number of steps a state holds between
    two changes (1: no bound). See docs/semantics.md, section 3.1.
    """

    members: tuple[Symbol, ...]
    changes: tuple[tuple[Symbol, Symbol | None], ...]
    eventually: tuple[Symbol | None, ...]
    dwell: int
    loc: Location = field(compare=False)
    level: str | None = None  # the level's name, when declared by `level:`
    eventually_loc: Location | None = field(default=None, compare=False)
    dwell_loc: Location | None = field(default=None, compare=False)

    def next(self, member: Symbol) -> tuple[Symbol, ...]:
        """The members `member` may change to, in change order."""
        out: list[Symbol] = []
        for a, b in self.changes:
            if a == member and b is not None and b not in out:
                out.append(b)
        return tuple(out)

    def gone(self, member: Symbol) -> bool:
        """Whether the object may leave while at `member` (a change ``member -> none``)."""
        return any(a == member and b is None for a, b in self.changes)

    def describe(self) -> str:
        """`level light_color` or `symbols a, b`, for messages."""
        return (f"level {self.level}" if self.level is not None
                else f"symbols {', '.join(self.members)}")


@dataclass(frozen=True)
class Tree:
    """A symbolic refinement tree; `nodes` in pre-order, root first.

    Pre-order numbering makes every subtree a contiguous interval, which is
    how "this node or any descendant" becomes two integer comparisons.
    """

    name: str
    nodes: tuple[Symbol, ...]
    parent: dict[Symbol, Symbol | None]
    children: dict[Symbol, tuple[Symbol, ...]]
    levels: tuple[str, ...]
    max_objects: int
    loc: Location
    resolution: tuple[tuple[float, int], ...] | None = None
    guaranteed: tuple[tuple[float, int], ...] | None = None
    table_loc: Location | None = None  # the tree's own `resolution` (else `guaranteed`) line
    dynamic: Dynamic | None = None  # the leaves the world changes (docs/semantics.md, 3.1)

    @property
    def root(self) -> Symbol:
        return self.nodes[0]

    @cached_property
    def index(self) -> dict[Symbol, int]:
        """1-based pre-order index of each node (0 means "nothing known")."""
        return {n: i + 1 for i, n in enumerate(self.nodes)}

    @cached_property
    def depth(self) -> dict[Symbol, int]:
        out: dict[Symbol, int] = {}
        for n in self.nodes:
            p = self.parent[n]
            out[n] = 0 if p is None else out[p] + 1
        return out

    @cached_property
    def size(self) -> dict[Symbol, int]:
        """Number of nodes in the subtree of each node."""
        out: dict[Symbol, int] = {}
        for n in reversed(self.nodes):
            out[n] = 1 + sum(out[c] for c in self.children[n])
        return out

    def subtree(self, node: Symbol) -> tuple[int, int]:
        """Index interval [lo, hi] of `node` and its descendants."""
        lo = self.index[node]
        return lo, lo + self.size[node] - 1

    def is_leaf(self, node: Symbol) -> bool:
        return not self.children[node]

    @cached_property
    def leaves(self) -> tuple[Symbol, ...]:
        return tuple(n for n in self.nodes if self.is_leaf(n))

    @cached_property
    def height(self) -> int:
        return max(self.depth.values())

    def ancestors(self, node: Symbol) -> list[Symbol]:
        """`node` and its ancestors, nearest first."""
        out = [node]
        while (p := self.parent[out[-1]]) is not None:
            out.append(p)
        return out

    def slots(self) -> tuple[str, ...]:
        """Names of the object slots of this tree (one per trackable object)."""
        if self.max_objects == 1:
            return (self.name,)
        return tuple(f"{self.name}{i}" for i in range(1, self.max_objects + 1))

    def dwell_var(self, slot: str) -> str | None:
        """The counter variable of `slot` for a dynamic level with `dwell` >= 2, else None."""
        if self.dynamic is None or self.dynamic.dwell < 2:
            return None
        return f"{slot}_dwell"


@dataclass(frozen=True)
class Perception:
    """Horizon and per-distance resolution (deepest depth resolvable, and guaranteed)."""

    horizon: float
    resolution: tuple[tuple[float, int], ...]  # (distance, depth), distance descending
    guaranteed: tuple[tuple[float, int], ...]
    initial: Literal["empty", "any"]
    loc: Location
    resolution_loc: Location | None = None  # the line of perception.resolution
    initial_loc: Location | None = None  # perception.initial's line, else perception's own

    @staticmethod
    def depth_at(table: tuple[tuple[float, int], ...], distance: float) -> int:
        """Deepest depth listed at `distance` or farther; -1 when none."""
        best = -1
        for d, depth in table:
            if d + 1e-9 >= distance:
                best = max(best, depth)
        return best


@dataclass(frozen=True)
class CellGraph:
    """Cells and weighted edges of a layout, in the order the YAML gives them.

    Plain Python rather than networkx: loading a spec must not pay networkx's
    import (about 0.1 s, a third of an `incsym synth` process). `distances_to`
    follows networkx's Dijkstra step for step (same heap order, same sums), and
    `to_networkx` rebuilds the graph networkx would have held, for the
    simulator's `approach_path`.
    """

    nodes: tuple[CellId, ...]
    edges: tuple[tuple[CellId, CellId, float], ...]

    @cached_property
    def succ(self) -> dict[CellId, dict[CellId, float]]:
        out: dict[CellId, dict[CellId, float]] = {c: {} for c in self.nodes}
        for src, dst, w in self.edges:
            out[src][dst] = w
        return out

    @cached_property
    def pred(self) -> dict[CellId, dict[CellId, float]]:
        out: dict[CellId, dict[CellId, float]] = {c: {} for c in self.nodes}
        for src, dst, w in self.edges:
            out[dst][src] = w
        return out

    def __contains__(self, cell: object) -> bool:
        return cell in self.succ

    def distances_to(self, target: CellId) -> dict[CellId, float]:
        """Shortest weighted distance from each cell that reaches `target`."""
        dist: dict[CellId, float] = {}
        seen: dict[CellId, float] = {target: 0}
        counter = itertools.count()
        fringe: list[tuple[float, int, CellId]] = [(0, next(counter), target)]
        while fringe:
            d, _, v = heapq.heappop(fringe)
            if v in dist:
                continue
            dist[v] = d
            for u, w in self.pred[v].items():
                du = d + w
                if u not in dist and (u not in seen or du < seen[u]):
                    seen[u] = du
                    heapq.heappush(fringe, (du, next(counter), u))
        return dist

    def to_networkx(self) -> nx.DiGraph:
        import networkx as nx

        g = nx.DiGraph()
        g.add_nodes_from(self.nodes)
        g.add_weighted_edges_from(self.edges)
        return g


def straight_layout(n: int) -> CellGraph:
    """Unit cells c{n} -> ... -> c1 -> c0; c0 is the target (the object's cell)."""
    return CellGraph(tuple(f"c{i}" for i in range(n, -1, -1)),
                     tuple((f"c{i}", f"c{i - 1}", 1.0) for i in range(n, 0, -1)))


@dataclass(frozen=True)
class Layout:
    """TS_C: cells, weighted transitions and the target cell (ego frame)."""

    graph: CellGraph
    target: CellId
    straight: bool
    loc: Location

    @cached_property
    def distance(self) -> dict[CellId, float]:
        """Weight of the shortest path from each cell to the target."""
        return self.graph.distances_to(self.target)

    def cells_within(self, horizon: float) -> tuple[CellId, ...]:
        """Cells within the horizon, farthest first (ties by name)."""
        dist = self.distance
        cells = [c for c in self.graph.nodes if c in dist and dist[c] <= horizon + 1e-9]
        return tuple(sorted(cells, key=lambda c: (-dist[c], c)))

    def successors(self, cell: CellId) -> tuple[CellId, ...]:
        return tuple(sorted(self.graph.succ[cell]))

    def predecessors(self, cell: CellId) -> tuple[CellId, ...]:
        return tuple(sorted(self.graph.pred[cell]))


@dataclass(frozen=True)
class Rule:
    """A named GR(1) conjunct written by the user, with its YAML location."""

    name: str
    part: Part
    text: str
    expr: Expr
    loc: Location


@dataclass(frozen=True)
class Actions:
    """System variables (actions), their exclusivity and the stationary condition."""

    names: tuple[Action, ...]
    exclusive: Literal["exactly_one", "at_most_one", "none"]
    stationary: Expr
    stationary_text: str
    constraints: tuple[Rule, ...]
    loc: Location
    exclusive_loc: Location | None = None  # the `exclusive` key's line, when given

    @property
    def exclusivity_loc(self) -> Location:
        """Where the exclusivity formula comes from: `exclusive`, else `actions`."""
        return self.exclusive_loc or self.loc


GLITCH_KINDS = ("persistence", "motion", "appearance", "stationary", "dynamic", "rules",
                "lines")
"""The kinds of env_safety conjuncts a glitch may break (``synthesis.glitches``,
``synth --glitches``): knowledge persists and refines (`tree`), objects move
along the layout (`layout`), appear only where they may (`perception`), stay
put while the car stands (`movement`), a dynamic tree's level changes
(`dynamic`), env_safety rules (`rule`), and an
imported file's transition lines."""

GLITCH_KIND_OF = {"tree": "persistence", "layout": "motion", "perception": "appearance",
                  "movement": "stationary", "dynamic": "dynamic", "rule": "rules"}
"""The glitch kind of a breakable conjunct by its origin's kind (others: ``lines``)."""


@dataclass(frozen=True)
class Settings:
    """GR(1) game semantics (see docs/semantics.md)."""

    moore: bool = False
    plus_one: bool = False
    qinit: str = "\\A \\E"
    resilience: int = 0  # the glitch budget K (docs/semantics.md, section 14)
    glitches: tuple[str, ...] = ()  # the kinds of assumptions a glitch may break; () = all


@dataclass(frozen=True)
class Spec:
    """A whole validated spec file."""

    name: str
    file: str
    description: str
    trees: tuple[Tree, ...]
    perception: Perception
    layout: Layout
    actions: Actions
    rules: tuple[Rule, ...]
    settings: Settings
    source_sha256: str
    symbols: dict[Symbol, Tree] = field(default_factory=dict)
    expect: str | None = None  # `expect:` (realizable | unrealizable), for `incsym batch`
    expect_line: int = 0
    #: the spec of its `fallback:` block (a minimal-risk maneuver; docs/faults.md)
    fallback: Spec | None = field(default=None, compare=False, repr=False)
    fallback_line: int = 0

    def tree_of(self, symbol: Symbol) -> Tree:
        return self.symbols[symbol]

    def resolution(self, tree: Tree) -> tuple[tuple[float, int], ...]:
        return tree.resolution if tree.resolution is not None else self.perception.resolution

    def table_loc(self, tree: Tree) -> Location:
        """The line of the resolution table that holds for `tree`: its own, else the spec's."""
        return tree.table_loc or self.perception.resolution_loc or self.perception.loc

    def guaranteed(self, tree: Tree) -> tuple[tuple[float, int], ...]:
        if tree.guaranteed is not None:
            return tree.guaranteed
        if tree.resolution is not None:
            return tree.resolution
        return self.perception.guaranteed
