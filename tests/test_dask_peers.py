"""Dask peers that are silent, lost or not Dask (issue 23, row 7).

Before: a peer on the scheduler address that accepted and never answered held
`incsym sweep` for as long as it held the socket (the docs promised exit 2 after
10 s); a non-Dask server answering bytes made Dask allocate what they spelled
("out of memory", exit 3); a `tls://` address was "internal error (TypeError)";
the only worker or the scheduler killed mid-sweep was "internal error
(FutureCancelledError)", exit 3, or a sweep that waited forever. Now each is one
`Error:` line, exit 2, within `run.DASK_SECONDS` (shortened here).

The peers of the fast tests are sockets served by a thread of the test; the lost
scheduler and worker (slow) are Dask's own `dask scheduler` and `dask worker`.
"""

from __future__ import annotations

import contextlib
import os
import re
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from click.testing import CliRunner

from incsym.cli import main
from incsym.errors import IncsymError
from incsym.sweep import run as sweep_run

SC = Path("scenarios/yield_sign.yaml")
KEY = "resolution.sign.sign_present.4"
ADVICE = ("start one with `dask scheduler` and give its tcp://host:port, or use --scheduler "
          "local")


@contextlib.contextmanager
def peer(kind: str, hold: float = 30.0) -> Iterator[str]:
    """A loopback server that is not a Dask scheduler: "silent" accepts and never answers,
    "garbage" answers random bytes, "http" answers as a web server. Every connection is
    closed after `hold` seconds, so a regression fails instead of hanging."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(16)
    srv.settimeout(0.1)
    stop = threading.Event()
    held: list[socket.socket] = []

    def serve() -> None:
        end = time.monotonic() + hold
        while not stop.is_set() and time.monotonic() < end:
            try:
                conn, _ = srv.accept()
            except TimeoutError:
                continue
            held.append(conn)
            with contextlib.suppress(OSError):
                if kind == "garbage":
                    conn.sendall(bytes(range(7, 256)) * 4)
                elif kind == "http":
                    conn.sendall(b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhello")
        for conn in held:
            conn.close()

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    try:
        yield f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    finally:
        stop.set()
        t.join()
        srv.close()


@pytest.fixture
def short(monkeypatch: pytest.MonkeyPatch) -> float:
    monkeypatch.setattr(sweep_run, "DASK_SECONDS", 1.0)
    return 1.0


def test_a_silent_peer_is_given_up_after_the_connect_time(short: float) -> None:
    import distributed

    with peer("silent") as address, pytest.raises(IncsymError) as caught:
        sweep_run._connect(distributed, address)
    message = str(caught.value)
    assert message.startswith(f"--scheduler {address}: cannot connect to a Dask scheduler "
                              "there (")
    assert message.endswith(f"; incsym waits at most 1 s); {ADVICE}")
    assert caught.value.exit_code == 2


@pytest.mark.parametrize("kind", ["garbage", "http"])
def test_a_peer_that_is_not_dask_is_refused(kind: str, short: float) -> None:
    """Dask read the peer's first bytes as a frame length and allocated it (exabytes)."""
    import distributed

    with peer(kind) as address, pytest.raises(IncsymError) as caught:
        sweep_run._connect(distributed, address)
    message = str(caught.value)
    assert re.fullmatch(rf"--scheduler {re.escape(address)}: (the peer there does not speak "
                        r"Dask's protocol|cannot connect to a Dask scheduler there) \(.*\); "
                        + re.escape(ADVICE), message), message
    assert caught.value.exit_code == 2


@pytest.mark.parametrize("address", ["tls://127.0.0.1:8786", "ws://127.0.0.1:8786",
                                     "inproc://x", "tcp://"])
def test_only_tcp_addresses_are_taken(address: str, tmp_path: Path) -> None:
    r = CliRunner().invoke(main, ["sweep", str(SC), "--param", f"{KEY}=0.3", "--trials", "2",
                                  "--scheduler", address, "--out", str(tmp_path / "o")])
    assert r.exit_code == 2
    [line] = [x for x in r.stderr.splitlines() if x.startswith("Error:")]
    if address == "tcp://":
        assert line == (f"Error: Invalid value for '--scheduler': \"{address}\": give local or "
                        "a scheduler address such as tcp://127.0.0.1:8786")
    else:
        scheme = address.split("://")[0]
        assert line == (f"Error: Invalid value for '--scheduler': \"{address}\": incsym "
                        f"connects to Dask schedulers over tcp:// only ({scheme}:// would need "
                        "certificates and settings incsym does not take); give tcp://HOST:PORT "
                        "or local")
    assert not (tmp_path / "o").exists()


