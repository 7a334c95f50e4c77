"""Sensor faults injected step by step, and the run-time monitor that checks every
perception against the environment assumptions before the controller steps.

`Injector` turns the fault-free perception of each step into the faulty one,
by the scenario's fault models (incsym.scenario.faults), from one seed per
trial: it draws the same two uniforms per tree, model and step whatever the
outcome, so two scenarios that differ only in a probability see the same
draws (common random numbers: a sweep over a fault rate gives smooth curves).

`monitored_run` steps a controller through one trial with faults. Before each
step the perception is checked against env_init / env_safety (the spec's own
assumptions, compiled); a perception that breaks one is counted by the
conjunct it breaks and handled by the policy (`--on-violation`):

- ``error``: the trial stops there (not finished), as `incsym play` stops;
- ``hold``: each tree's last admitted knowledge is kept (its object moved
  along the known layout as the car moves) until a perception consistent with
  it arrives; a trial stops only if no held perception is admissible.
- ``fallback``: at the first violation the spec's fallback controller (its
  `fallback:` block, checked beforehand to take over from every state the
  primary reaches: incsym.assess.fallback) takes over for the rest of the
  trial, fed like ``hold``.

Every move is also checked against the guarantees on the fault-free perception
of the same world: a move that breaks one there while the event's object is at
the target (where the spec's perception is exact) is a *bad action by the
ground truth* (moving on at a stop sign the faulty perception hid, proceeding
on red); one that breaks one farther away is a *deviation* (another maneuver
than the fault-free car's).
"""

from __future__ import annotations

import random
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from incsym.model.spec import Tree
from incsym.scenario.faults import FaultModel
from incsym.sim.worlds import TrialResult

#: The simulator and its world (incsym.sim.simulate.Simulator / World; not imported:
#: simulate imports this module).
Simulator = Any
World = Any

POLICIES = ("error", "hold", "fallback")


@dataclass
class TreeSlot:
    """Where one tree's perception sits in the environment vector."""

    tree: Tree
    knowledge: int  # index in env of the slot's node
    cell: int  # index in env of the slot's cell
    cells: list[int]  # path position -> cell value


@dataclass
class _TreeState:
    dropout: int = 0  # steps of dropout left
    phantom: int = 0  # steps of phantom left
    phantom_node: int = 0
    history: list[tuple[int, int]] = field(default_factory=list)  # fault-free (node, cell)


