"""Special files as inputs and outputs (issue 23, rows 1, 4, 8, 9, 11, 15).

Inputs are regular files only: a FIFO, socket or device is refused before a
byte is read (a FIFO used to block forever, /dev/zero was read up to the cap).
Outputs (`-o FILE`) are never renamed over anything but a regular file: a
character device or a FIFO is written through, a symbolic link is followed.
Every special file lives in the test's temporary folder; the one device used
is reached through a link there (to /dev/null or /dev/zero), and /dev/null is
checked to be a character device still afterwards.
"""

from __future__ import annotations

import contextlib
import errno
import os
import socket
import stat
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from click.testing import CliRunner

from incsym import limits
from incsym.cli import main
from incsym.errors import SpecError

STOP = "specs/stop_sign.yaml"
ONLY_REGULAR = "not a regular file; incsym reads its inputs from regular files only"


def cli(*args: str) -> tuple[int, str, str]:
    r = CliRunner().invoke(main, list(args))
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    return r.exit_code, r.stdout, r.stderr


@contextlib.contextmanager
def unblocking(fifo: Path, after: float = 5.0) -> Iterator[None]:
    """If something opens `fifo` for reading and blocks, feed it a line after `after`
    seconds, so a regression fails the test instead of hanging it."""
    done = threading.Event()

    def feed() -> None:
        deadline = time.monotonic() + after
        while not done.wait(0.05):
            if time.monotonic() < deadline:
                continue
            try:
                fd = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
            except OSError:
                continue
            with contextlib.suppress(OSError):
                os.write(fd, b"fed: by the test\n")
            os.close(fd)
            return

    t = threading.Thread(target=feed, daemon=True)
    t.start()
    try:
        yield
    finally:
        done.set()
        t.join()


def special(tmp: Path, kind: str) -> Path:
    """A special file of `kind` in `tmp`, named like a spec."""
    p = tmp / f"{kind}.yaml"
    if kind == "fifo":
        os.mkfifo(p)
    elif kind == "socket":
        s = socket.socket(socket.AF_UNIX)
        s.bind(str(p))
        s.close()
    elif kind == "zero":
        p.symlink_to("/dev/zero")
    elif kind == "loop":
        p.symlink_to(tmp / "loop2.yaml")
        (tmp / "loop2.yaml").symlink_to(p)
    elif kind == "dangling":
        p.symlink_to(tmp / "nowhere.yaml")
    else:
        raise AssertionError(kind)
    return p


#: What each special input is refused with (after "Error: PATH: ").
REFUSED = {
    "fifo": f"is a FIFO (named pipe), {ONLY_REGULAR}",
    "socket": f"is a socket, {ONLY_REGULAR}",
    "zero": f"is a character device, {ONLY_REGULAR}",
    "loop": "a symbolic link loop (too many levels of symbolic links)",
    "dangling": "a symbolic link to {tmp}/nowhere.yaml, which does not exist",
}


@pytest.mark.parametrize("kind", sorted(REFUSED))
def test_a_special_spec_is_refused_before_reading(kind: str, tmp_path: Path) -> None:
    p = special(tmp_path, kind)
    with unblocking(p) if kind == "fifo" else contextlib.nullcontext():
        code, out, err = cli("synth", str(p), "--out", str(tmp_path / "o"))
    assert (code, out) == (2, "")
    assert err == f"Error: {p}: {REFUSED[kind].format(tmp=tmp_path)}\n"
    assert not (tmp_path / "o").exists()


def test_a_fifo_trace_scenario_spec_and_controller_are_refused(tmp_path: Path) -> None:
    """Row 4: `play --trace FIFO`, a scenario whose `spec:` is a FIFO and a controller file
    that is a FIFO each blocked forever."""
    fifo = special(tmp_path, "fifo")
    with unblocking(fifo):
        code, _, err = cli("play", STOP, "--trace", str(fifo))
        assert (code, err) == (2, f"Error: {fifo}: {REFUSED['fifo']}\n")
        sc = tmp_path / "sc.yaml"
        sc.write_text(Path("scenarios/yield_sign.yaml").read_text().replace(
            "spec: ../specs/yield_sign.yaml", "spec: fifo.yaml"))
        code, _, err = cli("simulate", str(sc), "--trials", "2")
        assert code == 2
        assert err.endswith(f'spec: spec "fifo.yaml" (looked at {fifo}): '
                            f"{REFUSED['fifo']}\n"), err
        code, _, err = cli("verify", STOP, "--controller", str(fifo))
        assert (code, err) == (2, f"Error: {fifo}: {REFUSED['fifo']}; give the controller "
                                  "incsym saved\n")


