"""The symbolic controller: omega's strategy BDD, stepped one reaction at a time.

A controller is never enumerated to run it. `Controller.initial` answers the
first perception, `Controller.step` each next one; both first check the
perception against the environment assumptions and name the violated one.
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
from incsym.synth.omega_engine import GOAL, Game, Solution, build_game, make_transducer, solve
from incsym.translate.gr1 import GR1Spec

State = dict[str, Any]
FORMAT = "incsym-controller/1"


@dataclass
class Controller:
    """Symbolic Mealy controller over the game's variables plus the goal counter."""

    game: Game
    impl: Any
    init: Any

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
        if self.aut.let(dict(env), self.aut.init["env"]) == self.aut.true:
            return
        bad = self.game.broken("env_init", env)
        if bad:
            raise AssumptionViolation(
                f"initial perception {self.show(env)} violates the environment "
                f"{_assumptions(bad)}")

    def check_step(self, state: State, env_next: dict[str, int]) -> None:
        vals = {k: v for k, v in state.items() if k != GOAL}
        vals.update({f"{k}'": v for k, v in env_next.items()})
        if self.aut.let(vals, self.aut.action["env"]) == self.aut.true:
            return
        bad = self.game.broken("env_safety", state, env_next)
        if bad:
            raise AssumptionViolation(
                f"perception {self.show(env_next)} after {self.show(state)} violates the "
                f"environment {_assumptions(bad)}")

    # --- stepping ------------------------------------------------------
    def initial(self, env: dict[str, int]) -> State:
        """The controller's first reaction to the initial perception `env`."""
        self.check_initial(env)
        aut = self.aut
        u = aut.let(dict(env), self.init)
        if u == aut.false:
            raise AssumptionViolation(
                f"initial perception {self.show(env)} is outside the winning region"
            )
        pick = self._pick(u, [*self.sys_vars, GOAL])
        state: State = dict(env)
        state.update(pick)
        return state

    def step(self, state: State, env_next: dict[str, int]) -> State:
        """The reaction to perception `env_next` from `state` (omega strategy)."""
        self.check_step(state, env_next)
        aut = self.aut
        vals = dict(state)
        vals.update({f"{k}'": v for k, v in env_next.items()})
        u = aut.let(vals, self.impl)
        if u == aut.false:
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
        with silenced():
            d = self.aut.pick(u, care_vars=care)
        assert d is not None
        return {k: (bool(v) if self.aut.vars[k]["type"] == "bool" else int(v))
                for k, v in d.items()}

    def allowed_actions(self, state: State, env_next: dict[str, int]) -> list[dict[str, Any]]:
        """Every sys assignment the strategy relation allows (for tables and tests)."""
        aut = self.aut
        vals = dict(state)
        vals.update({f"{k}'": v for k, v in env_next.items()})
        u = aut.let(vals, self.impl)
        u = aut.exist([f"{GOAL}'"], u)
        with silenced():
            picks = list(aut.pick_iter(u, care_vars=[f"{v}'" for v in self.sys_vars]))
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


def synthesize(gr1: GR1Spec) -> SynthResult:
    """Build, solve and (if realizable) extract the symbolic controller."""
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    game = build_game(gr1)
    timings["build"] = time.perf_counter() - t0
    sol = solve(game)
    timings["solve"] = sol.solve_seconds
    ctrl = None
    if sol.realizable:
        timings["strategy"] = make_transducer(game, sol)
        ctrl = Controller(game, game.aut.action["impl"], game.aut.init["impl"])
    return SynthResult(gr1, game, sol, ctrl, timings)
