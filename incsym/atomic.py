"""Atomic outputs: single files, and sets of files published together.

Single files (`atomic_path`, `atomic_write_text`; ``-o FILE``) are written to a
temporary file beside the target and renamed over it, so a reader sees the old
file or the new one, never a part. What is never renamed over (`output_target`):
a character device or a FIFO is written through (``-o /dev/null``, ``-o
/dev/stdout`` and ``-o >(gzip > x.gz)`` work, and the device node stays a device
node); a symbolic link is followed (its target is replaced, the link stays);
a socket, a block device, a folder, a dangling link or a link loop is refused,
and so is a file the command reads as an input (`incsym.inputs.guarding`).
An existing regular file is replaced, as ``cc -o`` and ``sort -o`` do.

An output set (`OutputSet`) is the files of one result that belong together:
compare's results.json, trials.csv and figures; a controller's header and BDD.
They are written into a private run folder ``DIR/.incsym/<set>/<run>/`` and
published by one atomic rename: the symbolic link ``DIR/.incsym/<set>/current``
is replaced by one that points at the new run folder. Each file is reached as
``DIR/<file>``, a relative symbolic link to ``.incsym/<set>/current/<file>``, so
every documented path keeps working and always resolves into one complete set:
the previous one until the rename, the new one after it. A run that crashes or
is killed before the rename leaves the previous set untouched, plus an
unpublished run folder that a later publish deletes; nothing it leaves can make
a later run fail.

Publishing takes an exclusive lock (``flock`` on ``DIR/.incsym/lock``), so
concurrent runs into one DIR publish one after the other and never remove
each other's files; a reader that needs a consistent pair of files
(`Controller.load`) resolves ``current`` once under a shared lock. The
previous set is kept for readers that resolved it a moment ago; older run
folders are deleted. Nothing is written outside DIR. A member's place
``DIR/<file>`` is replaced only when it is absent, a symbolic link or a regular
file that is not an input of the command: a FIFO, device, socket or folder
there is refused by name.

Files get the usual permissions (0666 less the umask), not mkstemp's 0600.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import shutil
import stat
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from types import TracebackType

from incsym.errors import OutputError
from incsym.processes import held

STATE_DIR = ".incsym"
CURRENT = "current"
_PUBLISHED = ".published"
_STALE_SECONDS = 24 * 3600


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _why(exc: OSError) -> str:
    return exc.strerror or str(exc)


def ensure_dir(path: Path, what: str = "output folder") -> Path:
    """Create the folder `path` (and its parents) or raise an `OutputError` naming it."""
    if path.is_symlink() and not path.exists():
        raise OutputError(f"{what} {path}: a symbolic link to {os.readlink(path)}, which does "
                          "not exist; remove the link or give another folder")
    if path.exists() and not path.is_dir():
        raise OutputError(f"{what} {path}: exists and is not a folder; give a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError(f"{what} {path}: cannot create it: a file or dangling link is in "
                          "its way") from None
    except OSError as exc:
        raise OutputError(f"{what} {path}: cannot create it: {_why(exc)}") from None
    return path


def check_writable(path: Path, what: str = "output folder") -> Path:
    """Prove that the folder `path` exists, or could be created, and takes new files.

    Creates nothing: the nearest existing folder on the way is checked with
    `os.access` (and for a read-only file system), so a run that fails later
    leaves no empty output folder behind.
    """
    if path.is_symlink() and not path.exists():
        raise OutputError(f"{what} {path}: a symbolic link to {os.readlink(path)}, which does "
                          "not exist; remove the link or give another folder")
    probe = path
    while not probe.exists() and not probe.is_symlink():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        if probe == path:
            raise OutputError(f"{what} {path}: exists and is not a folder; give a folder")
        raise OutputError(f"{what} {path}: cannot create it: {probe} is not a folder")
    if probe.is_symlink() and not probe.exists():
        raise OutputError(f"{what} {path}: cannot create it: {probe} is a symbolic link to "
                          f"{os.readlink(probe)}, which does not exist")
    if not os.access(probe, os.W_OK | os.X_OK):
        reason = "Permission denied"
        with contextlib.suppress(OSError, AttributeError):
            if os.statvfs(probe).f_flag & os.ST_RDONLY:
                reason = "Read-only file system"
        verb = "cannot write there" if probe == path else f"cannot create it in {probe}"
        raise OutputError(f"{what} {path}: {verb}: {reason}")
    return path


#: How long a FIFO given as -o FILE may go without a reader before the write is given up.
FIFO_WAIT_SECONDS = 10.0
_FD_PATH = re.compile(r"/dev/fd/([0-9]+)|/proc/(?:self|[0-9]+)/fd/([0-9]+)")
_STREAMS = {"/dev/stdout": 1, "/dev/stderr": 2}


def _own_fd(path: Path) -> int | None:
    """The descriptor of this process that `path` names (``/dev/stdout``, ``/dev/fd/N``,
    ``/proc/self/fd/N``), else None."""
    text = os.path.normpath(str(path))
    if text in _STREAMS:
        return _STREAMS[text]
    m = _FD_PATH.fullmatch(text)
    if m is None:
        return None
    if text.startswith("/proc/") and not text.startswith(("/proc/self/",
                                                          f"/proc/{os.getpid()}/")):
        return None
    return int(m.group(1) or m.group(2))


def output_target(path: Path) -> tuple[str, Path]:
    """How the output file `path` is written: ``("replace", where)`` or ``("through", path)``.

    * a new file, or an existing regular file: written beside it and renamed over
      it (``where``: the file itself, a symbolic link's target when `path` is a
      link, so the link stays);
    * a character device (``/dev/null``, a terminal) or a FIFO, and any path that
      names one of this process's descriptors (``/dev/stdout``, ``/dev/fd/N``):
      written through (opened for writing, never replaced);
    * refused (`OutputError`): an empty name, a folder, a socket, a block device,
      a dangling link, a link loop, and a file this command reads as an input
      (`incsym.inputs.guarding`).
    """
    from incsym.inputs import is_input, special_kind

    if not str(path):
        raise OutputError("an empty output file name; give a file")
    if _own_fd(path) is not None:
        return "through", path
    try:
        st = os.stat(path)
    except FileNotFoundError:
        if os.path.islink(path):
            raise OutputError(f"cannot write {path}: a symbolic link to {os.readlink(path)}, "
                              "which does not exist; remove the link or give another file"
                              ) from None
        return "replace", path
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise OutputError(f"cannot write {path}: a symbolic link loop; remove the link or "
                              "give another file") from None
        raise OutputError(f"cannot write {path}: {_why(exc)}") from None
    kind = special_kind(st.st_mode)
    if kind is None:
        if is_input(st):
            raise OutputError(f"cannot write {path}: it is an input of this command; write "
                              "the output to another file")
        return "replace", Path(os.path.realpath(path)) if os.path.islink(path) else path
    if stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode):
        return "through", path
    if kind == "a folder":
        raise OutputError(f"cannot write {path}: it is a folder")
    raise OutputError(f"cannot write {path}: it is {kind}; an output file may be a regular "
                      "file, a character device (such as /dev/null) or a FIFO")


def _open_through(path: Path) -> tuple[int, bool]:
    """A descriptor to write `path` through, and whether it is this process's own."""
    own = _own_fd(path)
    if own is not None:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        return own, True
    flags = os.O_WRONLY | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
    deadline = time.monotonic() + FIFO_WAIT_SECONDS
    while True:
        try:
            # O_NONBLOCK: a FIFO without a reader fails with ENXIO instead of blocking
            fd = os.open(path, flags | os.O_NONBLOCK)
            break
        except OSError as exc:
            if exc.errno != errno.ENXIO or time.monotonic() > deadline:
                if exc.errno == errno.ENXIO:
                    raise OutputError(f"cannot write {path}: a FIFO that no process reads "
                                      f"(waited {FIFO_WAIT_SECONDS:g} s); start its reader "
                                      "first") from None
                raise OutputError(f"cannot write {path}: {_why(exc)}") from None
            time.sleep(0.05)
    os.set_blocking(fd, True)
    return fd, False


