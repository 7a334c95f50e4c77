"""Proof that exported code is the controller: the code against `Controller.step`.

`check_code` runs the generated code and `Controller.initial`/`step` on the
same (state, perception) pairs and stops at the first difference:

- the *closed-loop pairs*: every reachable state of the controller in closed
  loop with the environment (from the answers to the perceptions `env_init`
  allows, along every perception `env_safety` allows), with every such
  perception, plus the initial perceptions. All of them when there are at
  most `limit` (10^6 by default), else `limit` pairs drawn by seeded random
  walks of the closed loop. The answers (actions and goal counter) must be
  equal;
- the *monitor pairs*: reachable states with perceptions drawn from every
  value the perception's bits can hold (most of them break an assumption):
  all of them when there are at most `monitor` (10^4 by default), else that
  many drawn with the same seed. Status and broken assumptions must be equal.

The C code is compiled with ``cc`` (``$CC``) and driven through its
``-D<P>_MAIN`` driver, which reads pairs on stdin (one process for all
pairs); the Python module is imported from its file and called in process.
"""

from __future__ import annotations

import importlib.util
import json
import os
import random
import re
import shutil
import subprocess
import tempfile
import time
import types
from collections import deque
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from incsym.errors import AssumptionViolation, ControllerFault, IncsymError
from incsym.export.tables import FORMAT, controller_sha256
from incsym.synth.controller import Controller, State
from incsym.synth.game import GOAL

Vec = tuple[int, ...]
Pair = tuple[Vec | None, Vec]  # (state: perception then memory, or None first; perception)
Outcome = tuple[int, Vec]  # (status, answer (memory values) or broken assumption indices)
OK, VIOLATION, NO_ANSWER, BAD_VALUE = 0, 1, 2, 3
LIMIT = 1_000_000
MONITOR = 10_000
WALK = 64  # steps of one random walk when the closed loop is sampled


class CodeFileError(IncsymError):
    """Code that is not incsym's export of this controller (exit 2)."""


class CompileError(IncsymError):
    """The C compiler is missing or refuses the code (exit 2: of a file given to
    `verify --code`; `export` reports its own code refused as a bug, exit 3)."""

    def __init__(self, message: str, refused: bool = False) -> None:
        super().__init__(message)
        self.refused = refused


class CodeMismatch(IncsymError):
    """`incsym export` generated code that is not the controller: a bug (exit 3)."""

    exit_code = 3


class CodeDiffers(IncsymError):
    """`incsym verify --code`: the code is not the controller (exit 1, a negative verdict)."""

    exit_code = 1


@dataclass
class Difference:
    """The first pair on which the code and the controller differ."""

    pair: Pair
    expected: Outcome
    got: Outcome
    message: str


@dataclass
class CodeReport:
    """What `check_code` compared."""

    file: Path
    target: str
    pairs: int  # closed-loop pairs compared
    distinct_pairs: int
    exhaustive: bool  # every closed-loop pair (else a seeded sample)
    reachable_states: int
    monitor_pairs: int
    monitor_exhaustive: bool
    seconds: float
    difference: Difference | None = None
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.difference is None


# --- identity -------------------------------------------------------------------
_IDENTITY = re.compile(r"incsym-identity: (\{.*\})")


