"""The symbolic controller: the strategy BDD, stepped one reaction at a time.

A controller is never enumerated to run it. `Controller.initial` answers the
first perception, `Controller.step` each next one; both first check the
perception against the environment assumptions and name the violated one.
The reaction is the least choice the strategy relation allows (actions and
goal counter in declaration order, False before True, each integer as its
bits least significant first): omega's `pick`.

Stepping goes through `Stepper`, which holds the relations compiled into flat
lists (`incsym.symbolic.Compiled`): the strategy conjoined with the
environment assumption, so one walk both checks the perception and picks the
reaction; only when it finds none does the step take the slow path that names
the broken assumption (or reports a dead end of the strategy).
Saved as a JSON header plus dd's JSON dump of the strategy BDDs.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from incsym import __version__
from incsym.atomic import atomic_path, atomic_write_text
from incsym.errors import AssumptionViolation, ControllerFileError, IncsymError
from incsym.quiet import silenced
from incsym.synth.game import GOAL, Game, Solution, build_game
from incsym.translate.gr1 import GR1Spec

State = dict[str, Any]
FORMAT = "incsym-controller/1"


@dataclass
class Controller:
    """Symbolic Mealy controller over the game's variables plus the goal counter."""

    game: Game
    impl: Any
    init: Any

    def __post_init__(self) -> None:
        self._stepper: Stepper | None = None

    @property
    def stepper(self) -> Stepper:
        """The compiled relations (built on first use)."""
        if self._stepper is None:
            self._stepper = Stepper(self)
        return self._stepper

    @property
    def gr1(self) -> GR1Spec:
        return self.game.gr1

    @property
    def aut(self) -> Any:
        return self.game.aut

    @property
    def env_vars(self) -> list[str]:
        return self.gr1.env_vars

    @property
    def sys_vars(self) -> list[str]:
        return self.gr1.sys_vars

    def size(self) -> int:
        """Number of BDD nodes of the strategy relation."""
        return int(self.impl.dag_size)

    # --- checks --------------------------------------------------------
    def check_initial(self, env: dict[str, int]) -> None:
        sp = self.game.space
        if sp.let(dict(env), self.aut.init["env"]) == sp.true:
            return
        bad = self.game.broken("env_init", env)
        if bad:
            raise AssumptionViolation(
                f"initial perception {self.show(env)} violates the environment "
                f"{_assumptions(bad)}")

    def check_step(self, state: State, env_next: dict[str, int]) -> None:
        vals = {k: v for k, v in state.items() if k != GOAL}
        vals.update({f"{k}'": v for k, v in env_next.items()})
        sp = self.game.space
        if sp.let(vals, self.aut.action["env"]) == sp.true:
            return
        bad = self.game.broken("env_safety", state, env_next)
        if bad:
            raise AssumptionViolation(
                f"perception {self.show(env_next)} after {self.show(state)} violates the "
                f"environment {_assumptions(bad)}")

    # --- stepping ------------------------------------------------------
    def initial(self, env: dict[str, int]) -> State:
        """The controller's first reaction to the initial perception `env`."""
        out = self.stepper.initial(env)
        return out if out is not None else self.initial_slow(env)

    def step(self, state: State, env_next: dict[str, int]) -> State:
        """The reaction to perception `env_next` from `state`."""
        out = self.stepper.step(state, env_next)
        return out if out is not None else self.step_slow(state, env_next)

    def initial_slow(self, env: dict[str, int]) -> State:
        """`initial` through BDD operations (names the broken assumption)."""
        self.check_initial(env)
        sp = self.game.space
        u = sp.let(dict(env), self.init)
        if u == sp.false:
            raise AssumptionViolation(
                f"initial perception {self.show(env)} is outside the winning region"
            )
        pick = self._pick(u, [*self.sys_vars, GOAL])
        state: State = dict(env)
        state.update(pick)
        return state

    def step_slow(self, state: State, env_next: dict[str, int]) -> State:
        """`step` through BDD operations (names the broken assumption)."""
        self.check_step(state, env_next)
        sp = self.game.space
        vals = dict(state)
        vals.update({f"{k}'": v for k, v in env_next.items()})
        u = sp.let(vals, self.impl)
        if u == sp.false:
            raise IncsymError(
                f"the controller has no answer to {self.show(env_next)} from {self.show(state)}"
                " (a dead end of the strategy: the perception is admissible, but the"
                " controller was not built to answer it)"
            )
        primed = [f"{v}'" for v in [*self.sys_vars, GOAL]]
        pick = self._pick(u, primed)
        out: State = dict(env_next)
        out.update({k[:-1]: v for k, v in pick.items()})
        return out

    def _pick(self, u: Any, care: list[str]) -> dict[str, Any]:
        d = self.game.space.pick(u, care)
        assert d is not None
        return d

    def allowed_actions(self, state: State, env_next: dict[str, int]) -> list[dict[str, Any]]:
        """Every sys assignment the strategy relation allows (for tables and tests)."""
        sp = self.game.space
        vals = dict(state)
        vals.update({f"{k}'": v for k, v in env_next.items()})
        u = sp.exist([f"{GOAL}'"], sp.let(vals, self.impl))
        picks = sp.pick_iter(u, [f"{v}'" for v in self.sys_vars])
        return [{k[:-1]: v for k, v in p.items()} for p in picks]

    # --- display -------------------------------------------------------
    def show(self, values: dict[str, Any]) -> str:
        return self.gr1.show(values)

    # --- persistence ---------------------------------------------------
    def save(self, path: Path) -> None:
        """Write the controller atomically: `<path>` (JSON header) and its BDD dump."""
        gr1 = self.gr1
        path.parent.mkdir(parents=True, exist_ok=True)
        bdd_path = path.with_suffix(".bdd.json")
        header = {
            "format": FORMAT,
            "incsym_version": __version__,
            "spec": gr1.name,
            "spec_file": gr1.file,
            "spec_sha256": gr1.source_sha256,
            "gr1_sha256": gr1.digest(),
            "variant": gr1.variant,
            "settings": {
                "moore": gr1.settings.moore,
                "plus_one": gr1.settings.plus_one,
                "qinit": gr1.settings.qinit,
            },
            "variables": {
                k: {"owner": v.owner, "type": v.kind, "lo": v.lo, "hi": v.hi,
                    "values": list(v.values)}
                for k, v in gr1.variables.items()
            },
            "goal_range": list(self.aut.vars[GOAL]["dom"]),
            "bdd_file": bdd_path.name,
            "strategy_nodes": self.size(),
        }
        with atomic_path(bdd_path, suffix=".json") as tmp_bdd, silenced():
            self.aut.bdd.dump(str(tmp_bdd), roots={"impl": self.impl, "init": self.init})
        atomic_write_text(path, json.dumps(header, indent=2) + "\n")

    @classmethod
    def load(cls, path: Path, gr1: GR1Spec) -> Controller:
        """Reload a saved controller for `gr1` without re-solving the game."""
        try:
            header = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise ControllerFileError(f"{path}: cannot read controller: {exc}") from None
        if not isinstance(header, dict):
            raise ControllerFileError(f"{path}: not an incsym controller (expected a JSON "
                                      "object)")
        if header.get("format") != FORMAT:
            raise ControllerFileError(f"{path}: not an incsym controller (format "
                                      f"{header.get('format')!r}, expected {FORMAT!r})")
        if header.get("gr1_sha256") != gr1.digest():
            raise ControllerFileError(
                f"{path}: was synthesized for a different spec or variant "
                f"({header.get('spec')}, {header.get('variant')}); run `incsym synth` again")
        try:
            lo, hi = (int(x) for x in header["goal_range"])
            bdd_file = path.parent / str(header["bdd_file"])
        except (KeyError, TypeError, ValueError):
            raise ControllerFileError(f"{path}: damaged controller header (goal_range, "
                                      "bdd_file); run `incsym synth` again") from None
        try:
            json.loads(bdd_file.read_text())
        except (OSError, ValueError) as exc:
            raise ControllerFileError(f"{bdd_file}: cannot read the strategy BDD: {exc}; run "
                                      "`incsym synth` again") from None
        game = build_game(gr1)
        game.aut.declare_variables(**{GOAL: (lo, hi)})
        game.aut.varlist["impl"] = [*gr1.sys_vars, GOAL]
        try:
            with silenced():
                game.aut.prime_varlists()
                roots = game.aut.bdd.load(str(bdd_file))
            return cls(game, roots["impl"], roots["init"])
        except Exception as exc:  # dd raises assorted errors on foreign dumps
            raise ControllerFileError(f"{bdd_file}: not a strategy BDD of this spec ({exc}); "
                                      "run `incsym synth` again") from None


