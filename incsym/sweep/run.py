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
                                                # None still serves Dask's HTTP routes on
                                                # :8787 (a warning on stderr, and a leaked
                                                # socket, when another cluster holds it):
                                                # a free loopback port instead
                                                dashboard_address="127.0.0.1:0",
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
            # Dask's own log lines (a lost scheduler's reconnect tracebacks, ERROR) are
            # not printed: every failure of the run is one Error: line of incsym's.
            # Dask's loggers have levels of their own and share the handlers of
            # "distributed", so the handlers drop them.
            handlers = list(logging.getLogger("distributed").handlers)
            for h in handlers:
                h.addFilter(_drop_all)
            try:
                client = _connect(dist, scheduler)
                try:
                    _wait_for_a_worker(client, scheduler)
                    yield client
                finally:
                    with contextlib.suppress(Exception):
                        client.close(timeout=1)
            finally:
                for h in handlers:
                    h.removeFilter(_drop_all)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _drop_all(_record: Any) -> bool:
    """A logging filter that drops every record."""
    return False


#: How long a Dask scheduler may take to connect and answer, and a sweep may go without
#: any worker, before the sweep is given up (exit 2).
DASK_SECONDS = 10.0


def _connect(dist: Any, scheduler: str) -> Any:
    """A `distributed.Client` of the scheduler at `scheduler`, connected within
    `DASK_SECONDS`, else an `IncsymError` (exit 2) saying why.

    Dask's own `timeout` bounds the TCP connect but not its handshake: a peer that
    accepts and never answers held the sweep as long as it held the socket, and a
    peer that is not Dask made Dask allocate whatever length its bytes spelled
    ("out of memory"). Here the whole start is bounded (`callback_timeout`), and a
    client that failed to start is marked closed, so its finalizer does not wait
    another 10 s on a peer that will never answer.
    """

    class _Bounded(dist.Client):  # type: ignore[misc, name-defined]
        def start(self, **kwargs: Any) -> None:
            kwargs.setdefault("callback_timeout", DASK_SECONDS)
            try:
                super().start(**kwargs)
            except BaseException:
                self.status = "closed"
                with contextlib.suppress(Exception):
                    self._loop_runner.stop()
                raise

    advice = ("start one with `dask scheduler` and give its tcp://host:port, or use "
              "--scheduler local")
    try:
        with _alarm_for_main_thread():
            return _Bounded(scheduler, timeout=f"{DASK_SECONDS:g}s")
    except (OSError, TimeoutError) as exc:
        why = str(exc).rstrip(".") or type(exc).__name__
        raise IncsymError(f"--scheduler {scheduler}: cannot connect to a Dask scheduler there "
                          f"({why}; incsym waits at most {DASK_SECONDS:g} s); {advice}") from None
    except (Exception, MemoryError) as exc:  # what a peer that is not Dask makes Dask raise
        why = f"{type(exc).__name__}: {str(exc).splitlines()[0][:100]}" if str(exc) \
            else type(exc).__name__
        raise IncsymError(f"--scheduler {scheduler}: the peer there does not speak Dask's "
                          f"protocol ({why}); {advice}") from None


def _wait_for_a_worker(client: Any, scheduler: str) -> None:
    """Refuse a scheduler without a worker after `DASK_SECONDS` (its tasks would wait
    forever)."""
    try:
        client.wait_for_workers(1, timeout=DASK_SECONDS)
    except Exception as exc:
        why = f" ({type(exc).__name__})" if not isinstance(exc, TimeoutError) else ""
        raise IncsymError(f"--scheduler {scheduler}: the scheduler has no worker (waited "
                          f"{DASK_SECONDS:g} s){why}; start one with `dask worker "
                          f"{scheduler}`") from None


class _Lost(IncsymError):
    """The Dask scheduler or every worker went away during the sweep (exit 2)."""


def _run_dask(client: Any, tasks: list[Any], blobs: dict[str, Blob],
              fn: Callable[[Any, dict[str, Blob]], Any] = run_chunk) -> Iterator[Any]:
    """The tasks' results as they complete; a scheduler or the last worker lost (or no
    worker for `DASK_SECONDS`) is a `_Lost` error naming what happened, never a hang
    or "internal error (FutureCancelledError)"."""
    import time

    dist = _distributed()
    futures: list[Any] = []
    try:
        [shared] = client.scatter([blobs], broadcast=True)
        futures = [client.submit(fn, t, shared, pure=False) for t in tasks]
        pending = list(futures)
        idle_since: float | None = None
        while pending:
            try:
                done, not_done = dist.wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
            except TimeoutError:
                done, not_done = set(), set(pending)
            pending = [f for f in pending if f in not_done]
            for fut in [f for f in futures if f in done]:
                yield fut.result()
            if done:
                idle_since = None
                continue
            if _workers_now(client) > 0:
                idle_since = None
            elif idle_since is None:
                idle_since = time.monotonic()
            elif time.monotonic() - idle_since > DASK_SECONDS:
                raise _Lost(f"the Dask scheduler {client.scheduler.address} has had no worker "
                            f"for {DASK_SECONDS:g} s with {len(pending)} of {len(futures)} "
                            "tasks left (every worker was lost); nothing was written; start "
                            "workers and run the sweep again")
    except (IncsymError, GeneratorExit):
        raise
    except Exception as exc:  # the scheduler lost, a worker killed while running a task
        if isinstance(exc, dist.client.FutureCancelledError | dist.CancelledError | OSError |
                      dist.comm.CommClosedError | dist.scheduler.KilledWorker | TimeoutError):
            raise _Lost(f"the Dask cluster failed during the sweep ({type(exc).__name__}: "
                        f"{str(exc).splitlines()[0][:160] if str(exc) else 'no detail'}): the "
                        "scheduler or a worker was lost; nothing was written; check the "
                        "cluster and run the sweep again") from None
        raise
    finally:  # stopped early (--timeout, Ctrl-C, an error): the workers drop what is left
        left = [f for f in futures if not f.done()]
        if left:
            with contextlib.suppress(Exception):
                client.cancel(left)


def _workers_now(client: Any) -> int:
    """How many workers the scheduler has now (0 when it cannot be asked)."""
    try:
        return len(client.scheduler_info()["workers"])
    except Exception:
        return 0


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
            p.waited = {v: [] for v in SYSTEMS}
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
        p.s, p.chosen, p.waited = {}, {}, {}
        return
    for c in parts:
        for v in SYSTEMS:
            p.s[v].extend(c.s[v])
            p.chosen[v].extend(c.chosen[v])
            p.waited[v].extend(c.waited[v])
            if v in c.bad:
                p.bad.setdefault(v, []).extend(c.bad[v])


def _point_line(p: PointResult, total: int) -> str:
    from incsym.sweep.params import point_head

    head = point_head(p.index, total, p.values, p.derived)
    if not p.ok:
        return f"{head}: invalid: {p.reason}"
    st = p.stats()
    return (f"{head}: baseline {st['baseline']['mean_s']:.3f}, incremental "
            f"{st['incremental']['mean_s']:.3f}")