def read_identity(path: Path) -> dict[str, Any]:
    """The identity line of exported code (`CodeFileError` when there is none)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(64 * 1024).decode("utf-8", "replace")
    except FileNotFoundError:
        raise CodeFileError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise CodeFileError(f"{path}: is a folder, not exported code") from None
    except OSError as exc:
        raise CodeFileError(f"{path}: cannot read it: {exc.strerror or exc}") from None
    m = _IDENTITY.search(head)
    try:
        ident = json.loads(m.group(1)) if m else None
    except ValueError:
        ident = None
    if not isinstance(ident, dict) or ident.get("format") != FORMAT:
        raise CodeFileError(f"{path}: not code exported by `incsym export` (no "
                            f"incsym-identity line of format {FORMAT})")
    return ident


def check_identity(path: Path, ident: dict[str, Any], ctrl: Controller, spec_file: str) -> None:
    """Refuse code exported from another spec, variant or controller."""
    gr1 = ctrl.gr1
    if ident.get("gr1_sha256") != gr1.digest():
        raise CodeFileError(f"{path}: was exported from another spec or variant "
                            f"({ident.get('spec')}, {ident.get('variant')}), not from "
                            f"{spec_file} ({gr1.variant})")
    if ident.get("controller_sha256") != controller_sha256(ctrl):
        raise CodeFileError(f"{path}: was exported from another controller of {spec_file} "
                            f"(controller SHA-256 {str(ident.get('controller_sha256'))[:12]}..., "
                            f"this one {controller_sha256(ctrl)[:12]}...)")


# --- the reference --------------------------------------------------------------
class Reference:
    """`Controller.initial`/`step` on raw pairs, and the closed loop's pairs."""

    def __init__(self, ctrl: Controller) -> None:
        self.ctrl = ctrl
        self.env = list(ctrl.env_vars)
        self.mem = [*ctrl.sys_vars, GOAL]
        sp = ctrl.game.space
        self.widths = [len(sp.bits_of(v)) for v in self.env]
        game = ctrl.game
        order = [t for t, _ in game.of_part("env_init")] + \
            [t for t, _ in game.of_part("env_safety")]
        self.index = {id(t): i for i, t in enumerate(order)}
        self.kinds = {v: sp.var(v).kind for v in [*self.env, *self.mem]}
        self._succ: dict[Vec, list[Vec]] = {}

    def state(self, vec: Vec) -> State:
        names = [*self.env, *self.mem]
        return {n: (x == 1) if self.kinds[n] == "bool" else x
                for n, x in zip(names, vec, strict=True)}

    def vec(self, state: State) -> Vec:
        return tuple(int(state[n]) for n in [*self.env, *self.mem])

    def outcome(self, pair: Pair) -> tuple[Outcome, Vec | None]:
        """The controller's outcome on `pair`, and the next state (None unless OK)."""
        state, perc = pair
        env = dict(zip(self.env, perc, strict=True))
        try:
            new = self.ctrl.initial(env) if state is None else \
                self.ctrl.step(self.state(state), env)
        except AssumptionViolation as exc:
            return (VIOLATION, tuple(sorted(self.index[id(t)] for t in exc.broken))), None
        except ControllerFault:
            return (NO_ANSWER, ()), None
        nxt = self.vec(new)
        return (OK, nxt[len(self.env):]), nxt

    def initial_perceptions(self) -> list[Vec]:
        sp = self.ctrl.game.space
        aut = self.ctrl.aut
        others = [v for v in sp.vars if v not in self.env]
        return self._assignments(sp.exist(others, aut.init["env"]), self.env)

    def successors(self, state: Vec) -> list[Vec]:
        """The perceptions `env_safety` allows after `state` (memoized by perception
        and actions, which is all it reads)."""
        key = state[:-1]
        out = self._succ.get(key)
        if out is None:
            sp = self.ctrl.game.space
            now = {k: v for k, v in self.state(state).items() if k != GOAL}
            succ = sp.let(now, self.ctrl.aut.action["env"])
            out = self._succ[key] = self._assignments(succ, [f"{v}'" for v in self.env])
        return out

    def _assignments(self, u: Any, names: list[str]) -> list[Vec]:
        """Every assignment of `names` in `u` (other bits quantified), in a fixed order."""
        sp = self.ctrl.game.space
        bits = [sp.bits_of(n) for n in names]
        care = {b for bs in bits for b in bs}
        others = sp.support(u) - care
        if others:
            u = sp.bdd.exist(others, u)
        out = [tuple(sum(1 << i for i, b in enumerate(bs) if a[b]) for bs in bits)
               for a in sp.bdd.pick_iter(u, care_vars=care)]
        return sorted(out)


def closed_loop(ref: Reference, limit: int, seed: int
                ) -> tuple[list[Pair], list[Outcome], bool, list[Vec]]:
    """The closed-loop pairs with their outcomes, whether that is all of them, and
    the reachable states (all, or those the sample met)."""
    pairs: list[Pair] = []
    outs: list[Outcome] = []
    firsts = ref.initial_perceptions()
    seen: dict[Vec, None] = {}
    queue: deque[Vec] = deque()

    def visit(pair: Pair) -> None:
        out, nxt = ref.outcome(pair)
        pairs.append(pair)
        outs.append(out)
        if nxt is not None and nxt not in seen:
            seen[nxt] = None
            queue.append(nxt)

    for e in firsts:
        visit((None, e))
    while queue and len(pairs) <= limit:
        s = queue.popleft()
        for e in ref.successors(s):
            visit((s, e))
            if len(pairs) > limit:
                break
    if len(pairs) <= limit:
        return pairs, outs, True, list(seen)
    # too many: seeded random walks through the closed loop
    rng = random.Random(seed)
    pairs, outs, seen = [], [], {}
    while len(pairs) < limit and firsts:
        pair: Pair = (None, rng.choice(firsts))
        for _ in range(WALK):
            out, nxt = ref.outcome(pair)
            pairs.append(pair)
            outs.append(out)
            if nxt is None or len(pairs) >= limit:
                break
            seen.setdefault(nxt, None)
            options = ref.successors(nxt)
            if not options:
                break
            pair = (nxt, rng.choice(options))
    return pairs, outs, False, list(seen)


