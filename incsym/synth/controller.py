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
Saved as a JSON header plus a node table of the strategy BDDs (`bddio`),
published together as one output set.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from incsym import __version__
from incsym.atomic import OutputSet, locked, resolve_member
from incsym.errors import AssumptionViolation, ControllerFault, ControllerFileError
from incsym.quiet import silenced
from incsym.synth import bddio
from incsym.synth.game import GOAL, Game, Solution, build_game
from incsym.translate.gr1 import GR1Spec

State = dict[str, Any]
FORMAT = "incsym-controller/3"
#: Formats of earlier incsyms, refused with a request to synthesize again (and why).
OLD_FORMATS = {"incsym-controller/1": "which does not hash its BDD",
               "incsym-controller/2": "whose header fields are not bound by a hash"}
SEAL = "header_sha256"


def seal(header: dict[str, Any]) -> dict[str, Any]:
    """`header` with its `SEAL`: the SHA-256 of every other field (the BDD's hash included),
    so no field can be edited without the file being refused as damaged."""
    return {**header, SEAL: _seal_of(header)}


def _seal_of(header: dict[str, Any]) -> str:
    body = {k: v for k, v in header.items() if k != SEAL}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":"),
                                     ensure_ascii=False).encode()).hexdigest()


def sealed(header: dict[str, Any]) -> bool:
    """Whether `header`'s fields are the ones its `SEAL` was computed over."""
    return isinstance(header.get(SEAL), str) and header[SEAL] == _seal_of(header)


