"""Run batch items in parallel, each in its own forked process, with a time limit.

Each item runs in a fresh child (`os.fork`), so one item's crash (a signal,
an abort in C code), its memory (incsym keeps BDD managers for the life of a
process) or a hang never reaches the batch or another item. A child still
running `timeout` seconds after its start is killed (SIGKILL: a long CUDD
call holds the GIL and cannot be interrupted otherwise); the item then fails
with the reason "timed out". The child sends its `ItemResult` through a pipe
and ends with `os._exit`. Results come back in completion order to
`on_done` and are returned in the items' order.
"""

from __future__ import annotations

import contextlib
import os
import signal
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

from incsym.batch.discover import Item
from incsym.batch.item import ItemResult, failed_item, run_item


@dataclass
class _Child:
    index: int
    pid: int
    conn: Connection
    started: float


def _child(item: Item, conn: Connection, cache: bool) -> None:
    """The body of a forked child: run the item, send the result, exit."""
    code = 0
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent stops the batch
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        t0 = time.perf_counter()
        try:
            result = run_item(item, cache)
        except Exception as exc:  # a bug in incsym: this item's error, not the batch's
            text = str(exc).strip().splitlines()
            detail = f": {text[0][:200]}" if text else ""
            result = failed_item(item, "internal error",
                                 f"internal error ({type(exc).__name__}{detail}); this is a "
                                 "bug in incsym, please report it",
                                 "error", time.perf_counter() - t0)
            result.cases[0].detail = traceback.format_exc().rstrip("\n")
        conn.send(result)
    except BaseException:  # nothing may escape a forked child
        code = 3
    finally:
        os._exit(code)


def warm_up(items: list[Item]) -> None:
    """Import, in this (the parent) process, what every item's child needs: each fork
    then starts with it loaded instead of importing it again (measured: about 25 ms
    of CPU per item, a third of a small spec's two variants)."""
    import ctypes  # noqa: F401  (synth.game.keep_alive uses it)

    from incsym.lazyimport import import_cudd

    import_cudd()
    import incsym.assess
    import incsym.certify.checked
    import incsym.certify.counter
    import incsym.certify.store
    import incsym.expr.fastparse
    import incsym.interchange
    import incsym.symbolic.automaton
    import incsym.synth.engines
    import incsym.synth.initial
    import incsym.verify.check
    import incsym.verify.counter
    if any(it.kind != "spec" for it in items):
        import incsym.scenario
        import incsym.sim.compare
        import incsym.sim.simulate  # noqa: F401


def run_items(items: list[Item], jobs: int, timeout: float | None,
              on_done: Callable[[ItemResult], None] | None = None,
              cache: bool = True) -> list[ItemResult]:
    """Every item's result, in the items' order, running up to `jobs` at once (`cache`:
    scenarios may take their controllers from the controller cache)."""
    import multiprocessing as mp

    results: list[ItemResult | None] = [None] * len(items)
    pending = list(range(len(items)))
    running: dict[int, _Child] = {}  # pid -> child
    ctx = mp.get_context("fork")
    warm_up(items)

    def finish(ch: _Child, result: ItemResult) -> None:
        results[ch.index] = result
        if on_done is not None:
            on_done(result)

    try:
        while pending or running:
            while pending and len(running) < jobs:
                i = pending.pop(0)
                recv, send = ctx.Pipe(duplex=False)
                pid = os.fork()
                if pid == 0:  # pragma: no cover - runs in the child
                    recv.close()
                    _child(items[i], send, cache)
                send.close()
                running[pid] = _Child(i, pid, recv, time.monotonic())
            wait_for = None
            if timeout is not None:
                first = min(ch.started for ch in running.values())
                wait_for = max(0.0, first + timeout - time.monotonic())
            ready = wait([ch.conn for ch in running.values()], wait_for)
            now = time.monotonic()
            for ch in list(running.values()):
                item = items[ch.index]
                if ch.conn in ready:
                    try:
                        result: Any = ch.conn.recv()
                    except (EOFError, OSError):
                        result = None
                    status = _reap(ch.pid)
                    if result is None:
                        result = failed_item(item, "crashed", _crash(status), "error",
                                             now - ch.started)
                elif timeout is not None and now - ch.started >= timeout:
                    _kill(ch.pid)
                    result = failed_item(item, "timed out", f"timed out: stopped after "
                                         f"{timeout:g} s (--timeout)", "error",
                                         now - ch.started)
                else:
                    continue
                ch.conn.close()
                del running[ch.pid]
                finish(ch, result)
    finally:
        for ch in running.values():
            _kill(ch.pid)
            ch.conn.close()
    assert all(r is not None for r in results)
    return [r for r in results if r is not None]


def _reap(pid: int) -> int:
    _, status = os.waitpid(pid, 0)
    return status


def _kill(pid: int) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(ChildProcessError):
        os.waitpid(pid, 0)


def _crash(status: int) -> str:
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        try:
            name = signal.Signals(sig).name
        except ValueError:
            name = f"signal {sig}"
        return f"crashed: the process running it was killed by {name}"
    code = os.waitstatus_to_exitcode(status)
    return f"crashed: the process running it ended with exit code {code} without a result"

