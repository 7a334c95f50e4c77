"""Draw paired worlds, step the symbolic controllers through them, measure s.

Each trial draws, once, the ground truth of every tree and one uniform number
u per tree (the resolution path); both systems see that same draw (common
random numbers). Level j is resolved at distance d when u <= P_j(d). Because
P_j(d) never falls as the car approaches and never exceeds P_{j-1}(d), the
resolved levels form a prefix that only grows, and the chance that level j is
resolved by distance d is exactly P_j(d), as the scenario states.
A tree with `coupling: independent` draws one uniform u_j per level instead:
level j's own recognition fires at distance d when u_j < P_j(d), and the car
knows the deepest level that has fired (the coarser ones are implied), so a
finer level may be known at first detection. The incremental car perceives
the deepest resolved ancestor of the true leaf, the baseline only the leaf
once it is resolved.

Performance (Kamale et al., ICRA 2023, Sec. V-B): s = w(c_d ->* c_target),
the shortest-path weight in TS_C from the cell where the event was first
sensed to the target cell.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import Any, cast

import networkx as nx

from incsym.errors import AssumptionViolation, ScenarioError, SimulationError
from incsym.model.spec import Perception, Tree
from incsym.scenario.loader import ABSENT, Scenario
from incsym.synth.controller import Controller, State, show_slot
from incsym.translate.formula import to_bdd
from incsym.translate.gr1 import GR1Spec, Variant, stationary_formula


@dataclass(frozen=True)
class World:
    """One trial's draw: the true leaf per tree and the resolution path."""

    truth: dict[str, str]  # tree -> leaf or "absent"
    u: dict[str, float]  # tree -> one uniform: the resolution path
    missed: dict[str, bool] = field(default_factory=dict)  # tree -> a missed detection
    levels: dict[str, tuple[float, ...]] = field(default_factory=dict)  # independent trees


@dataclass
class TrialResult:
    """What one system did in one trial."""

    trial: int
    system: Variant
    truth: dict[str, str]
    first_cell: str | None
    s: float | None
    chosen: str
    steps: list[dict[str, Any]] = field(default_factory=list)


def draw_worlds(sc: Scenario) -> list[World]:
    """All trials' draws, from `sc.seed`, in trial order."""
    rng = random.Random(sc.seed)
    return [draw_world(sc, rng) for _ in range(sc.trials)]


def draw_world(sc: Scenario, rng: random.Random) -> World:
    """One trial's draw from `rng` (`draw_worlds` calls it once per trial, in order)."""
    truth: dict[str, str] = {}
    u: dict[str, float] = {}
    levels: dict[str, tuple[float, ...]] = {}
    for tree in sc.spec.trees:
        r = rng.random()
        acc = 0.0
        choice = ABSENT
        dist = sc.ground_truth[tree.name]
        for leaf in (*tree.leaves, ABSENT):
            p = dist.get(leaf, 0.0)
            if p <= 0:
                continue
            acc += p
            choice = leaf
            if r < acc:
                break
        truth[tree.name] = choice
        u[tree.name] = rng.random()
        if sc.coupling_of(tree.name) == "independent":
            # u above stays the draw of level 0, so nested trees keep their stream
            levels[tree.name] = (u[tree.name],
                                 *(rng.random() for _ in range(tree.height)))
    missed: dict[str, bool] = {}
    for tname, p in sc.missed_detection.items():
        if p > 0:  # drawn only when asked for, so other scenarios keep their stream
            missed[tname] = rng.random() < p
    return World(truth, u, missed, levels)


def approach_path(gr1: GR1Spec) -> list[str]:
    """Cells the object passes through, from the horizon edge to the target."""
    spec = gr1.spec
    assert spec is not None, "simulation needs a YAML spec"
    lay = spec.layout
    cells = lay.cells_within(spec.perception.horizon)
    start = cells[0]  # the farthest cell within the horizon
    path: list[str] = nx.shortest_path(lay.graph, start, lay.target, weight="weight")
    return path