@dataclass
class Controller:
    """Symbolic Mealy controller over the game's variables plus the goal counter."""

    game: Game
    impl: Any
    init: Any
    source: Path | None = None  # the file it was loaded from, for messages

    def who(self) -> str:
        """`the controller` or `the controller FILE` (when loaded from a file)."""
        return f"the controller {self.source}" if self.source else "the controller"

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
        bad = self.game.broken_conjuncts("env_init", env)
        if bad:
            raise AssumptionViolation(
                f"initial perception {self.show(env)} violates the environment "
                f"{_assumptions([str(t.origin) for t in bad])}", tuple(bad))

    def check_step(self, state: State, env_next: dict[str, int]) -> None:
        vals = {k: v for k, v in state.items() if k != GOAL}
        vals.update({f"{k}'": v for k, v in env_next.items()})
        sp = self.game.space
        if sp.let(vals, self.aut.action["env"]) == sp.true:
            return
        bad = self.game.broken_conjuncts("env_safety", state, env_next)
        if bad:
            raise AssumptionViolation(
                f"perception {self.show(env_next)} after {self.show(state)} violates the "
                f"environment {_assumptions([str(t.origin) for t in bad])}", tuple(bad))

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
            raise ControllerFault(
                f"{self.who()} has no answer to the admissible initial perception "
                f"{self.show(env)}: the controller is at fault, not the perception (a "
                "controller of a realizable spec answers every admissible initial perception)")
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
            raise ControllerFault(
                f"{self.who()} has no answer to {self.show(env_next)} from {self.show(state)}"
                " (a dead end of the strategy: the perception is admissible, so the"
                " controller is at fault)")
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
        """Write the controller as one output set: `path` (header) and its BDD file.

        The pair is published at once (`incsym.atomic.OutputSet`): a reader finds
        the previous pair or the new one, never a mix. The header records the
        SHA-256 of the BDD file, of the spec source and of the emitted GR(1)
        game (variables, formulas, settings).
        """
        gr1 = self.gr1
        bdd_name = path.name.removesuffix(".json") + ".bdd.json"
        with silenced():
            table = bddio.dump({"impl": self.impl, "init": self.init})
        bdd_text = json.dumps(table, separators=(",", ":")) + "\n"
        header = seal({
            "format": FORMAT,
            "incsym_version": __version__,
            **gr1.file_identity(),
            "variables": _variables(gr1),
            "goal_range": list(self.aut.vars[GOAL]["dom"]),
            "bdd_file": bdd_name,
            "bdd_sha256": hashlib.sha256(bdd_text.encode()).hexdigest(),
            "strategy_nodes": self.size(),
        })
        with OutputSet(path.parent, path.name.removesuffix(".json")) as out:
            out.write_text(bdd_name, bdd_text)
            out.write_text(path.name, json.dumps(header, indent=2) + "\n")
            out.publish()

    @classmethod
    def load(cls, path: Path, gr1: GR1Spec) -> Controller:
        """Reload a saved controller for `gr1` without re-solving the game.

        Refuses (`ControllerFileError`, naming the file) a header of another
        format, a header whose fields do not match its seal (`seal`: any field
        edited), a header of another spec or variant (its digest, variant,
        settings, variables or goal range differ from this spec's), a BDD file
        whose SHA-256 differs from the header's, and a BDD over variables this
        spec's game does not have.
        """
        from incsym.synth.game import goal_count

        header_raw, bdd_raw, bdd_path = _read_pair(path)
        header = _header(path, header_raw)
        ident = gr1.file_identity()
        if header.get("gr1_sha256") != gr1.digest() or \
                header.get("variant") != ident["variant"] or \
                header.get("settings") != ident["settings"] or \
                header.get("variables") != _variables(gr1):
            raise ControllerFileError(
                f"{path}: was synthesized for a different spec or variant "
                f"({header.get('spec')}, {header.get('variant')}); run `incsym synth` again")
        goals = [0, goal_count(gr1) - 1]
        if header.get("goal_range") != goals:
            raise ControllerFileError(f"{path}: damaged controller header (goal_range is not "
                                      f"this spec's {goals[0]}..{goals[1]}); run `incsym "
                                      "synth` again")
        lo, hi = goals
        if hashlib.sha256(bdd_raw).hexdigest() != header.get("bdd_sha256"):
            raise ControllerFileError(
                f"{bdd_path}: does not match its header {path} (the SHA-256 differs: the "
                "two files come from different runs or one was edited); run `incsym synth` "
                "again")
        try:
            table = json.loads(bdd_raw)
        except ValueError as exc:
            raise ControllerFileError(f"{bdd_path}: damaged strategy BDD (not JSON: {exc}); "
                                      "run `incsym synth` again") from None
        game = build_game(gr1)
        game.aut.declare_variables(**{GOAL: (lo, hi)})  # the range the game declared
        game.aut.varlist["impl"] = [*gr1.sys_vars, GOAL]
        with silenced():
            game.aut.prime_varlists()
        try:
            with silenced():
                roots = bddio.load(table, game.aut.bdd)
        except bddio.BddFileError as exc:
            raise ControllerFileError(f"{bdd_path}: not a strategy BDD of this spec: {exc}; "
                                      "run `incsym synth` again") from None
        if set(roots) != {"impl", "init"}:
            raise ControllerFileError(f"{bdd_path}: not a strategy BDD (roots "
                                      f"{', '.join(sorted(roots)) or 'none'}, expected impl "
                                      "and init); run `incsym synth` again")
        return cls(game, roots["impl"], roots["init"], path)


HEADER_MAX_BYTES = 64 * 1024 * 1024
BDD_MAX_BYTES = 2 * 1024 * 1024 * 1024


def read_bounded(path: Path, cap: int, what: str) -> bytes:
    """The bytes of the saved file `path` (a regular file of at most `cap` bytes), or a
    `ControllerFileError` naming it (`incsym.inputs.read_file`)."""
    from incsym.inputs import InputProblem, read_file

    try:
        return read_file(path, cap)
    except InputProblem as exc:
        if exc.code in ("missing", "dangling"):
            gone = f"no such {what}" if exc.code == "missing" else exc.detail
            raise ControllerFileError(f"{path}: {gone}; run `incsym synth` again") from None
        if exc.code == "folder":
            raise ControllerFileError(f"{path}: is a folder, not a {what}") from None
        if exc.code == "large":
            raise ControllerFileError(f"{path}: larger than {cap} bytes; not an incsym "
                                      f"{what}") from None
        if exc.code == "unreadable":
            raise ControllerFileError(f"{path}: {exc.detail.replace('file', f'the {what}', 1)}"
                                      ) from None
        raise ControllerFileError(f"{path}: {exc.detail}; give the {what} incsym saved"
                                  ) from None


