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

import bisect
from collections.abc import Callable
from dataclasses import replace
from typing import Any, TypeVar, cast

from incsym.errors import AssumptionViolation, ControllerFileError, ScenarioError, SimulationError
from incsym.model.spec import Perception, Tree
from incsym.scenario.loader import ABSENT, Scenario

# the worlds live in `incsym.sim.worlds`; modules name them from here too
from incsym.sim.worlds import TrialResult as TrialResult
from incsym.sim.worlds import World as World
from incsym.sim.worlds import approach_path as approach_path
from incsym.sim.worlds import draw_world as draw_world
from incsym.sim.worlds import draw_worlds as draw_worlds
from incsym.sim.worlds import spec_approach as spec_approach
from incsym.sim.worlds import step_limit as step_limit
from incsym.synth.controller import Controller, State, show_slot
from incsym.synth.game import GOAL
from incsym.translate.formula import to_bdd
from incsym.translate.gr1 import Variant, stationary_formula


class Simulator:
    """Steps one controller through worlds of one scenario.

    Speed: the controller is stepped through its compiled relation
    (`incsym.synth.controller.Stepper`), and exact memos keep the work per
    distinct case:

    - a world's perceptions depend on it only through each tree's true leaf,
      its missed-detection flag and which resolution thresholds its uniform
      `u` lies below, so they are computed once per such *profile*;
    - the controller is deterministic (its reaction is a function of the
      state and the perception) and the run is a function of the perceptions,
      so a trial with a profile met before repeats that trial's run exactly;
    - within runs, (state, perception) -> reaction, and the guarantee check of
      that transition, are kept per distinct transition.

    The first time a transition occurs it is stepped and checked; a memo only
    ever returns what stepping would. `memo=False` steps and checks every
    move of every trial.
    """

    def __init__(self, sc: Scenario, ctrl: Controller, memo: bool = True,
                 on_violation: str = "error", fallback: Controller | None = None) -> None:
        from incsym.symbolic.compiled import Compiled

        self.sc = sc
        self.on_violation = on_violation  # the monitor's policy (incsym.sim.faults)
        self.fallback = fallback  # the checked fallback controller (policy fallback)
        self.ctrl = ctrl
        self.gr1 = ctrl.gr1
        self.path = approach_path(self.gr1)
        game = ctrl.game
        sp = game.space
        aut = game.aut
        self.env_vars = list(self.gr1.env_vars)
        self.sys_vars = list(self.gr1.sys_vars)
        self.mem_vars = [*self.sys_vars, GOAL]
        self.n_sys = len(self.sys_vars)
        self._actions = set(self.gr1.actions)
        self._sys_bool = [self.gr1.variables[v].kind == "bool" for v in self.sys_vars]
        self._mem_bool = [*self._sys_bool, False]
        env_p = [f"{v}'" for v in self.env_vars]
        sys_p = [f"{v}'" for v in self.sys_vars]
        self._stationary = to_bdd(stationary_formula(sc.spec), sp)
        # the guarantees themselves (the spec's sys_init and sys_safety), never the
        # controller's strategy: an independent check of every move
        self._sys_init = Compiled(sp, aut.init["sys"], [*self.env_vars, *self.sys_vars])
        self._sys_safety = Compiled(sp, aut.action["sys"],
                                    [*self.env_vars, *self.sys_vars, *env_p, *sys_p])
        self._moving_cache: dict[tuple[int, ...], bool] = {}
        self._memo: dict[tuple[tuple[int, ...], ...], tuple[int, ...]] | None = \
            {} if memo else None
        self._init_memo: dict[tuple[int, ...], tuple[int, ...]] | None = {} if memo else None
        lay = sc.spec.layout
        self._dist = [float(lay.distance[c]) for c in self.path]
        self._trees = list(sc.spec.trees)
        self._slot_pos: list[tuple[int, int, list[int]]] = []
        for tree in self._trees:
            slot = tree.slots()[0]
            cells = self.gr1.variables[f"{slot}_cell"].values
            self._slot_pos.append((self.env_vars.index(slot),
                                   self.env_vars.index(f"{slot}_cell"),
                                   [cells.index(c) for c in self.path]))
        self._thresholds = {
            tree.name: [[sc.p_resolved(tree.name, j, d) for d in self._dist]
                        for j in range(tree.height + 1)] for tree in self._trees}
        self._forced_cache: dict[tuple[str, str], float] = {}
        # the distinct thresholds of each tree: u's place among them fixes its resolution
        self._cuts = {t.name: sorted({p for ps in self._thresholds[t.name] for p in ps})
                      for t in self._trees}
        # independent trees: each level's own thresholds, for u_j
        self._level_cuts = {t.name: [sorted(set(ps)) for ps in self._thresholds[t.name]]
                            for t in self._trees}
        self._runs: dict[tuple[Any, ...], tuple[str, float, str, list[dict[str, Any]], int]] \
            | None = {} if memo else None
        self._event_slot = next(t for t in sc.spec.trees if t.name == sc.event).slots()[0]
        # a world that changes: each slot's dwell counter and the extra steps a wait may take
        self._dwell_pos = [self.env_vars.index(d) if (d := t.dwell_var(t.slots()[0])) else None
                           for t in self._trees]
        self._limit = step_limit(sc)

    def _knowledge(self, world: World, tree_name: str, distance: float,
                   leaf: str | None = None) -> str | None:
        """What the system perceives of the tree's object at `distance` (None: nothing),
        when its true leaf is `leaf` (default: the world's first one)."""
        tree = next(t for t in self._trees if t.name == tree_name)
        leaf = world.truth[tree_name] if leaf is None else leaf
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

    def _knowledge_along(self, world: World, tree: Tree) -> list[int]:
        """The tree's knowledge (pre-order index, 0 = nothing) at each path position."""
        out = []
        for d in self._dist:
            node = self._knowledge(world, tree.name, d)
            out.append(0 if node is None else tree.index[node])
        return out

    def _forced(self, tree: Tree, leaf: str) -> float:
        """The farthest distance at which the spec forces this object to be perceived."""
        key = (tree.name, leaf)
        if key not in self._forced_cache:
            need = 0 if self.gr1.variant == "incremental" else tree.depth[leaf]
            gua = self.sc.spec.guaranteed(tree)
            forced = [d for d in self._dist if Perception.depth_at(gua, d) >= need]
            self._forced_cache[key] = max(forced, default=0.0)
        return self._forced_cache[key]

    def _perceptions(self, world: World) -> tuple[list[tuple[int, ...]], int]:
        """The perception at every position -1 .. end, and the number of positions."""
        behind = max(self.sc.placement.values(), default=0)
        n = len(self.path)
        along = [self._knowledge_along(world, t) for t in self._trees]
        envs = []
        for pos in range(-1, n + behind):
            env = [0] * len(self.env_vars)
            for tree, kn, (ik, ic, cells) in zip(self._trees, along, self._slot_pos,
                                                 strict=True):
                tpos = pos - self.sc.placement.get(tree.name, 0)
                if 0 <= tpos < n and kn[tpos]:
                    env[ik] = kn[tpos]
                    env[ic] = cells[tpos]
            envs.append(tuple(env))
        return envs, n + behind

    def _moving(self, sys_vals: tuple[int, ...]) -> bool:
        if sys_vals not in self._moving_cache:
            sp = self.ctrl.game.space
            r = sp.let({a: (bool(v) if b else v) for a, v, b in
                        zip(self.sys_vars, sys_vals, self._sys_bool, strict=True)},
                       self._stationary)
            self._moving_cache[sys_vals] = r == sp.false
        return self._moving_cache[sys_vals]

    def _state(self, env: tuple[int, ...], mem: tuple[int, ...]) -> State:
        st: State = dict(zip(self.env_vars, env, strict=True))
        for k, v, b in zip(self.mem_vars, mem, self._mem_bool, strict=True):
            st[k] = bool(v) if b else v
        return st

    def _first(self, env: tuple[int, ...], trial: int, world: World) -> tuple[int, ...]:
        memo = self._init_memo
        if memo is not None and env in memo:
            return memo[env]
        stepper = self.ctrl.stepper
        out = stepper.initial_vec(list(env))
        if out is None:
            try:
                st = self.ctrl.initial(dict(zip(self.env_vars, env, strict=True)))
            except AssumptionViolation as exc:
                raise self._scenario_error(trial, 0, exc) from None
            out = [int(st[k]) for k in self.mem_vars]
        mem = tuple(out)
        self._check_sys(None, env, mem, trial, 0)
        if memo is not None:
            memo[env] = mem
        return mem

    def _next(self, env: tuple[int, ...], mem: tuple[int, ...], nenv: tuple[int, ...],
              trial: int, k: int) -> tuple[int, ...]:
        memo = self._memo
        key = (env, mem, nenv)
        if memo is not None:
            hit = memo.get(key)
            if hit is not None:
                return hit
        out = self.ctrl.stepper.step_vec(list(env), list(mem), list(nenv))
        if out is None:
            try:
                st = self.ctrl.step(self._state(env, mem),
                                    dict(zip(self.env_vars, nenv, strict=True)))
            except AssumptionViolation as exc:
                raise self._scenario_error(trial, k, exc) from None
            out = [int(st[v]) for v in self.mem_vars]
        nmem = tuple(out)
        self._check_sys((env, mem), nenv, nmem, trial, k)
        if memo is not None:
            memo[key] = nmem
        return nmem

    def profile(self, world: World) -> tuple[Any, ...]:
        """What the run on `world` depends on: per tree, the leaf, the missed
        detection and the number of resolution thresholds below u (for a tree with
        independent levels, per level the number of its thresholds at most u_j)."""
        out: list[Any] = []
        for t in self._trees:
            own = world.levels.get(t.name)
            if own is not None:  # independent: level j fires iff u_j < P_j(d)
                out += [world.truth[t.name], bool(world.missed.get(t.name)),
                        tuple(bisect.bisect_right(cuts, uj)
                              for cuts, uj in zip(self._level_cuts[t.name], own, strict=True))]
                continue
            u = world.u[t.name]
            out += [world.truth[t.name], bool(world.missed.get(t.name)),
                    bisect.bisect_left(self._cuts[t.name], u)]
        return tuple(out)

    def _perception_at_step(self, world: World, pos: int, t: int,
                            before: tuple[int, ...] | None) -> tuple[int, ...]:
        """`perception` with the objects placed along the path: the first one at path
        position `pos` (-1: beyond the horizon), the others `placement` cells behind."""
        placement = self.sc.placement
        return self.perception(world, {tr.name: pos - placement.get(tr.name, 0)
                                       for tr in self._trees}, t, before)

    def perception(self, world: World, positions: dict[str, int], t: int = 0,
                   before: tuple[int, ...] | None = None) -> tuple[int, ...]:
        """What the car perceives at step `t` when each tree's object is at path position
        `positions[tree]`, after perceiving `before` (None at the first step).

        Position 0 is the farthest horizon cell, ``len(path) - 1`` the target; a
        position outside (or a tree left out) is an object not in view. The
        world's true state at `t` (`World.leaf`; the first one for a world that
        does not change) is resolved as far as the object's distance allows; a
        dwell counter is computed from the knowledge
        (`incsym.translate.dynamic.next_dwell`). `incsym.drive` places the
        objects itself.
        """
        n = len(self.path)
        env = [0] * len(self.env_vars)
        for tree, (ik, ic, cells), dw in zip(self._trees, self._slot_pos, self._dwell_pos,
                                             strict=True):
            tpos = positions.get(tree.name, -1)
            if 0 <= tpos < n:
                node = self._knowledge(world, tree.name, self._dist[tpos],
                                       world.leaf(tree.name, t))
                if node is not None:
                    env[ik] = tree.index[node]
                    env[ic] = cells[tpos]
            if dw is not None:
                from incsym.translate.dynamic import next_dwell

                assert tree.dynamic is not None
                env[dw] = next_dwell(tree.dynamic, tree.index, before[ik] if before else 0,
                                     before[dw] if before else 0, env[ik])
        return tuple(env)

    def run(self, trial: int, world: World, keep_steps: bool = False) -> TrialResult:
        """Run one trial until every object has passed the target."""
        if world.fault_seed >= 0:  # step-by-step faults and the run-time monitor
            from incsym.sim.faults import faulty_trial

            return faulty_trial(self, trial, world, keep_steps)
        runs = self._runs
        key: tuple[Any, ...] | None = (self.profile(world), keep_steps)
        if world.dynamic:  # the run is a function of the trajectories too
            keys = tuple(world.dynamic[t].key() for t in sorted(world.dynamic))
            key = None if None in keys else (*cast(tuple[Any, ...], key), keys)
        if runs is not None and key is not None and key in runs:
            cell, s, chosen, rows, waited = runs[key]
            return TrialResult(trial, cast(Variant, self.gr1.variant), dict(world.truth), cell,
                               s, chosen, [dict(r) for r in rows], waited)
        result = (self._run_dynamic(trial, world, keep_steps) if world.dynamic else
                  self._run(trial, world, keep_steps))
        if runs is not None and key is not None:
            assert result.first_cell is not None and result.s is not None
            runs[key] = (result.first_cell, result.s, result.chosen,
                         [dict(r) for r in result.steps], result.waited)
        return result

    def _run(self, trial: int, world: World, keep_steps: bool) -> TrialResult:
        envs, end = self._perceptions(world)
        first, steps, waited, passed = self._approach(trial, world, keep_steps, envs[0], end,
                                                      lambda pos, _k, _env: envs[pos + 1])
        if not passed:
            raise SimulationError(f"{self.sc.file}: trial {trial}: the {self.gr1.variant} car did "
                                  f"not pass the target within {self._limit} steps (it stands "
                                  "still)")
        return self._result(trial, world, first, steps, waited)

    def _approach(self, trial: int, world: World, keep_steps: bool, env: tuple[int, ...],
                  end: int, perceive: Callable[[int, int, tuple[int, ...]], tuple[int, ...]]
                  ) -> tuple[tuple[int, tuple[int, ...]] | None,
                             list[tuple[tuple[int, ...], tuple[int, ...]]], int, bool]:
        """Step the car from `env` (the objects just beyond the horizon) until they are
        all past position `end` or the step limit comes: the first perception of the
        event with the answer to it, the steps when kept, the steps waited at the line,
        and whether the objects passed. `perceive(pos, k, env)` is the perception at step k with the
        objects at `pos`, after `env`."""
        ev = self.env_vars.index(self._event_slot)
        evc = self.env_vars.index(f"{self._event_slot}_cell")
        n_sys = self.n_sys
        at_line = len(self.path) - 1 + self.sc.placement.get(self.sc.event, 0)
        pos = -1
        mem = self._first(env, trial, world)
        steps = [(env, mem)] if keep_steps else []
        first: tuple[int, tuple[int, ...]] | None = None
        waited = 0
        for k in range(1, self._limit + 1):
            if self._moving(mem[:n_sys]):
                pos += 1
            elif pos == at_line:
                waited += 1
            if pos >= end:
                return first, steps, waited, True
            nenv = perceive(pos, k, env)
            mem = self._next(env, mem, nenv, trial, k)
            env = nenv
            if keep_steps:
                steps.append((env, mem))
            if first is None and env[ev]:
                first = (env[evc], mem[:n_sys])
        return first, steps, waited, False

    def _result(self, trial: int, world: World, first: tuple[int, tuple[int, ...]] | None,
                steps: list[tuple[tuple[int, ...], tuple[int, ...]]],
                waited: int) -> TrialResult:
        if first is None:
            raise SimulationError(f"{self.sc.file}: trial {trial}: the {self.gr1.variant} car "
                                  "never perceived the event; the spec must guarantee the "
                                  "exact symbol at the target")
        cell = self.gr1.variables[f"{self._event_slot}_cell"].show(first[0])
        chosen = "+".join(a for a, v in zip(self.sys_vars, first[1], strict=True)
                          if v and a in self._actions) or "-"
        s = float(self.sc.spec.layout.distance[cell])
        rows = [self._row(self._state(e, m)) for e, m in steps]
        return TrialResult(trial, cast(Variant, self.gr1.variant), dict(world.truth), cell, s,
                           chosen, rows, waited)

    def _run_dynamic(self, trial: int, world: World, keep_steps: bool) -> TrialResult:
        """`_run` for a world that changes: the perception depends on the step too."""
        end = len(self.path) + max(self.sc.placement.values(), default=0)
        first, steps, waited, passed = self._approach(
            trial, world, keep_steps, self._perception_at_step(world, -1, 0, None), end,
            lambda pos, k, env: self._perception_at_step(world, pos, k, env))
        if not passed:
            still = [t.name for t in self._trees if t.dynamic is not None and
                     t.name not in self.sc.dynamics]
            hint = (f"; the scenario gives no dynamics for {', '.join(still)}, so its state "
                    "never changes" if still else "")
            raise SimulationError(f"{self.sc.file}: trial {trial}: the {self.gr1.variant} car did "
                                  f"not pass the target within {self._limit} steps (it waited "
                                  f"{waited} steps at the line){hint}")
        return self._result(trial, world, first, steps, waited)

    def _row(self, state: State) -> dict[str, Any]:
        return {"perception": {sl: show_slot(self.gr1, sl, state) for sl in self.gr1.slots},
                "actions": [a for a in self.gr1.actions if state.get(a)]}

    def _scenario_error(self, trial: int, step: int, exc: Exception) -> ScenarioError:
        from incsym.errors import Location

        return ScenarioError(Location(self.sc.file, self.sc.resolution_line, "resolution"),
                             f"trial {trial}, step {step} ({self.gr1.variant}): the sampled "
                             f"perception is not admitted by the spec: {exc}")

    def _check_sys(self, before: tuple[tuple[int, ...], tuple[int, ...]] | None,
                   env: tuple[int, ...], mem: tuple[int, ...], trial: int, step: int) -> None:
        """Independent check of the controller's move against the guarantees.

        It evaluates the spec's own sys_init / sys_safety BDDs (compiled), not
        the controller's strategy relation.
        """
        n_sys = self.n_sys
        if before is None:
            ok = self._sys_init([*env, *mem[:n_sys]])
        else:
            ok = self._sys_safety([*before[0], *before[1][:n_sys], *env, *mem[:n_sys]])
        if ok:
            return
        game = self.ctrl.game
        nxt = self._state(env, mem)
        if before is None:
            bad = game.broken("sys_init", nxt)
        else:
            bad = game.broken("sys_safety", self._state(*before), nxt)
        for origin in bad or ["(the conjunction of the guarantees)"]:
            if self.ctrl.source is not None:  # read from a file: the file is at fault
                raise ControllerFileError(
                    f"{self.ctrl.who()} violated the guarantee {origin} (trial {trial}, step "
                    f"{step}): the saved controller was forged or damaged; synthesize it "
                    "again (for a controller from incsym's cache: run with --no-cache, or "
                    "delete the entry)")
            raise SimulationError(f"internal error: trial {trial}, step {step}: the controller "
                                  f"violated the guarantee {origin}")

    # --- a closed loop that moves the objects itself (incsym.drive) -----------------
    def perceive_at(self, world: World, positions: dict[str, int],
                    leaves: dict[str, str] | None = None, t: int = 0,
                    before: tuple[int, ...] | None = None) -> tuple[int, ...]:
        """The perception when each tree's object is at path position `positions[tree]`
        (a closed loop that moves the objects itself: `incsym.drive`), at step `t`
        after perceiving `before` (`perception`).

        `leaves` overrides the world's true leaf of a tree (what an outside
        simulator shows now, e.g. a light's current colour), in place of the
        scenario's `dynamics` for that tree.
        """
        if leaves:
            world = replace(world, truth={**world.truth, **leaves},
                            dynamic={k: v for k, v in world.dynamic.items() if k not in leaves})
        return self.perception(world, positions, t, before)

    def react(self, before: tuple[tuple[int, ...], tuple[int, ...]] | None,
              env: tuple[int, ...], trial: int, step: int, world: World) -> tuple[int, ...]:
        """The controller's answer (actions, then the goal counter) to the perception `env`.

        `before` is the previous (perception, answer), or None for the initial
        answer. The answer is checked against the guarantees; a perception the
        assumptions forbid raises a `ScenarioError`.
        """
        if before is None:
            return self._first(env, trial, world)
        return self._next(before[0], before[1], env, trial, step)

    def moving(self, mem: tuple[int, ...]) -> bool:
        """Whether the actions of the answer `mem` move the car (`actions.stationary` false)."""
        return self._moving(mem[:self.n_sys])

    def actions_of(self, mem: tuple[int, ...]) -> list[str]:
        """The names of the actions true in the answer `mem`."""
        return [a for a, v in zip(self.sys_vars, mem[:self.n_sys], strict=True) if v]

    def event_knowledge(self, env: tuple[int, ...]) -> str | None:
        """The event tree's perceived node in `env` (None: nothing perceived)."""
        v = env[self.env_vars.index(self._event_slot)]
        return None if not v else self.gr1.variables[self._event_slot].show(v)

    @property
    def distances(self) -> list[float]:
        """The layout distance of each path position (farthest first; the target is 0)."""
        return list(self._dist)