def _write_through(path: Path, data_file: Path) -> None:
    """Copy `data_file` into `path` (a device, a FIFO or a descriptor of this process)."""
    fd, own = _open_through(path)
    try:
        with open(data_file, "rb") as src:
            while chunk := src.read(1024 * 1024):
                view = memoryview(chunk)
                while view:
                    view = view[os.write(fd, view):]
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {_why(exc)}") from None
    finally:
        if not own:
            os.close(fd)


@contextlib.contextmanager
def atomic_path(path: Path, suffix: str = "") -> Iterator[Path]:
    """Yield a temporary path; on success its content becomes `path` (`output_target`).

    A regular file is replaced atomically by a rename (a reader sees the old
    file or the new one); a device or FIFO is written through from a private
    temporary folder. Any failure to create, write or rename is an
    `OutputError` naming `path` (never the hidden temporary file).
    """
    how, where = output_target(path)
    if how == "through":
        private = tempfile.mkdtemp(prefix="incsym-out-")
        try:
            tmp = Path(private) / f"output{suffix}"
            tmp.touch()
            yield tmp
            _write_through(path, tmp)
        finally:
            shutil.rmtree(private, ignore_errors=True)
        return
    ensure_dir(where.parent)
    try:
        fd, tmp_name = tempfile.mkstemp(dir=str(where.parent), prefix=f".{where.name}.",
                                        suffix=suffix)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {_why(exc)}") from None
    os.close(fd)
    try:
        try:
            yield Path(tmp_name)
            os.chmod(tmp_name, 0o666 & ~_umask())
            how, again = output_target(path)  # the target may have changed meanwhile
            if how != "replace" or again != where:
                raise OutputError(f"cannot write {path}: it changed while the output was "
                                  "written; run the command again")
            os.replace(tmp_name, where)
        except OSError as exc:
            raise OutputError(f"cannot write {path}: {_why(exc)}") from None
    finally:
        if os.path.exists(tmp_name):
            os.unlink(tmp_name)