def _read_pair(path: Path) -> tuple[bytes, bytes, Path]:
    """The header bytes, the BDD bytes and the BDD path, read from one published set."""
    with locked(path.parent, exclusive=False):
        real = resolve_member(path)
        header_raw = read_bounded(real, HEADER_MAX_BYTES, "controller")
        header = _header(path, header_raw)
        name = header.get("bdd_file")
        if not isinstance(name, str) or not name or Path(name).name != name or \
                name.startswith("."):
            raise ControllerFileError(f"{path}: damaged controller header (bdd_file must name "
                                      "a file beside the header); run `incsym synth` again")
        bdd_raw = read_bounded(real.parent / name, BDD_MAX_BYTES, "strategy BDD")
    return header_raw, bdd_raw, path.parent / name


def _header(path: Path, raw: bytes) -> dict[str, Any]:
    try:
        header = json.loads(raw)
    except ValueError as exc:
        raise ControllerFileError(f"{path}: not an incsym controller (not JSON: {exc})"
                                  ) from None
    if not isinstance(header, dict):
        raise ControllerFileError(f"{path}: not an incsym controller (expected a JSON object)")
    fmt = header.get("format")
    if isinstance(fmt, str) and fmt in OLD_FORMATS:
        raise ControllerFileError(f"{path}: made by an older incsym (format {fmt}, "
                                  f"{OLD_FORMATS[fmt]}); run `incsym synth` again")
    if fmt != FORMAT:
        raise ControllerFileError(f"{path}: not an incsym controller (format {fmt!r}, "
                                  f"expected {FORMAT!r})")
    if not sealed(header):
        raise ControllerFileError(f"{path}: damaged controller header (its fields do not "
                                  f"match its {SEAL}: edited or damaged); run `incsym synth` "
                                  "again")
    return header


def _variables(gr1: GR1Spec) -> dict[str, Any]:
    """The header's record of `gr1`'s variables."""
    return {k: {"owner": v.owner, "type": v.kind, "lo": v.lo, "hi": v.hi,
                "values": list(v.values)} for k, v in gr1.variables.items()}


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


Stage = Callable[[str, Callable[[], Any]], Any]


def timed(timings: dict[str, float]) -> Stage:
    """A `Stage` that runs its step and records its wall time in `timings` under its name."""
    def stage(name: str, step: Callable[[], Any]) -> Any:
        t0 = time.perf_counter()
        try:
            return step()
        finally:
            timings[name] = time.perf_counter() - t0

    return stage


def synthesize(gr1: GR1Spec, engine: str = "native", stage: Stage | None = None) -> SynthResult:
    """Build, solve and (if realizable) extract the symbolic controller.

    `stage` runs each step (``build``, ``solve``, ``strategy``), e.g. to time
    it; by default the wall times go to the result's `timings`.
    """
    from incsym.synth.engines import engine as get_engine

    eng = get_engine(engine)
    timings: dict[str, float] = {}
    run = stage or timed(timings)
    game = run("build", lambda: build_game(gr1))
    sol = run("solve", lambda: eng.solve(game))
    ctrl = None
    if sol.realizable:
        impl, init = run("strategy", lambda: eng.strategy(game, sol))
        ctrl = Controller(game, impl, init)
    return SynthResult(gr1, game, sol, ctrl, timings)


def controller_path(out_dir: Path, gr1: GR1Spec) -> Path:
    """Where `incsym synth` saves the controller of `gr1` in `out_dir`."""
    return out_dir / f"{gr1.name}.{gr1.variant}.controller.json"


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
        self._kinds = list(zip(mem, self.is_bool, strict=True))

    def _reaction(self, base: dict[str, int], picked: list[int]) -> State:
        out: State = base.copy()
        for (k, b), v in zip(self._kinds, picked, strict=True):  # faster than update(map)
            out[k] = (v == 1) if b else v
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