def _assumptions(bad: list[str]) -> str:
    """`assumption X` or `assumptions X; Y` (at most three named)."""
    if len(bad) == 1:
        return f"assumption {bad[0]}"
    more = f"; and {len(bad) - 3} more" if len(bad) > 3 else ""
    return f"assumptions {'; '.join(bad[:3])}{more}"


def step_row(gr1: GR1Spec, label: str, values: dict[str, Any]) -> list[str]:
    """One step-table row: the label, each slot's `node@cell`, the actions (or -).

    A spec without slots (an imported gr1c or slugs file) shows its env and
    sys assignments instead.
    """
    return [label, *gr1.row(values)]


def step_header(gr1: GR1Spec) -> list[str]:
    return ["step", *gr1.columns()]


def show_slot(gr1: GR1Spec, slot: str, values: dict[str, Any]) -> str:
    """`node@cell` or `none` for one object slot."""
    return gr1.show_slot(slot, values)


@dataclass
class SynthResult:
    """Everything `incsym synth` reports."""

    gr1: GR1Spec
    game: Game
    solution: Solution
    controller: Controller | None
    timings: dict[str, float]


def synthesize(gr1: GR1Spec, engine: str = "native") -> SynthResult:
    """Build, solve and (if realizable) extract the symbolic controller."""
    from incsym.synth.engines import engine as get_engine

    eng = get_engine(engine)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    game = build_game(gr1)
    timings["build"] = time.perf_counter() - t0
    sol = eng.solve(game)
    timings["solve"] = sol.solve_seconds
    ctrl = None
    if sol.realizable:
        t0 = time.perf_counter()
        impl, init = eng.strategy(game, sol)
        timings["strategy"] = time.perf_counter() - t0
        ctrl = Controller(game, impl, init)
    return SynthResult(gr1, game, sol, ctrl, timings)