def test_a_bdd_file_pointing_at_dev_zero_is_refused_unread(tmp_path: Path) -> None:
    """Row 15: the BDD file was read up to 2 GiB (2.1 GB resident) before it was refused."""
    out = tmp_path / "o"
    assert cli("synth", STOP, "--out", str(out))[0] == 0
    bdd = (out / "stop_sign.incremental.controller.bdd.json").resolve()
    bdd.unlink()
    bdd.symlink_to("/dev/zero")
    code, _, err = cli("verify", STOP, "--out", str(out))
    assert code == 2
    assert err.endswith(f"{bdd}: is a character device, {ONLY_REGULAR}; give the strategy BDD "
                        "incsym saved\n"), err


def test_a_large_input_limit_allocates_nothing() -> None:
    """Row 11: the reader allocated the whole cap, so `--max-input-size 1T` made every
    command fail with "out of memory" on a 2 KB spec."""
    from incsym.model import load_spec

    with limits.use(limits.Limits(max_input_bytes=2**40)):
        assert load_spec(STOP).name == "stop_sign"
    with limits.use(limits.Limits(max_input_bytes=100)), \
            pytest.raises(SpecError, match="larger than the input limit of 100 bytes"):
        load_spec(STOP)


def test_a_scenario_naming_a_secret_never_quotes_it(tmp_path: Path) -> None:
    """Row 9: a scenario's `spec:` may name any readable file, and the refusal echoed its
    first line (e.g. the first line of /etc/shadow)."""
    secret = "root:$6$hunter2:19000:0:99999:7:::"
    (tmp_path / "shadow").write_text(secret + "\nbin:*:19000:0:99999:7:::\n")
    (tmp_path / "shadow.yaml").symlink_to(tmp_path / "shadow")
    (tmp_path / "config.yaml").write_text("password: root-hunter2\n")
    (tmp_path / "broken.yaml").write_text(f"{secret}\n  - [\n")
    base = Path("scenarios/yield_sign.yaml").read_text()
    for name, why in (("shadow", "is not a YAML file (the name ends in neither .yaml nor "
                                 ".yml); give the path of an incsym spec"),
                      ("shadow.yaml", "is not an incsym spec (its top level is not a mapping "
                                      "with trees:); give the path of a spec"),
                      ("config.yaml", "is not an incsym spec (its top level is not a mapping "
                                      "with trees:); give the path of a spec"),
                      ("broken.yaml", "is not readable YAML (line 3); check it with `incsym "
                                      f"spec {tmp_path / 'broken.yaml'}`")):
        sc = tmp_path / "sc.yaml"
        sc.write_text(base.replace("spec: ../specs/yield_sign.yaml", f"spec: {name}"))
        code, out, err = cli("compare", str(sc), "--trials", "2", "--out", str(tmp_path / "o"))
        assert (code, out) == (2, ""), err
        assert "hunter2" not in err and "root:" not in err
        assert err == (f"Error: {sc}:15: spec: spec \"{name}\" (looked at {tmp_path / name}) "
                       f"{why}\n")


# --- outputs ---------------------------------------------------------------------------
def test_o_writes_through_a_link_to_dev_null_and_replaces_nothing(tmp_path: Path) -> None:
    """Row 1: `-o /dev/null` (here a link to it) was renamed over by the atomic write: the
    link (as root: the device node itself) became a regular file."""
    link = tmp_path / "null"
    link.symlink_to("/dev/null")
    code, _out, err = cli("spec", STOP, "-o", str(link))
    assert (code, err) == (0, ""), err
    assert link.is_symlink() and os.readlink(link) == "/dev/null"
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["null"], "no temporary left"