class Injector:
    """The fault models of one trial, applied step by step."""

    def __init__(self, models: tuple[FaultModel, ...], slots: list[TreeSlot],
                 dists: list[float], seed: int) -> None:
        self.slots = slots
        self.dists = dists
        self.by_tree = {s.tree.name: [m for m in models if m.tree == s.tree.name] for s in slots}
        self.rng = random.Random(seed)
        self.state = {s.tree.name: _TreeState() for s in slots}
        self.injected: Counter[str] = Counter()

    def apply(self, env: tuple[int, ...], positions: dict[str, int]) -> tuple[int, ...]:
        """The faulty perception of this step from the fault-free `env`, with each tree's
        object (or, when absent, its would-be place) at path position `positions[tree]`."""
        out = list(env)
        n = len(self.dists)
        for slot in self.slots:
            tree = slot.tree
            st = self.state[tree.name]
            node, cell = env[slot.knowledge], env[slot.cell]
            st.history.append((node, cell))
            tpos = positions.get(tree.name, -1)
            dist = self.dists[tpos] if 0 <= tpos < n else None
            for m in self.by_tree[tree.name]:
                u, pick = self.rng.random(), self.rng.random()
                p = 0.0 if dist is None else m.p_at(dist)
                if m.kind == "latency":
                    if u < p and m.steps > 0:
                        k = len(st.history) - 1 - m.steps
                        node, cell = st.history[k] if k >= 0 else (0, 0)
                        self.injected["latency"] += 1
                elif m.kind == "dropout":
                    if st.dropout == 0 and node and u < p:
                        st.dropout = m.steps
                        self.injected["dropout"] += 1
                    if st.dropout > 0:
                        st.dropout -= 1
                        node, cell = self._fall_back(tree, node, cell, m.level)
                elif m.kind == "misclassification":
                    if node and u < p:
                        wrong = self._confuse(tree, node, m.level, pick)
                        if wrong:
                            node = wrong
                            self.injected["misclassification"] += 1
                elif m.kind == "phantom":
                    if st.phantom == 0 and not node and dist is not None and u < p:
                        st.phantom = m.steps
                        at = [i + 1 for i, x in enumerate(tree.nodes) if tree.depth[x] == m.level]
                        st.phantom_node = at[min(len(at) - 1, int(pick * len(at)))]
                        self.injected["phantom"] += 1
                    if st.phantom > 0:
                        st.phantom -= 1
                        if not node and dist is not None:
                            node, cell = st.phantom_node, slot.cells[tpos]
            out[slot.knowledge], out[slot.cell] = node, (cell if node else 0)
        return tuple(out)

    @staticmethod
    def _fall_back(tree: Tree, node: int, cell: int, to: int) -> tuple[int, int]:
        if not node or to < 0:
            return 0, 0
        sym = tree.nodes[node - 1]
        if tree.depth[sym] <= to:
            return node, cell
        chain = list(reversed(tree.ancestors(sym)))  # root first
        return tree.index[chain[to]], cell

    @staticmethod
    def _confuse(tree: Tree, node: int, level: int, pick: float) -> int:
        """A wrong node as deep as `node`: a sibling of its ancestor at `level` (-1: of
        `node` itself) and, below it, a descendant chosen by `pick`; 0 if there is none."""
        sym = tree.nodes[node - 1]
        depth = tree.depth[sym]
        at = depth if level < 0 else level
        if at == 0 or at > depth:
            return 0
        chain = list(reversed(tree.ancestors(sym)))  # root first, sym last
        anc = chain[at]
        sibs = [c for c in tree.children[chain[at - 1]] if c != anc]
        if not sibs:
            return 0
        f = pick * len(sibs)
        cur = sibs[min(len(sibs) - 1, int(f))]
        f -= int(f)
        while tree.depth[cur] < depth and tree.children.get(cur):
            kids = tree.children[cur]
            f *= len(kids)
            cur = kids[min(len(kids) - 1, int(f))]
            f -= int(f)
        return tree.index[cur]


@dataclass
class FaultReport:
    """What faults and the monitor did in one trial (TrialResult.faults)."""

    finished: bool = True
    stopped: dict[str, Any] | None = None  # {step, broken}: where an `error` trial stopped
    injected: Counter[str] = field(default_factory=Counter)  # fault kind -> perceptions
    violations: Counter[str] = field(default_factory=Counter)  # assumption -> perceptions
    held: int = 0  # steps in which `hold` replaced the perception
    fallback_step: int | None = None  # where the fallback controller took over
    steps: int = 0  # the steps the trial took
    #: moves that break a guarantee on the fault-free perception with the event's object
    #: at the target (ran a stop sign, proceeded on red), and elsewhere (another maneuver)
    bad_actions: list[dict[str, Any]] = field(default_factory=list)
    deviations: list[dict[str, Any]] = field(default_factory=list)

    def as_json(self) -> dict[str, Any]:
        return {"finished": self.finished, "stopped": self.stopped,
                "injected": dict(sorted(self.injected.items())),
                "violations": dict(sorted(self.violations.items())), "held": self.held,
                "fallback_step": self.fallback_step,
                "bad_actions": self.bad_actions, "deviations": self.deviations}


