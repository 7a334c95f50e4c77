"""`incsym sweep`: a grid of scenario variations, each point a paired comparison.

`run_sweep` builds every grid point's `Scenario` (a point the loader refuses
is reported as invalid, with the loader's words), synthesizes the two
controllers once per distinct spec (a point whose spec is unrealizable or
vacuous is invalid too), splits each point's trials into `Chunk`s and runs
them on one of three executors:

* ``jobs == 1``: in this process;
* local (the default): forked worker processes (`multiprocessing`, fork),
  which inherit the controllers;
* Dask (`scheduler`): ``"local"`` starts a `distributed.LocalCluster` on
  127.0.0.1 (worker processes, no dashboard, scratch space in a private
  temporary folder removed afterwards); ``"tcp://host:port"`` connects to a
  running scheduler. The controllers are scattered once to every worker as
  bytes (`work.Blob`).

Whatever the executor, trial i of a point uses `work.trial_seed(seed, i)` and
chunks are put back in trial order, so the numbers are the same.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import shutil
import signal
import tempfile
import uuid
from collections import Counter
from collections.abc import Callable, Generator, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from incsym.errors import IncsymError
from incsym.sweep.params import Param, grid
from incsym.sweep.points import PointResult
from incsym.sweep.work import SYSTEMS, Blob, Chunk, ChunkResult, blob_of, keep_controller, run_chunk

#: At most this many trials per chunk, and about 4 chunks per worker: with the simulator's
#: memo a trial costs microseconds, so smaller chunks cost more in scheduling than they save.
CHUNK_TRIALS = 20_000


@dataclass
class SweepResult:
    """The whole sweep, in grid order."""

    scenario_file: str
    name: str
    params: list[Param]
    trials: int
    seed: int
    points: list[PointResult]
    executor: str = ""
    workers: int = 1
    specs: int = 0  # distinct specs synthesized
    complements: list[str] = field(default_factory=list)
    kind: str = "compare"  # or "drive": every point's episodes ran in SUMO (sweep/drive.py)
    policy: str = "error"  # the run-time monitor's policy (a scenario with faults)


def build_points(scenario: Path, params: list[Param], trials: int | None,
                 seed: int | None, complements: list[str] | None = None) -> list[PointResult]:
    """Every grid point's scenario; a point the loader refuses gets its reason.

    Each key of `complements` (a ground-truth entry) is set to 1 minus the
    other entries of its tree at that point.
    """
    from incsym.scenario import load_scenario
    from incsym.sweep.params import complete

    out = []
    for i, values in enumerate(grid(params)):
        full = complete(values, complements or [], scenario)
        p = PointResult(i, values, derived={k: full[k] for k in complements or []})
        try:
            p.scenario = load_scenario(scenario, trials, seed, full)
        except IncsymError as exc:
            p.reason = str(exc)
        out.append(p)
    return out


def synthesize(points: list[PointResult], scratch: Path,
               progress: Callable[[str], None] | None = None, cache: bool = True
               ) -> tuple[dict[int, dict[str, str]], dict[str, Blob]]:
    """Per valid point, system -> controller digest; the blobs, one per distinct game.

    Each distinct game is synthesized once (or taken from the controller cache,
    with `cache`).
    """
    from incsym.sim.compare import controller_for
    from incsym.translate.gr1 import translate

    digests: dict[int, dict[str, str]] = {}
    blobs: dict[str, Blob] = {}
    failed: dict[str, str] = {}
    for p in points:
        if not p.ok:
            continue
        sc = p.scenario
        assert sc is not None
        mine: dict[str, str] = {}
        for v in SYSTEMS:
            d = translate(sc.spec, v).digest()  # type: ignore[arg-type]
            if d not in blobs and d not in failed:
                try:
                    ctrl = controller_for(sc, v, cache)  # type: ignore[arg-type]
                except IncsymError as exc:
                    failed[d] = str(exc)
                else:
                    keep_controller(ctrl)
                    blobs[d] = blob_of(ctrl, scratch)
                    if progress is not None:
                        progress(f"synthesized {sc.spec.name} ({v})")
            if d in failed:
                p.reason = failed[d]
                break
            mine[v] = d
        if p.ok:
            digests[p.index] = mine
    return digests, blobs


def chunks(points: list[PointResult], digests: dict[int, dict[str, str]], seed: int,
           workers: int, run: str, policy: str = "error") -> list[Chunk]:
    """The work, split so that every worker gets several chunks."""
    valid = [p for p in points if p.ok]
    total = sum(p.scenario.trials for p in valid if p.scenario is not None)
    size = max(1, min(CHUNK_TRIALS, math.ceil(total / max(1, 4 * workers))))
    out = []
    for p in valid:
        assert p.scenario is not None
        for lo in range(0, p.scenario.trials, size):
            out.append(Chunk(run, p.index, p.scenario, digests[p.index], seed, lo,
                             min(p.scenario.trials, lo + size), policy))
    return out


# --- executors ----------------------------------------------------------------------
_BLOBS: dict[str, Blob] = {}
_FN: Callable[[Any, dict[str, Blob]], Any] = run_chunk


def _local_chunk(chunk: Any) -> Any:
    return _FN(chunk, _BLOBS)


def _run_local(tasks: list[Any], blobs: dict[str, Blob], jobs: int,
               fn: Callable[[Any, dict[str, Blob]], Any] = run_chunk
               ) -> Generator[Any, None, None]:
    """`fn(task, blobs)` of every task: `run_chunk` (compare trials) or
    `drive.run_drive_chunk` (SUMO episodes)."""
    global _BLOBS, _FN
    _BLOBS, _FN = blobs, fn
    try:
        if jobs == 1:
            for t in tasks:
                yield fn(t, blobs)
            return
        from incsym import processes

        # forked workers, killed and reaped however the sweep ends (Ctrl-C, SIGTERM)
        with contextlib.closing(processes.imap(_local_chunk, tasks, jobs,
                                               ordered=False)) as results:
            yield from results
    finally:
        _BLOBS, _FN = {}, run_chunk


def _distributed() -> Any:
    """The `distributed` module (untyped, so held as Any)."""
    import importlib

    try:
        return importlib.import_module("distributed")
    except ImportError as exc:  # pragma: no cover - a dependency
        raise IncsymError(f"--scheduler needs dask.distributed ({exc}); reinstall incsym "
                          "with its dependencies") from None


@contextmanager
def _alarm_for_main_thread() -> Iterator[None]:
    """Keep SIGALRM (`--timeout`) away from the threads Dask starts in this block (the
    main thread gets it back afterwards).

    The kernel hands a process's signal to any thread that does not block it;
    Python then runs the handler only when the main thread next checks, which
    it does not while it waits on a lock (Dask's client waits up to 10 s at a
    time), so a timeout came seconds late. Threads inherit the mask of the
    thread that starts them.
    """
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread() or \
            not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


@contextmanager
def _dask_client(scheduler: str, jobs: int) -> Iterator[Any]:
    """A `distributed.Client` for `scheduler` ("local": a LocalCluster on loopback).

    Dask's scratch space (worker folders, its lock files) goes to a private
    temporary folder, removed afterwards.
    """
    import logging

    import dask

    dist = _distributed()
    scratch = tempfile.mkdtemp(prefix="incsym-dask-")
    try:
        with dask.config.set({"temporary-directory": scratch}):
            if scheduler == "local":
                with _alarm_for_main_thread():
                    cluster = dist.LocalCluster(n_workers=jobs, threads_per_worker=1,
                                                processes=True, host="127.0.0.1",
                                                dashboard_address=None,
                                                local_directory=scratch,
                                                silence_logs=logging.ERROR)
                finished = False
                try:
                    with _alarm_for_main_thread():
                        client = dist.Client(cluster)
                    pids = [int(p) for p in client.run(os.getpid).values()]
                    try:
                        yield client
                        finished = True
                    finally:
                        if not finished:
                            # stopped early (--timeout, Ctrl-C): stop the workers before the
                            # client goes, or the scheduler logs every result it can no
                            # longer deliver (CRITICAL, about a run that was given up)
                            logging.getLogger("distributed").setLevel(logging.CRITICAL + 1)
                            for pid in pids:  # busy workers answer a close only seconds later
                                with contextlib.suppress(OSError):
                                    os.kill(pid, signal.SIGKILL)
                            with contextlib.suppress(Exception):
                                cluster.close(timeout=1)
                        with contextlib.suppress(Exception):
                            client.close(timeout=1)
                finally:
                    with contextlib.suppress(Exception):
                        cluster.close(timeout=2)
                return
            try:
                with _alarm_for_main_thread():
                    client = dist.Client(scheduler, timeout="10s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise IncsymError(f"--scheduler {scheduler}: cannot connect to a Dask scheduler "
                                  f"there ({exc}); start one with `dask scheduler` and give "
                                  "its tcp://host:port, or use --scheduler local") from None
            try:
                yield client
            finally:
                client.close()
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _run_dask(client: Any, tasks: list[Any], blobs: dict[str, Blob],
              fn: Callable[[Any, dict[str, Blob]], Any] = run_chunk) -> Iterator[Any]:
    [shared] = client.scatter([blobs], broadcast=True)
    futures = [client.submit(fn, t, shared, pure=False) for t in tasks]
    try:
        for fut in _distributed().as_completed(futures):
            yield fut.result()
    finally:  # stopped early (--timeout, Ctrl-C): the workers drop what is left
        left = [f for f in futures if not f.done()]
        if left:
            client.cancel(left)


def _workers(client: Any) -> int:
    info: dict[str, Any] = client.scheduler_info()["workers"]
    return max(1, sum(int(w.get("nthreads", 1)) for w in info.values()))


# --- the whole job ------------------------------------------------------------------
def run_sweep(scenario: Path, params: list[Param], trials: int | None = None,
              seed: int | None = None, jobs: int = 1, scheduler: str | None = None,
              progress: Callable[[str], None] | None = None,
              cache: bool = True, complements: list[str] | None = None,
              drive: bool = False, on_violation: str = "error") -> SweepResult:
    """Run every grid point (see the module); invalid points keep their reason.

    With `drive` (implied by a ``drive.`` parameter) every point is a paired run
    in SUMO (`incsym.sweep.drive`) and `trials` counts its episodes.
    """
    from incsym.sweep import drive as dsw

    mode = drive or dsw.is_drive(params)
    base_file, name, n_trials, n_seed = _base(scenario, trials, seed, mode)
    points: list[Any] = (dsw.build_points(scenario, params, trials, seed, complements)
                         if mode else build_points(scenario, params, trials, seed,
                                                   complements))
    scratch = Path(tempfile.mkdtemp(prefix="incsym-sweep-"))
    try:
        digests, blobs = synthesize(points, scratch, progress, cache)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    if mode:
        dsw.check_points(points)
        digests = {i: d for i, d in digests.items() if points[i].ok}
    for p in points:
        if p.ok:
            p.s = {v: [] for v in SYSTEMS}
            p.chosen = {v: [] for v in SYSTEMS}
    parts: dict[int, list[Any]] = {p.index: [] for p in points}
    remaining = Counter[int]()
    result = SweepResult(base_file, name, params, n_trials, n_seed, points,
                         specs=len(blobs) // 2 if blobs else 0,
                         complements=list(complements or []),
                         kind="drive" if mode else "compare", policy=on_violation)
    run = uuid.uuid4().hex
    line = dsw.point_line if mode else _point_line
    done = dsw.finish if mode else _finish
    fn: Callable[[Any, dict[str, Blob]], Any] = dsw.run_drive_chunk if mode else run_chunk
    split = dsw.chunks if mode else functools.partial(chunks, policy=on_violation)
    if progress is not None:
        for p in points:
            if not p.ok:
                progress(line(p, len(points)))

    def collect(stream: Iterator[Any]) -> None:
        for part in stream:
            parts[part.point].append(part)
            remaining[part.point] -= 1
            if remaining[part.point] == 0:
                done(points[part.point], parts[part.point])
                if progress is not None:
                    progress(line(points[part.point], len(points)))

    if scheduler is None:
        tasks = split(points, digests, n_seed, jobs, run)
        remaining.update(t.point for t in tasks)
        result.executor, result.workers = ("this process", 1) if jobs == 1 else \
            ("local processes", jobs)
        with contextlib.closing(_run_local(tasks, blobs, jobs, fn)) as local:
            collect(local)
    else:
        with _dask_client(scheduler, jobs) as client:
            workers = _workers(client)
            tasks = split(points, digests, n_seed, workers, run)
            remaining.update(t.point for t in tasks)
            result.executor = ("dask LocalCluster" if scheduler == "local"
                               else f"dask {scheduler}")
            result.workers = workers
            collect(_run_dask(client, tasks, blobs, fn))
    return result


def _base(scenario: Path, trials: int | None, seed: int | None,
          drive: bool) -> tuple[str, str, int, int]:
    """The file itself must be good: its (file, name, trials or episodes, seed)."""
    if drive:
        from incsym.drive import sumo
        from incsym.drive.world import load_drive

        sumo.require()
        dw = load_drive(scenario, trials, seed)
        return dw.file, dw.name, dw.episodes, dw.seed
    from incsym.scenario import load_scenario

    base = load_scenario(scenario, trials, seed)
    return base.file, base.name, base.trials, base.seed


def _finish(p: PointResult, parts: list[ChunkResult]) -> None:
    parts.sort(key=lambda c: c.lo)
    bad = next((c for c in parts if c.error), None)
    if bad is not None:
        p.reason = bad.error
        p.s, p.chosen = {}, {}
        return
    for c in parts:
        for v in SYSTEMS:
            p.s[v].extend(c.s[v])
            p.chosen[v].extend(c.chosen[v])
            if v in c.bad:
                p.bad.setdefault(v, []).extend(c.bad[v])


def _point_line(p: PointResult, total: int) -> str:
    from incsym.sweep.params import show

    head = f"[{p.index + 1}/{total}] {show(p.values)}"
    if p.derived:
        head += f" ({show(p.derived)})"
    if not p.ok:
        return f"{head}: invalid: {p.reason}"
    st = p.stats()
    return (f"{head}: baseline {st['baseline']['mean_s']:.3f}, incremental "
            f"{st['incremental']['mean_s']:.3f}")