def test_o_writes_through_a_fifo(tmp_path: Path) -> None:
    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)
    got: list[bytes] = []

    def read() -> None:
        fd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
        deadline = time.monotonic() + 20
        chunks = []
        while time.monotonic() < deadline:
            try:
                part = os.read(fd, 65536)
            except BlockingIOError:
                time.sleep(0.01)
                continue
            if part:
                chunks.append(part)
            elif chunks:
                break
            else:
                time.sleep(0.01)
        os.close(fd)
        got.append(b"".join(chunks))

    reader = threading.Thread(target=read)
    reader.start()
    code, _, err = cli("spec", STOP, "-o", str(fifo))
    reader.join()
    assert (code, err) == (0, ""), err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode), "the FIFO was replaced"
    assert got[0].decode() == cli("spec", STOP)[1]


def test_o_without_a_reader_gives_up(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from incsym import atomic

    monkeypatch.setattr(atomic, "FIFO_WAIT_SECONDS", 0.2)
    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)
    code, _, err = cli("spec", STOP, "-o", str(fifo))
    assert (code, err) == (2, f"Error: cannot write {fifo}: a FIFO that no process reads "
                              "(waited 0.2 s); start its reader first\n")


def test_o_follows_a_link_to_a_regular_file(tmp_path: Path) -> None:
    target = tmp_path / "real.txt"
    target.write_text("old\n")
    link = tmp_path / "link.txt"
    link.symlink_to("real.txt")
    assert cli("spec", STOP, "-o", str(link))[0] == 0
    assert link.is_symlink() and target.read_text() == cli("spec", STOP)[1]


@pytest.mark.parametrize(("kind", "why"), [
    ("socket", "it is a socket; an output file may be a regular file, a character device "
               "(such as /dev/null) or a FIFO"),
    ("loop", "a symbolic link loop; remove the link or give another file"),
    ("dangling", "a symbolic link to {tmp}/nowhere.yaml, which does not exist; remove the "
                 "link or give another file"),
])
def test_o_refuses_what_it_cannot_write(kind: str, why: str, tmp_path: Path) -> None:
    p = special(tmp_path, kind)
    before = os.lstat(p)
    code, out, err = cli("spec", STOP, "-o", str(p))
    assert (code, out) == (2, "")
    assert err == f"Error: cannot write {p}: {why.format(tmp=tmp_path)}\n"
    after = os.lstat(p)
    assert (after.st_ino, after.st_mode) == (before.st_ino, before.st_mode)


def test_an_output_set_never_replaces_a_special_file(tmp_path: Path) -> None:
    out = tmp_path / "o"
    out.mkdir()
    os.mkfifo(out / "stop_sign.incremental.controller.json")
    code, _, err = cli("synth", STOP, "--out", str(out))
    assert code == 2
    assert err.endswith(f"Error: cannot write {out / 'stop_sign.incremental.controller.json'}: "
                        "a FIFO (named pipe) is in the way; remove it or give another output "
                        "folder\n"), err
    assert stat.S_ISFIFO(os.lstat(out / "stop_sign.incremental.controller.json").st_mode)
    assert not (out / "stop_sign.incremental.controller.bdd.json").is_symlink(), \
        "no member was linked before the refusal"


def test_writing_through_does_not_block_on_a_closed_reader(tmp_path: Path) -> None:
    fifo = tmp_path / "p"
    os.mkfifo(fifo)
    fd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    os.close(fd)  # a reader came and went: a new writer must not wait forever
    from incsym import atomic

    with pytest.raises(Exception) as caught:
        old, atomic.FIFO_WAIT_SECONDS = atomic.FIFO_WAIT_SECONDS, 0.1
        try:
            atomic.atomic_write_text(fifo, "x\n")
        finally:
            atomic.FIFO_WAIT_SECONDS = old
    assert "a FIFO that no process reads" in str(caught.value)
    assert errno.ENXIO  # the errno the wait is built on
