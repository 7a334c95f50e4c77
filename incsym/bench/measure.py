"""Timing primitives of the benchmark: in-process stages, new processes, step times.

Every time is taken twice, wall (``time.perf_counter``) and CPU
(``time.process_time`` in process; the child's user + system time from
``os.wait4`` for a new process, which includes the worker processes it
waited for). Repeats are summarised by their median.
"""

from __future__ import annotations

import os
import random
import statistics
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import islice
from pathlib import Path
from typing import Any

STAGES = ("load", "translate", "build", "solve", "strategy", "vacuity", "verify", "save")
SYNTHESIS = ("translate", "build", "solve", "strategy")


@dataclass
class Timed:
    """Median wall and CPU seconds over repeats (and every wall time)."""

    wall: float
    cpu: float
    walls: list[float] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {"wall_s": round(self.wall, 6), "cpu_s": round(self.cpu, 6),
                "walls_s": [round(w, 6) for w in self.walls]}


def median_of(samples: Sequence[tuple[float, float]]) -> Timed:
    walls = [w for w, _ in samples]
    return Timed(statistics.median(walls), statistics.median(c for _, c in samples), walls)


@dataclass
class Stages:
    """One in-process run of the whole `incsym synth` pipeline, stage by stage."""

    wall: dict[str, float]
    cpu: dict[str, float]
    facts: dict[str, Any]


def run_stages(path: Path, out_dir: Path) -> Stages:
    """Load, translate, build, solve, strategy, vacuity, verify and save `path`.

    Refuses (BenchError) a spec that is unrealizable, vacuous or fails
    verification: the bench times only what `incsym synth` accepts.
    """
    from incsym.assess import assess

    out = assess(path, out_dir=out_dir, verify=True, certify=False)
    spec, gr1 = out.gr1.spec, out.gr1
    assert spec is not None
    verdict = out.verdict
    if verdict == "unrealizable":
        raise BenchError(f"{path}: unrealizable; the bench times only specs incsym synth accepts")
    if verdict == "vacuous":
        assert out.blocking is not None
        raise BenchError(f"{path}: realizable only vacuously ({out.blocking.message})")
    if verdict == "unverified":
        raise BenchError(f"{path}: the controller fails verification")
    box = dict(bits=gr1.bits(), formulas=len(gr1.formulas), strategy_nodes=out.strategy_nodes,
               reachable_states=out.verify_report.reachable_states,
               tree_nodes=sum(len(t.nodes) for t in spec.trees),
               findings=[f.kind for f in out.findings])
    return Stages(out.timings, out.cpu, box)


class BenchError(Exception):
    """A case the bench refuses to time."""


# --- new processes ---------------------------------------------------------------
@dataclass
class Proc:
    wall: float
    cpu: float
    max_rss_kb: int
    returncode: int
    stdout: str


def incsym_command() -> list[str]:
    """How users start incsym: the console script beside this interpreter."""
    script = Path(sys.executable).parent / "incsym"
    return [str(script)] if script.exists() else [sys.executable, "-m", "incsym.cli"]


def run_process(args: Sequence[str], cwd: Path | None = None,
                env: dict[str, str] | None = None) -> Proc:
    """Run `args` in a new process; wall time, its CPU time and peak RSS (wait4)."""
    t0 = time.perf_counter()
    p = subprocess.Popen(list(args), cwd=cwd, env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True)
    assert p.stdout is not None
    out = p.stdout.read()
    p.stdout.close()
    # reaped here, not by Popen: wait4 returns the child's own resource usage
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    return Proc(wall, usage.ru_utime + usage.ru_stime, int(usage.ru_maxrss),
                p.returncode, out)


def cli(args: Sequence[str], repeats: int, cwd: Path | None = None,
        env: dict[str, str] | None = None, ok: Sequence[int] = (0,)) -> tuple[Timed, int]:
    """Median wall/CPU of `incsym args` in new processes, and the largest peak RSS."""
    samples = []
    rss = 0
    for _ in range(repeats):
        p = run_process([*incsym_command(), *args], cwd, env)
        if p.returncode not in ok:
            raise BenchError(f"incsym {' '.join(args)}: exit {p.returncode}")
        samples.append((p.wall, p.cpu))
        rss = max(rss, p.max_rss_kb)
    return median_of(samples), rss


# --- controller steps ------------------------------------------------------------
def distinct_inputs(ctrl: Any, count: int, seed: int = 0, walk: int = 40) -> list[tuple[Any, Any]]:
    """Up to `count` distinct (state, next perception) pairs of the closed loop.

    Random walks from the initial perceptions; each next perception is drawn
    from (at most 64 of) those the environment assumptions allow.
    """
    rng = random.Random(seed)
    sp = ctrl.game.space
    aut = ctrl.aut
    env = list(ctrl.env_vars)
    env_p = [f"{v}'" for v in env]
    others = [v for v in sp.vars if v not in env]
    firsts = list(islice(sp.pick_iter(sp.exist(others, aut.init["env"]), env), 64))
    seen: dict[tuple[Any, ...], tuple[Any, Any]] = {}
    tries = 0
    while len(seen) < count and tries < 50 * count:
        state = ctrl.initial(rng.choice(firsts))
        for _ in range(walk):
            tries += 1
            now = {k: v for k, v in state.items() if not k.startswith("_")}
            succ = sp.let(now, aut.action["env"])
            options = list(islice(sp.pick_iter(succ, env_p), 64))
            if not options:
                break
            nxt = {k[:-1]: int(v) for k, v in rng.choice(options).items()}
            key = (tuple(sorted(state.items())), tuple(sorted(nxt.items())))
            seen.setdefault(key, (dict(state), nxt))
            state = ctrl.step(state, nxt)
            if len(seen) >= count:
                break
    return list(seen.values())


def step_times(ctrl: Any, pairs: list[tuple[Any, Any]], rounds: int = 5) -> dict[str, float]:
    """Median and 99th percentile (microseconds) of `Controller.step` on `pairs`.

    Every call is a real evaluation on its inputs (nothing is memoised in the
    controller); the pairs are shuffled each round.
    """
    rng = random.Random(1)
    times: list[float] = []
    slow: list[float] = []
    step = ctrl.step
    clock = time.perf_counter_ns
    for _ in range(rounds):
        order = list(pairs)
        rng.shuffle(order)
        for s, e in order:
            t0 = clock()
            step(s, e)
            times.append(clock() - t0)
    for s, e in pairs[:200]:
        t0 = clock()
        ctrl.step_slow(s, e)
        slow.append(clock() - t0)
    times.sort()
    return {"median_us": statistics.median(times) / 1000,
            "p99_us": times[min(len(times) - 1, int(0.99 * len(times)))] / 1000,
            "calls": len(times), "distinct_inputs": len(pairs),
            "bdd_path_median_us": statistics.median(slow) / 1000 if slow else 0.0}


def fit_exponent(xs: Sequence[float], ys: Sequence[float]) -> float | None:
    """Least-squares slope of log(y) against log(x)."""
    import math

    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys, strict=True) if x > 0 and y > 0]
    if len(pts) < 2:
        return None
    mx = statistics.fmean(p[0] for p in pts)
    my = statistics.fmean(p[1] for p in pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0:
        return None
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