class Simulator:
    """Steps one controller through worlds of one scenario."""

    def __init__(self, sc: Scenario, ctrl: Controller) -> None:
        self.sc = sc
        self.ctrl = ctrl
        self.gr1 = ctrl.gr1
        self.path = approach_path(self.gr1)
        self._stationary = to_bdd(stationary_formula(sc.spec), ctrl.aut)
        self._moving_cache: dict[tuple[bool, ...], bool] = {}

    def _knowledge(self, world: World, tree_name: str, distance: float) -> str | None:
        tree = next(t for t in self.sc.spec.trees if t.name == tree_name)
        leaf = world.truth[tree_name]
        if leaf == ABSENT:
            return None
        if world.missed.get(tree_name) and distance > self._forced(tree, leaf) + 1e-9:
            return None  # a missed detection: unseen until the spec forces perception
        resolved = -1
        own = world.levels.get(tree_name)
        if own is not None:  # independent: the deepest level whose own draw has fired
            for j in range(tree.height, -1, -1):
                if own[j] < self.sc.p_resolved(tree_name, j, distance):
                    resolved = j
                    break
        else:
            for j in range(tree.height + 1):
                if world.u[tree_name] <= self.sc.p_resolved(tree_name, j, distance):
                    resolved = j
                else:
                    break
        if self.gr1.variant == "baseline":
            return leaf if resolved >= tree.depth[leaf] else None
        if resolved < 0:
            return None
        chain = list(reversed(tree.ancestors(leaf)))  # root first
        return chain[min(resolved, len(chain) - 1)]

    def _forced(self, tree: Tree, leaf: str) -> float:
        """The farthest distance at which the spec forces this object to be perceived."""
        need = 0 if self.gr1.variant == "incremental" else tree.depth[leaf]
        gua = self.sc.spec.guaranteed(tree)
        dists = [self.sc.spec.layout.distance[c] for c in self.path]
        forced = [d for d in dists if Perception.depth_at(gua, d) >= need]
        return max(forced, default=0.0)

    def _env(self, world: World, pos: int) -> dict[str, int]:
        """Perception when the first object is at path position `pos` (others behind it)."""
        env = {v: 0 for v in self.gr1.env_vars}
        for tree in self.sc.spec.trees:
            tpos = pos - self.sc.placement.get(tree.name, 0)
            if 0 <= tpos < len(self.path):
                cell = self.path[tpos]
                distance = self.sc.spec.layout.distance[cell]
                node = self._knowledge(world, tree.name, distance)
                if node is None:
                    continue
                slot = tree.slots()[0]
                env[slot] = tree.index[node]
                env[f"{slot}_cell"] = self.gr1.variables[f"{slot}_cell"].values.index(cell)
        return env

    def _moving(self, state: State) -> bool:
        key = tuple(bool(state.get(a)) for a in self.gr1.sys_vars)
        if key not in self._moving_cache:
            aut = self.ctrl.aut
            r = aut.let({a: bool(state.get(a)) for a in self.gr1.sys_vars}, self._stationary)
            self._moving_cache[key] = r == aut.false
        return self._moving_cache[key]

    def run(self, trial: int, world: World, keep_steps: bool = False) -> TrialResult:
        """Run one trial until every object has passed the target."""
        ctrl = self.ctrl
        event_slot = next(t for t in self.sc.spec.trees if t.name == self.sc.event).slots()[0]
        pos = -1  # the objects start just beyond the horizon
        behind = max(self.sc.placement.values(), default=0)
        limit = 4 * (len(self.path) + behind + 2)
        env = self._env(world, pos)
        try:
            state = ctrl.initial(env)
        except AssumptionViolation as exc:
            raise self._scenario_error(trial, 0, exc) from None
        self._check_sys(None, state, trial, 0)
        steps = [state]
        first: tuple[str, str] | None = None
        for k in range(1, limit + 1):
            if self._moving(state):
                pos += 1
            if pos >= len(self.path) + behind:
                break
            env = self._env(world, pos)
            try:
                nxt = ctrl.step(state, env)
            except AssumptionViolation as exc:
                raise self._scenario_error(trial, k, exc) from None
            self._check_sys(state, nxt, trial, k)
            state = nxt
            steps.append(state)
            if first is None and state.get(event_slot):
                cell = self.gr1.variables[f"{event_slot}_cell"].show(state[f"{event_slot}_cell"])
                first = (cell, "+".join(a for a in self.gr1.sys_vars if state.get(a)) or "-")
        else:
            raise SimulationError(f"{self.sc.file}: trial {trial}: the {self.gr1.variant} car did "
                              f"not pass the target within {limit} steps (it stands still)")
        if first is None:
            raise SimulationError(f"{self.sc.file}: trial {trial}: the {self.gr1.variant} car "
                                  "never perceived the event; the spec must guarantee the "
                                  "exact symbol at the target")
        cell, chosen = first
        s = float(self.sc.spec.layout.distance[cell])
        rows = [self._row(st) for st in steps] if keep_steps else []
        return TrialResult(trial, cast(Variant, self.gr1.variant), dict(world.truth), cell, s,
                           chosen, rows)

    def _row(self, state: State) -> dict[str, Any]:
        return {"perception": {sl: show_slot(self.gr1, sl, state) for sl in self.gr1.slots},
                "actions": [a for a in self.gr1.sys_vars if state.get(a)]}

    def _scenario_error(self, trial: int, step: int, exc: Exception) -> ScenarioError:
        from incsym.errors import Location

        return ScenarioError(Location(self.sc.file, self.sc.resolution_line, "resolution"),
                             f"trial {trial}, step {step} ({self.gr1.variant}): the sampled "
                             f"perception is not admitted by the spec: {exc}")

    def _check_sys(self, state: State | None, nxt: State, trial: int, step: int) -> None:
        """Independent check of the controller's move against the guarantees."""
        game = self.ctrl.game
        aut = game.aut
        if state is None:
            part, now, after, whole = "sys_init", nxt, None, aut.init["sys"]
        else:
            part, now, after, whole = "sys_safety", state, nxt, aut.action["sys"]
        vals = {k: v for k, v in now.items() if not k.startswith("_")}
        if after is not None:
            vals.update({f"{k}'": v for k, v in after.items() if not k.startswith("_")})
        if aut.let(vals, whole) == aut.true:
            return
        for origin in game.broken(part, now, after):
            raise SimulationError(f"internal error: trial {trial}, step {step}: the controller "
                                  f"violated the guarantee {origin}")