def atomic_write_text(path: Path, text: str) -> None:
    """Write `text` to `path` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


# --- output sets ---------------------------------------------------------------
@contextlib.contextmanager
def locked(out_dir: Path, exclusive: bool) -> Iterator[None]:
    """Hold the lock of `out_dir`'s output sets (shared for readers).

    A reader of a folder without output sets, or one it cannot write, reads
    without the lock.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    lock = out_dir / STATE_DIR / "lock"
    try:
        flags = (os.O_RDWR | os.O_CREAT) if exclusive else os.O_RDONLY
        fd = os.open(lock, flags, 0o666)
    except OSError as exc:
        if exclusive:
            raise OutputError(f"output folder {out_dir}: cannot lock it: {_why(exc)}") from None
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
        yield
    finally:
        os.close(fd)


def resolve_member(path: Path) -> Path:
    """The real file behind `path` (a set member's link resolves into one run folder)."""
    return Path(os.path.realpath(path))


def _host() -> str:
    # os.uname's nodename is what gethostname(2) returns on Linux, without importing
    # socket (about 4 ms of each CLI run that saves)
    if hasattr(os, "uname"):
        name = os.uname().nodename
    else:  # pragma: no cover - not Linux
        import socket

        name = socket.gethostname()
    return "".join(c if c.isalnum() else "-" for c in name)[:40] or "host"


class OutputSet:
    """Files written privately, then published into `out_dir` at once (see the module)."""

    def __init__(self, out_dir: Path, name: str) -> None:
        if not name or "/" in name or name.startswith("."):
            raise ValueError(f"bad output set name {name!r}")
        self.out_dir = out_dir
        self.name = name
        self.base = out_dir / STATE_DIR / name
        check_writable(out_dir)
        self._run: Path | None = None
        self._created: list[Path] = []
        self.members: list[str] = []
        self.published = False

    @property
    def run(self) -> Path:
        """The private run folder (created on first use)."""
        if self._run is None:
            # the folders this set creates, outermost first: a discarded set removes
            # those that are still empty, so a stopped first run leaves no folder
            for d in (self.out_dir, self.out_dir / STATE_DIR, self.base):
                if not d.exists() and not d.is_symlink():
                    self._created.append(d)
            ensure_dir(self.out_dir)
            ensure_dir(self.base)
            try:
                with held():  # no stop between creating the folder and recording it
                    self._run = Path(tempfile.mkdtemp(dir=str(self.base),
                                                      prefix=f"run-{_host()}-{os.getpid()}-"))
            except OSError as exc:
                raise OutputError(f"output folder {self.out_dir}: cannot write there: "
                                  f"{_why(exc)}") from None
            os.chmod(self._run, 0o777 & ~_umask())
        return self._run

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if not self.published:
            self.discard()

    def path(self, filename: str) -> Path:
        """Where to write the member `filename` (a plain file name) before publishing."""
        if not filename or "/" in filename or filename.startswith(".") or \
                filename == STATE_DIR:
            raise ValueError(f"bad member name {filename!r}")
        if filename not in self.members:
            self.members.append(filename)
        return self.run / filename

    def write_text(self, filename: str, text: str) -> Path:
        p = self.path(filename)
        try:
            p.write_text(text, encoding="utf-8")
        except OSError as exc:
            raise OutputError(f"cannot write {self.out_dir / filename}: {_why(exc)}") from None
        return p

    def final(self, filename: str) -> Path:
        """The path by which readers reach the member `filename`."""
        return self.out_dir / filename

    def discard(self) -> None:
        """Remove the private run folder, and the folders it alone created if empty."""
        if self._run is not None:
            shutil.rmtree(self._run, ignore_errors=True)
        for d in reversed(self._created):
            try:
                d.rmdir()  # only when empty: another run may be using it
            except OSError:
                break
        self._created = []

    def publish(self) -> list[Path]:
        """Make the members the current set of `out_dir`; return their reader paths."""
        mode = 0o666 & ~_umask()
        try:
            for f in self.members:
                p = self.run / f
                os.chmod(p, mode)
                _fsync(p)
            _fsync(self.run)
            # signals held: a stop (Ctrl-C, SIGTERM, --timeout) that came between the
            # swap of `current` and `published` made the caller discard the folder that
            # `current` had just come to name, leaving every link of DIR dangling
            with locked(self.out_dir, exclusive=True), held():
                for f in self.members:  # refused before any link changes
                    _check_place(self.out_dir / f)
                old = _current(self.base)
                for f in self.members:
                    _link(self.out_dir / f, f"{STATE_DIR}/{self.name}/{CURRENT}/{f}")
                _link(self.base / CURRENT, self.run.name)
                _fsync(self.base)
                self.published = True
                # marked only now, under the lock: a publisher cleaning up never
                # mistakes a run folder that is still to be published for an old one
                (self.run / _PUBLISHED).touch()
                if old is not None and old != self.run.name:
                    for f in _members(self.base / old) - set(self.members):
                        _unlink_ours(self.out_dir / f, self.name)
                _clean(self.base, keep={self.run.name, old})
        except OSError as exc:
            raise OutputError(f"cannot publish into {self.out_dir}: {_why(exc)}") from None
        return [self.final(f) for f in self.members]


