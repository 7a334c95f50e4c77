"""incsym.processes: forked workers that no stop leaves behind, and held signals."""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.process
import os
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from incsym import processes

PARENT = os.getpid()


class Stop(Exception):
    pass


@contextlib.contextmanager
def stopping_on(sig: int) -> Iterator[None]:
    """`sig` raises Stop in this test process while the block runs."""
    def stop(_sig: int, _frame: object) -> None:
        raise Stop

    old = signal.signal(sig, stop)
    try:
        yield
    finally:
        signal.signal(sig, old)


def gone(pid: int) -> bool:
    """Whether process `pid` no longer exists (reaped, not a zombie)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "X"
    except OSError:
        return True


def square_and_pid(x: int) -> tuple[int, int]:
    return x * x, os.getpid()


def test_results_come_in_task_order_from_worker_processes() -> None:
    got = list(processes.imap(square_and_pid, list(range(40)), 2))
    assert [v for v, _ in got] == [x * x for x in range(40)]
    pids = {pid for _, pid in got}
    assert PARENT not in pids and 1 <= len(pids) <= 2
    assert all(gone(pid) for pid in pids)
    assert multiprocessing.active_children() == []
    unordered = list(processes.imap(square_and_pid, list(range(40)), 2, ordered=False))
    assert sorted(v for v, _ in unordered) == [x * x for x in range(40)]


def fails_in_a_worker(x: int) -> int:
    if x == 7:
        raise ValueError(f"task {x} fails {'here' if os.getpid() == PARENT else 'there'}")
    return x


def test_a_task_that_fails_in_a_worker_raises_here_what_this_process_raises() -> None:
    with pytest.raises(ValueError, match="task 7 fails here"):
        list(processes.imap(fails_in_a_worker, list(range(12)), 2))
    assert multiprocessing.active_children() == []


def dies_in_a_worker(x: int) -> tuple[int, int]:
    if os.getpid() != PARENT and x % 2:
        os._exit(9)
    return x, os.getpid()


def test_a_worker_that_dies_has_its_task_run_here() -> None:
    got = list(processes.imap(dies_in_a_worker, list(range(10)), 2))
    assert [v for v, _ in got] == list(range(10))
    assert all(pid == PARENT for v, pid in got if v % 2)
    assert multiprocessing.active_children() == []


def test_a_caller_that_stops_leaves_no_worker() -> None:
    pids = []
    with pytest.raises(Stop), contextlib.closing(
            processes.imap(square_and_pid, list(range(100)), 2)) as results:
        for _, pid in results:
            pids.append(pid)
            if len(pids) == 3:
                raise Stop
    assert multiprocessing.active_children() == []
    assert all(gone(pid) for pid in pids)


def test_a_signal_while_forking_is_raised_once_every_worker_exists(
        monkeypatch: pytest.MonkeyPatch) -> None:
    # used to leave the first worker behind (or give a worker the parent's handler)
    started: list[Any] = []
    real = multiprocessing.process.BaseProcess.start

    def start(self: Any) -> None:
        real(self)
        started.append(self)
        if len(started) == 1:
            os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(multiprocessing.process.BaseProcess, "start", start)
    with stopping_on(signal.SIGINT), pytest.raises(Stop):
        list(processes.imap(square_and_pid, list(range(100)), 2))
    assert len(started) == 2
    assert all(p.exitcode is not None for p in started)
    assert multiprocessing.active_children() == []


HELD_ONCE = """
import os, signal, sys
from incsym import processes
class Stop(Exception):
    pass
def stop(_sig, _frame):
    raise Stop
signal.signal(signal.SIGALRM, stop)
done = []
try:
    with processes.held():
        os.kill(os.getpid(), signal.SIGALRM)
        done.append("after the signal")
except Stop:
    print("stopped after", done)
"""


def test_held_signals_are_delivered_after_the_block() -> None:
    """In a process whose only thread is the main one (as a CLI run is while it
    publishes), the signal is raised exactly where the block ends."""
    import subprocess
    import sys

    run = subprocess.run([sys.executable, "-c", HELD_ONCE], capture_output=True, text=True,
                         timeout=60, check=True)
    assert (run.stdout, run.stderr) == ("stopped after ['after the signal']\n", "")


def test_held_signals_taken_by_another_thread_still_come_after_the_block() -> None:
    """With other threads (a test worker has some), the kernel may hand the signal to
    one of them, and Python runs the handler in the main thread at its next check,
    which can be a little after the block: never inside it, and soon after."""
    import threading
    import time

    quit_ = threading.Event()
    others = [threading.Thread(target=quit_.wait, daemon=True) for _ in range(2)]
    for t in others:
        t.start()
    done: list[str] = []
    try:
        with stopping_on(signal.SIGALRM), pytest.raises(Stop):
            with processes.held():
                os.kill(os.getpid(), signal.SIGALRM)
                done.append("after the signal")
            deadline = time.monotonic() + 5
            while time.monotonic() < deadline:
                time.sleep(0.001)
    finally:
        quit_.set()
    assert done == ["after the signal"]
