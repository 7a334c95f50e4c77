"""`incsym drive`'s job: every paired episode of a world, on forked worker processes.

`run_drive(path, ...)` loads the world, synthesizes (or takes from the cache)
both controllers, builds the network once in a private temporary folder and
drives both cars through every episode. libsumo holds one simulation per
process, so parallel episodes run in forked workers (`incsym.processes.imap`:
killed and reaped however the run ends), one episode per task; each episode
depends on its own seed only and the results come back in episode order, so
they are the same for every `jobs`. The figure's episode is driven once more
with its trace kept (the same draws give the same run).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from incsym.drive import sumo
from incsym.drive.episode import run_pair
from incsym.drive.metrics import Run
from incsym.drive.network import Network, build_network
from incsym.drive.world import DriveWorld, load_drive
from incsym.errors import Location, ScenarioError
from incsym.sim.simulate import Simulator

SYSTEMS = ("baseline", "incremental")


@dataclass
class DriveResult:
    """Both systems' runs of every episode of one world."""

    world: DriveWorld
    runs: dict[str, list[Run]]
    backend: str
    sumo_version: str
    net_error: str = ""
    figure_episode: int | None = None
    traces: dict[str, Run] = field(default_factory=dict)  # the figure episode, with traces
    seconds: float = 0.0  # wall time of the episodes
    cpu_seconds: float = 0.0  # CPU time of this process and its reaped workers
    jobs: int = 1

    @property
    def steps(self) -> int:
        """SUMO steps over every run."""
        return sum(r.steps for runs in self.runs.values() for r in runs)


def simulators(dw: DriveWorld, cache: bool = True) -> dict[str, Simulator]:
    """Both systems' controllers (synthesized, vacuity-checked, cached), as simulators."""
    from incsym.sim.compare import controller_for

    sims = {v: Simulator(dw.scenario, controller_for(dw.scenario, v, cache))  # type: ignore[arg-type]
            for v in SYSTEMS}
    check_commands(dw, sims["incremental"])
    return sims


def check_commands(dw: DriveWorld, sim: Simulator) -> None:
    """Refuse a stationary action (the spec's `actions.stationary`) that does not stop the
    car at the line: the abstraction's car stands still, SUMO's would drive on."""
    names = list(sim.sys_vars)
    for a, cmd in dw.actions.items():
        mem = tuple(int(b == a) for b in names)
        if not sim.moving(mem) and cmd.stop != "line":
            node = dw.scenario.drive
            assert node is not None
            acts = node.get("actions")
            loc = acts.child_loc(a) if acts is not None and acts.is_map() else \
                Location(dw.file, dw.line, "drive.actions")
            raise ScenarioError(loc, f'the spec makes "{a}" stationary (the car stands still; '
                                f"actions.stationary: {dw.scenario.spec.actions.stationary}), "
                                "so its command must stop the car: add stop: line")


_WORK: tuple[DriveWorld, Network, dict[str, Simulator], str] | None = None


def _episode(index: int) -> dict[str, Run]:
    assert _WORK is not None
    dw, net, sims, backend = _WORK
    return run_pair(dw, net, sims, index, backend)  # type: ignore[arg-type]


def run_episodes(dw: DriveWorld, net: Network, sims: dict[str, Simulator],
                 episodes: list[int], jobs: int = 1, backend: sumo.Backend = "libsumo",
                 progress: Callable[[int], None] | None = None) -> dict[str, list[Run]]:
    """Each system's run of every episode in `episodes`, in that order, on up to `jobs`
    forked processes (the runs do not depend on `jobs`)."""
    from incsym import processes

    global _WORK
    out: dict[str, list[Run]] = {v: [] for v in sims}

    def take(pair: dict[str, Run]) -> None:
        for v in sims:
            out[v].append(pair[v])
        if progress is not None:
            progress(1)

    if jobs <= 1 or len(episodes) <= 1:
        for i in episodes:
            take(run_pair(dw, net, sims, i, backend))
        return out
    _WORK = (dw, net, sims, backend)
    try:
        with contextlib.closing(processes.imap(_episode, episodes, jobs)) as pairs:
            for pair in pairs:
                take(pair)
    finally:
        _WORK = None
    return out


def figure_episode(runs: dict[str, list[Run]]) -> int | None:
    """The episode the speed figure shows: the first with the largest paired difference of
    s (metres) among those both cars passed; None if there is none."""
    best: tuple[float, int] | None = None
    for a, b in zip(runs["incremental"], runs["baseline"], strict=True):
        if a.outcome != "passed" or b.outcome != "passed" or a.s_m is None or b.s_m is None:
            continue
        key = (-(a.s_m - b.s_m), a.episode)
        if best is None or key < best:
            best = key
    return None if best is None else best[1]


def run_drive(source: str | Path | DriveWorld, episodes: int | None = None,
              seed: int | None = None, jobs: int = 1, backend: sumo.Backend = "libsumo",
              cache: bool = True, progress: Callable[[int], None] | None = None,
              overrides: dict[str, Any] | None = None) -> DriveResult:
    """Drive both controllers of the world at `source` (a scenario file, or a world
    `load_drive` made; then `episodes`, `seed` and `overrides` are its own) through every
    episode (see the module)."""
    sumo.require()
    dw = source if isinstance(source, DriveWorld) else \
        load_drive(source, episodes, seed, overrides)
    sims = simulators(dw, cache)
    folder = Path(tempfile.mkdtemp(prefix="incsym-drive-"))
    try:
        net = build_network(dw, folder)
        t0, c0 = time.perf_counter(), _cpu()
        runs = run_episodes(dw, net, sims, list(range(dw.episodes)), jobs, backend, progress)
        seconds, cpu = time.perf_counter() - t0, _cpu() - c0
        result = DriveResult(dw, runs, backend, sumo.version(), net.error, seconds=seconds,
                             cpu_seconds=cpu, jobs=jobs)
        fig = figure_episode(runs)
        if fig is not None:
            result.figure_episode = fig
            result.traces = run_pair(dw, net, sims, fig, backend, keep_trace=True)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return result


def _cpu() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system