class Monitor:
    """The environment assumptions of one controller, checked perception by perception."""

    def __init__(self, sim: Simulator) -> None:
        from incsym.symbolic.compiled import Compiled

        aut = sim.ctrl.game.aut
        sp = sim.ctrl.game.space
        self.sim = sim
        self.game = sim.ctrl.game
        env_p = [f"{v}'" for v in sim.env_vars]
        self._init = Compiled(sp, aut.init["env"], list(sim.env_vars))
        self._safety = Compiled(sp, aut.action["env"], [*sim.env_vars, *sim.sys_vars, *env_p])

    def broken(self, before: tuple[tuple[int, ...], tuple[int, ...]] | None,
               env: tuple[int, ...]) -> list[str]:
        """The assumptions `env` breaks after `before` (perception, answer); [] if admitted."""
        sim = self.sim
        if before is None:
            if self._init(list(env)):
                return []
            names = self.game.broken("env_init", dict(zip(sim.env_vars, env, strict=True)))
        else:
            if self._safety([*before[0], *before[1][:sim.n_sys], *env]):
                return []
            names = self.game.broken("env_safety", sim._state(*before),
                                     dict(zip(sim.env_vars, env, strict=True)))
        return names or ["(the conjunction of the assumptions)"]


def monitored_run(sim: Simulator, trial: int, world: World, keep_steps: bool,
                  policy: str) -> tuple[Any, FaultReport]:
    """Run one trial with the scenario's faults and the monitor's `policy`.

    Returns ((first, steps), report): `first` is the event's first perceived (cell,
    actions) or None, `steps` the (perception, answer) of every step when `keep_steps`.
    """
    sc = sim.sc
    report = FaultReport()
    slots = tree_slots(sim)
    inj = Injector(sc.fault_models, slots, sim.distances, world.fault_seed)
    monitor = Monitor(sim)
    dynamic = bool(world.dynamic)  # a world that changes: the perception depends on the step
    clean_envs, end = sim._perceptions(world)
    ev = sim.env_vars.index(sim._event_slot)
    evc = sim.env_vars.index(f"{sim._event_slot}_cell")
    n_sys = sim.n_sys
    limit = sim._limit
    line = next(s for s in slots if s.tree.name == sc.event).cells[-1]  # the target cell

    def positions(pos: int) -> dict[str, int]:
        return {t.name: pos - sc.placement.get(t.name, 0) for t in sim._trees}

    def held(fed: tuple[int, ...], new: tuple[int, ...], moved: bool,
             before: tuple[tuple[int, ...], tuple[int, ...]] | None) -> tuple[int, ...] | None:
        cand = list(new)
        for s in slots:
            if not monitor.broken(before, tuple(cand)):
                return tuple(cand)
            node, cell = fed[s.knowledge], fed[s.cell]
            if node:
                at = s.cells.index(cell) + (1 if moved else 0) if cell in s.cells else -1
                if 0 <= at < len(s.cells):
                    cand[s.knowledge], cand[s.cell] = node, s.cells[at]
                else:
                    cand[s.knowledge], cand[s.cell] = 0, 0
            else:
                cand[s.knowledge], cand[s.cell] = 0, 0
        return None if monitor.broken(before, tuple(cand)) else tuple(cand)

    def admit(before: tuple[tuple[int, ...], tuple[int, ...]] | None, fed: tuple[int, ...],
              new: tuple[int, ...], moved: bool, k: int) -> tuple[int, ...] | None:
        broken = monitor.broken(before, new)
        if not broken:
            return new
        report.violations.update(broken)
        if policy in ("hold", "fallback"):
            got = held(fed, new, moved, before)
            if got is not None:
                report.held += 1
                return got
        report.finished = False
        report.stopped = {"step": k, "broken": broken}
        return None

    pos = -1
    clean = sim._perception_at_step(world, pos, 0, None) if dynamic else clean_envs[0]
    first_env = admit(None, tuple(0 for _ in clean), inj.apply(clean, positions(pos)), False, 0)
    steps: list[tuple[tuple[int, ...], tuple[int, ...]]] = []
    first: tuple[int, tuple[int, ...]] | None = None
    if first_env is None:
        report.injected = inj.injected
        return (None, steps), report
    env = first_env
    mem = sim._first(env, trial, world)
    if keep_steps:
        steps.append((env, mem))
    if env[ev]:
        first = (env[evc], mem[:n_sys])
    for k in range(1, limit + 1):
        moved = sim._moving(mem[:n_sys])
        if moved:
            pos += 1
        if pos >= end:
            break
        # clean_envs[i] is path position i - 1 (it starts beyond the horizon)
        new_clean = (sim._perception_at_step(world, pos, k, clean) if dynamic
                     else clean_envs[pos + 1])
        got = admit((env, mem), env, inj.apply(new_clean, positions(pos)), moved, k)
        if got is None:
            break
        if policy == "fallback" and report.fallback_step is None and report.held:
            report.fallback_step = k  # the first violation: the fallback takes over
        if report.fallback_step is not None:
            fmem = _fallback_step(sim.fallback, env, mem, got, report.fallback_step == k)
            if fmem is None:
                report.finished = False
                report.stopped = {"step": k, "broken": ["(the fallback has no answer)"]}
                break
            nmem = fmem
        else:
            nmem = sim._next(env, mem, got, trial, k)
        if not sim._sys_safety([*clean, *mem[:n_sys], *new_clean, *nmem[:n_sys]]):
            names = sim.ctrl.game.broken("sys_safety", sim._state(clean, mem),
                                         sim._state(new_clean, nmem))
            row = {"step": k, "actions": sim.actions_of(nmem), "guarantees": names}
            # at the line the fault-free perception is the ground truth the spec guarantees
            at_line = new_clean[evc] == line and new_clean[ev] != 0
            (report.bad_actions if at_line else report.deviations).append(row)
        env, mem, clean = got, nmem, new_clean
        if keep_steps:
            steps.append((env, mem))
        if first is None and env[ev]:
            first = (env[evc], mem[:n_sys])
        report.steps = k
    else:
        report.finished = False
        report.stopped = {"step": limit, "broken": ["(the car did not pass the target)"]}
    report.injected = inj.injected
    return (first, steps), report