def monitor_pairs(ref: Reference, states: list[Vec], budget: int, seed: int
                  ) -> tuple[list[Pair], bool]:
    """Pairs of a reachable state (or the first step) with any perception the bits
    can hold: all when at most `budget`, else `budget` drawn with `seed`."""
    starts: list[Vec | None] = [None, *states]
    domain = 1
    for w in ref.widths:
        domain <<= w
    if len(starts) * domain <= budget:
        return [(s, e) for s in starts for e in _all_values(ref.widths)], True
    rng = random.Random(seed + 1)
    return [(rng.choice(starts), tuple(rng.randrange(1 << w) for w in ref.widths))
            for _ in range(budget)], False


def _all_values(widths: list[int]) -> Iterator[Vec]:
    if not widths:
        yield ()
        return
    for head in range(1 << widths[0]):
        for rest in _all_values(widths[1:]):
            yield (head, *rest)


# --- the code under test --------------------------------------------------------
class PythonCode:
    """An exported Python module, imported from its file (never into sys.modules)."""

    def __init__(self, path: Path) -> None:
        spec = importlib.util.spec_from_file_location(f"incsym_code_{os.getpid()}", path)
        if spec is None or spec.loader is None:
            raise CodeFileError(f"{path}: cannot be imported as a Python module")
        mod = importlib.util.module_from_spec(spec)
        try:
            spec.loader.exec_module(mod)
        except Exception as exc:  # the user's file: any failure is its fault
            raise CodeFileError(f"{path}: does not import: {type(exc).__name__}: {exc}"
                                ) from None
        self.mod: types.ModuleType = mod

    def run(self, pairs: Sequence[Pair]) -> list[Outcome]:
        m = self.mod
        out: list[Outcome] = []
        for state, perc in pairs:
            s = m.new_state()
            if state is not None:
                s.started = True
                s.values = list(state)
            status = m.step(s, list(perc))
            if status == OK:
                out.append((OK, tuple(s.values[len(perc):])))
            else:
                out.append((status, tuple(s.broken)))
        return out


class CCode:
    """Exported C code, compiled with its driver (``-D<P>_MAIN``) in a private folder."""

    def __init__(self, path: Path, n_state: int, sanitize: bool = False) -> None:
        self.n_state = n_state  # values of a state: the perception, then the memory
        source = path if path.suffix == ".c" else path.with_suffix(".c")
        if not source.is_file():
            raise CodeFileError(f"{source}: no such file (the C source beside {path.name})")
        text = source.read_text(errors="replace")
        m = re.search(r"#ifdef ([A-Za-z_][A-Za-z0-9_]*_MAIN)\b", text)
        if m is None:
            raise CodeFileError(f"{source}: has no driver (#ifdef ..._MAIN); not code "
                                "exported by `incsym export`")
        self.tmp = Path(tempfile.mkdtemp(prefix="incsym-code-"))
        self.exe = self.tmp / "driver"
        flags = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]
        if sanitize:
            flags += ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g"]
        cmd = [*compiler(), *flags, f"-D{m.group(1)}", f"-I{source.parent}", str(source),
               "-o", str(self.exe)]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        except OSError as exc:
            self.close()
            raise CompileError(f"cannot run the C compiler {cmd[0]!r}: "
                               f"{exc.strerror or exc}") from None
        if done.returncode:
            self.close()
            lines = done.stderr.strip().splitlines() or ["(no message)"]
            first = next((x for x in lines if "error" in x), lines[0])
            raise CompileError(f"{source}: the C compiler refused it: {first}", refused=True)
        self.sanitize = sanitize

    def run(self, pairs: Sequence[Pair]) -> list[Outcome]:
        zeros = (0,) * self.n_state
        lines = [" ".join(map(str, (0, *zeros, *perc) if state is None else (1, *state, *perc)))
                 for state, perc in pairs]
        env = dict(os.environ)
        if self.sanitize:
            env["ASAN_OPTIONS"] = "detect_leaks=1"
            env["UBSAN_OPTIONS"] = "halt_on_error=1:print_stacktrace=1"
        done = subprocess.run([str(self.exe)], input="\n".join(lines) + "\n",
                              capture_output=True, text=True, env=env, check=False)
        if done.returncode:
            raise CompileError(f"the compiled driver failed (exit {done.returncode}): "
                               f"{done.stderr.strip()[:2000]}")
        out: list[Outcome] = []
        for line in done.stdout.splitlines():
            nums = tuple(int(x) for x in line.split())
            out.append((nums[0], nums[1:]))
        if len(out) != len(pairs):
            raise CompileError(f"the compiled driver answered {len(out)} of {len(pairs)} "
                               "pairs")
        return out

    def close(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)