# --- real Dask processes, lost mid-sweep (slow) --------------------------------------------
def _dask(*args: str, cwd: Path) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=cwd,
                            env={**os.environ, "TMPDIR": str(cwd)}, stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


DRAINS: dict[int, threading.Thread] = {}


def _until(proc: subprocess.Popen[str], marker: str, seconds: float = 60) -> str:
    """Read `proc`'s stderr up to a line holding `marker` (the rest is drained by a thread)."""
    assert proc.stderr is not None
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        line = proc.stderr.readline()
        if marker in line:
            DRAINS[proc.pid] = threading.Thread(target=proc.stderr.read, daemon=True)
            DRAINS[proc.pid].start()
            return line
        if not line and proc.poll() is not None:
            break
    raise AssertionError(f"no {marker!r} from {proc.args}")


@contextlib.contextmanager
def cluster(tmp: Path, workers: int) -> Iterator[tuple[str, subprocess.Popen[str],
                                                     list[subprocess.Popen[str]]]]:
    scratch = tmp / "scratch"
    scratch.mkdir(exist_ok=True)
    procs: list[subprocess.Popen[str]] = []
    try:
        sched = _dask("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                      cwd=scratch)
        procs.append(sched)
        m = re.search(r"tcp://127\.0\.0\.1:\d+", _until(sched, "Scheduler at:"))
        assert m
        address = m.group(0)
        ws = []
        for _ in range(workers):  # no nanny: a killed worker stays dead
            w = _dask("worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                      "--local-directory", str(scratch), cwd=scratch)
            procs.append(w)
            ws.append(w)
            _until(w, "Registered to")
        yield address, sched, ws
    finally:
        for p in procs:
            with contextlib.suppress(OSError):
                p.kill()
            p.wait(timeout=30)
            if p.pid in DRAINS:
                DRAINS.pop(p.pid).join(timeout=30)
            assert p.stderr is not None
            p.stderr.close()


def _sweep(address: str, out: Path, quiet: bool = True) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-m", "incsym", "sweep", str(SC), "--param",
                             f"{KEY}=0.2,0.3,0.4,0.5,0.6,0.7", "--trials", "1000000",
                             "--scheduler", address, "--out", str(out),
                             "-q" if quiet else "-v"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


LOST = ("Error: the Dask cluster failed during the sweep (", "): the scheduler or a worker "
        "was lost; nothing was written; check the cluster and run the sweep again")


@pytest.mark.slow
@pytest.mark.parametrize("victim", ["worker", "scheduler"])
def test_the_only_worker_or_the_scheduler_lost_mid_sweep_is_exit_2(victim: str,
                                                                  tmp_path: Path) -> None:
    with cluster(tmp_path, 1) as (address, sched, workers):
        p = _sweep(address, tmp_path / "out", quiet=False)
        assert p.stderr is not None
        before = []
        while sum("synthesized" in x for x in before) < 2:  # both controllers, before Dask
            before.append(p.stderr.readline())
            assert before[-1], before
        time.sleep(4)  # connected, chunks running on the worker (1,000,000 trials a point)
        assert p.poll() is None, p.communicate()
        (workers[0] if victim == "worker" else sched).kill()
        _, err = p.communicate(timeout=120)
    assert p.returncode == 2, err
    lines = err.splitlines()
    assert [x for x in lines if x.startswith("Error:")] == lines[-1:], err
    assert not any("distributed" in x or "Traceback" in x for x in lines), err
    assert lines[-1].startswith(LOST[0]) and lines[-1].endswith(LOST[1]), lines[-1]
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_scheduler_without_workers_is_exit_2(tmp_path: Path) -> None:
    with cluster(tmp_path, 0) as (address, _, _):
        p = _sweep(address, tmp_path / "out")
        _, err = p.communicate(timeout=120)
    assert p.returncode == 2, err
    assert err == (f"Error: --scheduler {address}: the scheduler has no worker (waited 10 s); "
                   f"start one with `dask worker {address}`\n")