def _fallback_step(fb: Any, env: tuple[int, ...], mem: tuple[int, ...], nenv: tuple[int, ...],
                   first: bool) -> tuple[int, ...] | None:
    """The fallback controller's answer; at the takeover, with the first value of its goal
    counter from which its strategy answers (the takeover check proves one exists)."""
    stepper = fb.stepper
    n_sys = len(fb.gr1.sys_vars)
    counters = range(_goal_count(fb)) if first else (mem[n_sys],)
    for g in counters:
        out = stepper.step_vec(list(env), [*mem[:n_sys], g], list(nenv))
        if out is not None:
            return tuple(out)
    return None


def _goal_count(ctrl: Any) -> int:
    from incsym.synth.game import GOAL

    var = ctrl.game.aut.vars[GOAL]
    return int(var["dom"][1]) + 1


def tree_slots(sim: Simulator) -> list[TreeSlot]:
    """Where each tree's perception sits in the simulator's environment vector."""
    return [TreeSlot(t, ik, ic, cells)
            for t, (ik, ic, cells) in zip(sim._trees, sim._slot_pos, strict=True)]


def faulty_trial(sim: Simulator, trial: int, world: World, keep_steps: bool) -> TrialResult:
    """`Simulator.run` of a world with step-by-step faults: `monitored_run` under the
    simulator's policy, as a TrialResult (s None for a trial that did not finish)."""
    from typing import cast

    (first, steps), report = monitored_run(sim, trial, world, keep_steps, sim.on_violation)
    cell = s = None
    chosen = "-"
    if first is not None and report.finished:
        cell = sim.gr1.variables[f"{sim._event_slot}_cell"].show(first[0])
        chosen = "+".join(a for a, v in zip(sim.sys_vars, first[1], strict=True) if v) or "-"
        s = float(sim.sc.spec.layout.distance[cell])
    elif report.finished:
        report.finished = False
        report.stopped = {"step": report.steps,
                          "broken": ["(the car passed the target without perceiving the "
                                     "event)"]}
    rows = [sim._row(sim._state(e, m)) for e, m in steps]
    return TrialResult(trial, cast(Any, sim.gr1.variant), dict(world.truth), cell, s, chosen,
                       rows, faults=report.as_json())
