"""Forked worker processes that a signal or an error never leaves behind.

`imap(fn, tasks, jobs)` runs ``fn(task)`` for every task on up to `jobs`
forked processes and yields the results (in task order, or as they come).
`multiprocessing.Pool` is not used: a Ctrl-C or SIGTERM that arrived while
its `__init__` ran (workers forked, the handler threads and the finalizer not
yet made) or before a new worker had run its initializer left a worker
behind or made one print a traceback, and its `terminate` waited for the
result thread to read and unpickle a chunk's results (0.6 to 2 s here, the
stop of a loaded run). Here the parent forks with SIGINT, SIGTERM and SIGALRM
held (a signal that arrives meanwhile is raised once every worker exists),
each worker sets SIGTERM to its default action and ignores SIGINT before it
takes those signals, and the parent kills (SIGKILL) and reaps every worker
when the iteration ends for any reason: exhausted, an exception (also
KeyboardInterrupt, the CLI's SIGTERM and time-limit exceptions) or `close()`.

`held()` is the section that such a signal cannot split: publishing an output
set uses it, so a stop never lands between the swap of the set's `current`
link and the bookkeeping that goes with it.
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Callable, Generator, Iterator, Sequence
from types import FrameType
from typing import Any, TypeVar, cast

T = TypeVar("T")
R = TypeVar("R")

HELD = frozenset({signal.SIGINT, signal.SIGTERM, signal.SIGALRM})


@contextlib.contextmanager
def held() -> Iterator[None]:
    """Run the block with SIGINT, SIGTERM and SIGALRM held; deliver them after it.

    Two layers, as the process has other threads (numpy's BLAS starts some at
    import) that the kernel may hand a signal to, and Python then runs the
    handler in the main thread whatever that thread's mask: in the main thread
    each Python handler is replaced by one that only notes the signal, and the
    signals are blocked in this thread (so a process forked in the block
    starts with them blocked). At the end the handlers come back and each
    noted or pending signal is delivered to them, after the block has done all
    its work.
    """
    import threading

    noted: list[int] = []

    def note(sig: int, _frame: FrameType | None) -> None:
        noted.append(sig)

    saved: dict[int, Any] = {}
    if threading.current_thread() is threading.main_thread():
        for held_sig in HELD:
            if signal.getsignal(held_sig) is not None:  # None: set outside Python
                saved[held_sig] = signal.signal(held_sig, note)
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, HELD)
    try:
        yield
    finally:
        for saved_sig, handler in saved.items():
            signal.signal(saved_sig, handler)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a pending one is handled here
        for noted_sig in dict.fromkeys(noted):
            signal.raise_signal(noted_sig)


def _serve(fn: Callable[[Any], Any], conn: Any) -> None:
    """A worker: answer tasks until told to stop or the parent is gone.

    Forked with `HELD` blocked; SIGTERM ends it silently (the parent's handler
    would raise in it and print a traceback), SIGINT is left to the parent (a
    Ctrl-C at the terminal reaches the whole process group).
    """
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, HELD)
    while True:
        try:
            item = conn.recv()
        except (EOFError, OSError):
            return
        if item is None:
            return
        i, task = item
        try:
            answer = (i, True, fn(task))
        except Exception:  # the parent runs the task again itself, to raise the same error
            answer = (i, False, None)
        conn.send(answer)


def imap(fn: Callable[[T], R], tasks: Sequence[T], jobs: int,
         ordered: bool = True) -> Generator[R, None, None]:
    """``fn(task)`` for every task, on up to `jobs` forked workers.

    In task order if `ordered`, else as they finish. A task that raised in a
    worker, or whose worker died, is run again in this process (so its error
    is the one a single process raises). Every worker is killed and reaped
    when the iterator ends, is closed, or an exception passes through it; use
    it under `contextlib.closing` so that happens when the caller stops.
    """
    import multiprocessing as mp
    from multiprocessing.connection import wait

    ctx = mp.get_context("fork")
    todo = list(enumerate(tasks))
    todo.reverse()  # popped from the end, so in task order
    workers: list[tuple[Any, Any]] = []
    try:
        with held():
            for _ in range(max(1, min(jobs, len(todo)))):
                mine, theirs = ctx.Pipe()
                proc = ctx.Process(target=_serve, args=(fn, theirs), daemon=True)
                workers.append((proc, mine))
                proc.start()
                theirs.close()
        busy: dict[Any, tuple[int, T]] = {}

        def give(conn: Any) -> None:
            if todo:
                item = todo[-1]
                try:
                    conn.send(item)
                except OSError:  # the worker is gone; another one or this process runs it
                    return
                todo.pop()
                busy[conn] = item

        for _, conn in workers:
            give(conn)
        done: dict[int, R] = {}
        upto = 0
        while busy or todo:
            if not busy:  # every worker is gone: the rest runs here
                i, task = todo.pop()
                done[i] = fn(task)
            else:
                for ready in wait(list(busy)):
                    conn = cast(Any, ready)
                    i, task = busy.pop(conn)
                    try:
                        _, ok, value = conn.recv()
                    except (EOFError, OSError):  # the worker died
                        ok, value = False, None
                    else:
                        give(conn)
                    done[i] = cast(R, value) if ok else fn(task)
            if ordered:
                while upto in done:
                    yield done.pop(upto)
                    upto += 1
            else:
                for i in list(done):
                    yield done.pop(i)
    finally:
        for proc, _ in workers:
            if proc.pid is not None and proc.exitcode is None:
                with contextlib.suppress(OSError):
                    proc.kill()
        for proc, conn in workers:
            conn.close()
            if proc.pid is not None:
                proc.join()