def compiler() -> list[str]:
    """The C compiler command: ``$CC`` (split on blanks) or ``cc``."""
    return (os.environ.get("CC") or "cc").split()


# --- the check ------------------------------------------------------------------
def target_of(path: Path) -> str:
    """`c` or `python`, from the file name (`CodeFileError` for anything else)."""
    if path.suffix in (".c", ".h"):
        return "c"
    if path.suffix == ".py":
        return "python"
    raise CodeFileError(f"{path}: not exported code (expected a .c, .h or .py file)")


def check_code(ctrl: Controller, path: Path, spec_file: str, *, limit: int = LIMIT,
               monitor: int = MONITOR, seed: int = 0, sanitize: bool = False) -> CodeReport:
    """Compare the code in `path` with `ctrl` (see the module docstring)."""
    t0 = time.perf_counter()
    target = target_of(path)
    ident = read_identity(path)
    check_identity(path, ident, ctrl, spec_file)
    timings: dict[str, float] = {}
    ref = Reference(ctrl)
    pairs, expected, exhaustive, states = closed_loop(ref, limit, seed)
    mpairs, mexhaustive = monitor_pairs(ref, states, monitor, seed)
    mexpected = [ref.outcome(p)[0] for p in mpairs]
    timings["reference"] = time.perf_counter() - t0
    t1 = time.perf_counter()
    code: PythonCode | CCode = PythonCode(path) if target == "python" else \
        CCode(path, len(ref.env) + len(ref.mem), sanitize)
    try:
        timings["load"] = time.perf_counter() - t1
        t1 = time.perf_counter()
        got = code.run(pairs + mpairs)
        timings["run"] = time.perf_counter() - t1
    finally:
        if isinstance(code, CCode):
            code.close()
    diff = None
    for pair, want, have in zip(pairs + mpairs, expected + mexpected, got, strict=True):
        if want != have:
            diff = Difference(pair, want, have, describe(ctrl, path, pair, want, have))
            break
    return CodeReport(path, target, len(pairs), len(set(pairs)), exhaustive, len(states),
                      len(mpairs), mexhaustive, time.perf_counter() - t0, diff, timings)


def describe(ctrl: Controller, path: Path, pair: Pair, want: Outcome, have: Outcome) -> str:
    """The difference in the spec's terms."""
    ref = Reference(ctrl)
    state, perc = pair
    gr1 = ctrl.gr1
    env = dict(zip(ref.env, perc, strict=True))
    if state is None:
        where = f"at the first step, on perception {gr1.show(env)}"
    else:
        s = ref.state(state)
        where = (f"from state {gr1.show(s)} (goal {s[GOAL]}), on perception "
                 f"{gr1.show(env)}")
    return (f"{path}: differs from the controller {where}: the controller "
            f"{_outcome(ctrl, ref, want)}, the code {_outcome(ctrl, ref, have)}")


def _outcome(ctrl: Controller, ref: Reference, out: Outcome) -> str:
    status, rest = out
    if status == OK:
        s = dict(zip(ref.mem, rest, strict=False))
        acts = [a for a in ctrl.sys_vars if s.get(a)]
        return f"answers do={'+'.join(acts) or '-'} (goal {s.get(GOAL, 0)})"
    if status == VIOLATION:
        names = _assumption_names(ctrl)
        return "reports broken assumptions " + "; ".join(
            names[i] if 0 <= i < len(names) else f"#{i}" for i in rest)
    if status == NO_ANSWER:
        return "has no answer"
    if status == BAD_VALUE:
        return "refuses a value as out of range"
    return f"returns the unknown status {status}"


def _assumption_names(ctrl: Controller) -> list[str]:
    game = ctrl.game
    return [str(t.origin) for part in ("env_init", "env_safety") for t, _ in game.of_part(part)]