# --- many trials, on several processes -------------------------------------------
MIN_CHUNK = 500  # trials per task: fewer are not worth a process
PARALLEL_SECONDS = 0.5  # split only work estimated to take longer than this in one process


def available_cores() -> int:
    """Cores this process may run on."""
    import os

    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


K = TypeVar("K")
_WORK: tuple[dict[Any, Simulator], list[World], bool] | None = None


def _chunk(bounds: tuple[int, int]) -> tuple[int, dict[Any, list[TrialResult]] | None]:
    """Run trials lo..hi-1 of the forked parent's work; None if one fails."""
    assert _WORK is not None
    sims, worlds, keep = _WORK
    lo, hi = bounds
    try:
        return lo, {v: [sim.run(i, worlds[i], keep) for i in range(lo, hi)]
                    for v, sim in sims.items()}
    except Exception:  # the parent runs this chunk again itself, to raise the same error
        return lo, None


def run_trials(sims: dict[K, Simulator], worlds: list[World], keep_steps: bool = False,
               jobs: int = 1, progress: Callable[[int], None] | None = None,
               parallel_seconds: float = PARALLEL_SECONDS) -> dict[K, list[TrialResult]]:
    """Every system's trial on every world, in trial order, on up to `jobs` processes.

    The worlds are drawn beforehand (in trial order, from one seed), each
    trial's run depends on its world alone, and the results are put back in
    trial order: the outcome is the same for every `jobs`. The first
    `MIN_CHUNK` trials run here (which also fills the simulators' memos); the
    rest is split into chunks for forked workers only if, at that pace, it
    would take longer than `parallel_seconds`; otherwise, with `jobs=1`, or
    on a platform without ``fork``, everything runs in this process. A chunk
    in which a trial fails is run again here, so the error is the one a
    single process raises. The workers (`incsym.processes.imap`) are killed
    and reaped whatever ends the call, Ctrl-C and SIGTERM included.
    """
    import contextlib
    import multiprocessing as mp
    import time

    from incsym import processes

    global _WORK
    n = len(worlds)
    out: dict[K, list[TrialResult]] = {v: [] for v in sims}

    def sequential(lo: int, hi: int) -> None:
        for i in range(lo, hi):
            for v, sim in sims.items():
                out[v].append(sim.run(i, worlds[i], keep_steps))
            if progress is not None:
                progress(1)

    first = min(n, MIN_CHUNK)
    t0 = time.perf_counter()
    sequential(0, first)
    pace = (time.perf_counter() - t0) / max(1, first)
    rest = n - first
    jobs = max(1, min(jobs, rest // MIN_CHUNK))
    if jobs == 1 or pace * rest < parallel_seconds or "fork" not in mp.get_all_start_methods():
        sequential(first, n)
        return out
    size = max(MIN_CHUNK, -(-rest // (jobs * 4)))
    bounds = [(lo, min(n, lo + size)) for lo in range(first, n, size)]
    _WORK = (dict(sims), worlds, keep_steps)
    try:
        with contextlib.closing(processes.imap(_chunk, bounds, jobs)) as parts:
            for lo, part in parts:
                hi = min(n, lo + size)
                if part is None:
                    sequential(lo, hi)  # raises the chunk's first error
                    continue
                for v in sims:
                    out[v].extend(part[v])
                if progress is not None:
                    progress(hi - lo)
    finally:
        _WORK = None
    return out