class Stepper:
    """A controller's relations compiled for stepping on concrete values.

    `initial` and `step` return None when the compiled walk finds no
    reaction; the caller then takes the slow path, which raises the right
    error. Integers are passed as ints, actions as bools.
    """

    def __init__(self, ctrl: Controller) -> None:
        from incsym.symbolic.compiled import Compiled

        game = ctrl.game
        sp = game.space
        aut = game.aut
        env = list(ctrl.env_vars)
        mem = [*ctrl.sys_vars, GOAL]
        self.env = env
        self.mem = mem
        self.is_bool = [sp.var(v).kind == "bool" for v in mem]
        env_bits = set(sp.bits(env))
        # the environment assumption joins the walk when the known values decide it
        env_init = aut.init["env"]
        self.init_checked = sp.support(env_init) <= env_bits
        init = ctrl.init & env_init if self.init_checked else ctrl.init
        env_act = aut.action["env"]
        known = env_bits | set(sp.bits(mem)) | set(sp.bits([f"{v}'" for v in env]))
        self.step_checked = sp.support(env_act) <= known
        rel = ctrl.impl & env_act if self.step_checked else ctrl.impl
        try:
            self.init_rel: Compiled | None = Compiled(sp, init, [*env, *mem], free=mem)
            self.step_rel: Compiled | None = Compiled(
                sp, rel, [*env, *mem, *(f"{v}'" for v in env), *(f"{v}'" for v in mem)],
                free=[f"{v}'" for v in mem])
        except ValueError:  # a manager reordered since declaration: the BDD path only
            self.init_rel = self.step_rel = None
        self.ctrl = ctrl
        self.n_env = len(env)
        self.n_mem = len(mem)
        self._env_of = _getter(env)
        self._mem_of = _getter(mem)
        self._zeros = [0] * len(mem)
        self._bools = [k for k, b in zip(mem, self.is_bool, strict=True) if b]
        self._ints = [k for k, b in zip(mem, self.is_bool, strict=True) if not b]
        self._all_bool_first = self.is_bool == sorted(self.is_bool, reverse=True)

    def _reaction(self, base: dict[str, int], picked: list[int]) -> State:
        out: State = dict(base)
        if self._all_bool_first:  # the usual layout: Boolean actions, then _goal
            nb = len(self._bools)
            out.update(zip(self._bools, map(bool, picked[:nb]), strict=True))
            out.update(zip(self._ints, picked[nb:], strict=True))
        else:
            for k, b, v in zip(self.mem, self.is_bool, picked, strict=True):
                out[k] = bool(v) if b else v
        return out

    def initial_vec(self, env: list[int]) -> list[int] | None:
        """The reaction (system values, then the goal counter) to the initial
        perception `env` (values in `env_vars` order), or None (take the slow path)."""
        if not self.init_checked or self.init_rel is None:
            return None
        vals = [*env, *([0] * self.n_mem)]
        return vals[self.n_env:] if self.init_rel.pick(vals) else None

    def step_vec(self, env: list[int], mem: list[int], env_next: list[int]) -> list[int] | None:
        """The reaction to `env_next` from (`env`, `mem`), or None (take the slow path)."""
        if not self.step_checked or self.step_rel is None:
            return None
        vals = [*env, *mem, *env_next, *([0] * self.n_mem)]
        if not self.step_rel.pick(vals):
            return None
        return vals[2 * self.n_env + self.n_mem:]

    def initial(self, env: dict[str, int]) -> State | None:
        if self.init_rel is None:
            return None
        if not self.init_checked:
            self.ctrl.check_initial(env)
        try:
            vals = [*self._env_of(env), *self._zeros]
        except KeyError:
            return None
        if not self.init_rel.pick(vals):
            return None
        return self._reaction(env, vals[self.n_env:])

    def step(self, state: State, env_next: dict[str, int]) -> State | None:
        if self.step_rel is None:
            return None
        if not self.step_checked:
            self.ctrl.check_step(state, env_next)
        try:
            vals = [*self._env_of(state), *self._mem_of(state), *self._env_of(env_next),
                    *self._zeros]
        except KeyError:
            return None
        if not self.step_rel.pick(vals):
            return None
        return self._reaction(env_next, vals[2 * self.n_env + self.n_mem:])


def _getter(names: list[str]) -> Any:
    """A function returning the values of `names` of a dict, as a tuple."""
    from operator import itemgetter

    if not names:
        return lambda d: ()
    if len(names) == 1:
        name = names[0]
        return lambda d: (d[name],)
    return itemgetter(*names)