def _fsync(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _current(base: Path) -> str | None:
    try:
        target = os.readlink(base / CURRENT)
    except OSError:
        return None
    return target if (base / target).is_dir() else None


def _members(run: Path) -> set[str]:
    try:
        return {p.name for p in run.iterdir() if not p.name.startswith(".")}
    except OSError:
        return set()


def _check_place(at: Path) -> os.stat_result | None:
    """The `os.lstat` of `at` (None: absent) if a member's link may replace what is there:
    a symbolic link, or a regular file that is not an input; else an `OutputError`."""
    from incsym.inputs import is_input, special_kind

    try:
        st = os.lstat(at)
    except FileNotFoundError:
        return None
    if stat.S_ISLNK(st.st_mode):
        return st
    kind = special_kind(st.st_mode)
    if kind == "a folder":
        raise OutputError(f"cannot write {at}: a folder is in the way")
    if kind is not None:
        raise OutputError(f"cannot write {at}: {kind} is in the way; remove it or give "
                          "another output folder")
    if is_input(st):
        raise OutputError(f"cannot write {at}: it is an input of this command; give "
                          "another output folder")
    return st


def _link(at: Path, target: str) -> None:
    """Make `at` a symbolic link to `target`, replacing what is there atomically
    (only a link or a regular file that is not an input: `_check_place`)."""
    st = _check_place(at)
    if st is not None and stat.S_ISLNK(st.st_mode) and os.readlink(at) == target:
        return
    tmp = at.with_name(f".{at.name}.link-{os.getpid()}-{time.monotonic_ns()}")
    try:
        os.symlink(target, tmp)
    except OSError as exc:
        if exc.errno in (errno.EPERM, errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOTSUP):
            raise OutputError(f"output folder {at.parent}: its file system does not support "
                              "symbolic links, which incsym uses to publish a set of files "
                              "at once; give a folder on another file system") from None
        raise
    try:
        os.replace(tmp, at)
    finally:
        if tmp.is_symlink():
            tmp.unlink()


def _unlink_ours(at: Path, name: str) -> None:
    """Remove `at` if it is this set's link (never a file or link someone else made)."""
    with contextlib.suppress(OSError):
        if at.is_symlink() and os.readlink(at).startswith(f"{STATE_DIR}/{name}/{CURRENT}/"):
            at.unlink()


def _clean(base: Path, keep: set[str | None]) -> None:
    """Delete run folders that are neither `keep` nor in progress in a live process."""
    host = _host()
    now = time.time()
    with contextlib.suppress(OSError):
        for entry in list(base.iterdir()):
            if not entry.name.startswith("run-") or entry.name in keep or not entry.is_dir():
                continue
            if (entry / _PUBLISHED).exists() or _abandoned(entry, host, now):
                shutil.rmtree(entry, ignore_errors=True)


def _abandoned(run: Path, host: str, now: float) -> bool:
    """Whether the unpublished run folder `run` belongs to no live process."""
    parts = run.name.split("-")
    try:
        pid = int(parts[-2])
    except (IndexError, ValueError):
        return True
    if "-".join(parts[1:-2]) != host:
        try:
            return now - run.stat().st_mtime > _STALE_SECONDS
        except OSError:
            return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except OSError:
        return False
    return False
