"""The worlds of a scenario's trials: one draw per trial (`World`), what each system
did in it (`TrialResult`), the approach path and the step limit.

`incsym.sim.simulate` steps the controllers through these worlds (and re-exports
every name here); docs/semantics.md, sections 10.1 and 10.8, states the draws.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import Any

import networkx as nx

from incsym.model.spec import Spec
from incsym.scenario.dynamics import Trajectory
from incsym.scenario.loader import ABSENT, Scenario
from incsym.translate.gr1 import GR1Spec, Variant


@dataclass(frozen=True)
class World:
    """One trial's draw: the true leaf per tree and the resolution path.

    `truth` is each object's leaf at the first step; a tree with `dynamic`
    trajectories (a scenario's ``dynamics:``) changes it step by step:
    `leaf(tree, t)` is the world's true state at step t, whatever either car
    does, so both cars of a paired trial see the same world.
    """

    truth: dict[str, str]  # tree -> leaf or "absent"
    u: dict[str, float]  # tree -> one uniform: the resolution path
    missed: dict[str, bool] = field(default_factory=dict)  # tree -> a missed detection
    levels: dict[str, tuple[float, ...]] = field(default_factory=dict)  # independent trees
    dynamic: dict[str, Trajectory] = field(default_factory=dict)  # tree -> its states

    def leaf(self, tree: str, t: int) -> str:
        """The true leaf of `tree`'s object at step `t` (or ``absent``)."""
        traj = self.dynamic.get(tree)
        return self.truth[tree] if traj is None else traj.at(t)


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
    waited: int = 0  # steps the car stood still with the event's object at the target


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
    dynamic: dict[str, Trajectory] = {}
    for tree in sc.spec.trees:  # drawn only for dynamics, so other scenarios keep their stream
        model = sc.dynamics.get(tree.name)
        if model is not None:
            dynamic[tree.name] = model.trajectory(truth[tree.name], rng.random())
    if dynamic:
        truth = {t: (dynamic[t].at(0) if t in dynamic else leaf) for t, leaf in truth.items()}
    return World(truth, u, missed, levels, dynamic)


def approach_path(gr1: GR1Spec) -> list[str]:
    """Cells the object passes through, from the horizon edge to the target."""
    assert gr1.spec is not None, "simulation needs a YAML spec"
    return spec_approach(gr1.spec)


def step_limit(sc: Scenario) -> int:
    """The most steps a trial may take: four per cell of the approach (objects placed
    behind included) and two more, plus the longest wait the world's dynamics allow."""
    behind = max(sc.placement.values(), default=0)
    return (4 * (len(spec_approach(sc.spec)) + behind + 2) +
            sum(m.steps_allowed() for m in sc.dynamics.values()))


def spec_approach(spec: Spec) -> list[str]:
    """`approach_path` of the spec `spec`."""
    lay = spec.layout
    cells = lay.cells_within(spec.perception.horizon)
    start = cells[0]  # the farthest cell within the horizon
    path: list[str] = nx.shortest_path(lay.graph.to_networkx(), start, lay.target, weight="weight")
    return path
