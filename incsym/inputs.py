"""Reading input files: regular files only, within a size cap, and which files were read.

Every file incsym reads as an input (specs, scenarios, traces, gr1c and slugs
files, saved controllers and certificates, batch items) goes through
`read_file`:

* the path is followed through symbolic links; a dangling link and a link
  loop are refused by name;
* anything but a regular file is refused before a byte is read: a FIFO
  (which would block until some process writes into it), a socket, a
  character or block device (``/dev/zero`` never ends) and a folder. The file
  is opened with ``O_NONBLOCK`` and checked again on the open descriptor, so a
  FIFO put in its place after the first check cannot block either;
* at most ``cap + 1`` bytes are read, in chunks, so a generous cap costs
  nothing on a small file, and a regular file whose size is already over the
  cap is refused without reading it.

While `guarding()` is active (the command line holds it for every command),
the identity (device, inode) of every input read is recorded; `incsym.atomic`
refuses to replace such a file with an output, so ``incsym spec S.yaml -o
S.yaml`` cannot destroy its own input.

A refusal is an `InputProblem` (its `code` says which, `detail` says why in
words); callers turn it into their own error class (`SpecError` for YAML
inputs, `ControllerFileError` for controllers).
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
from collections.abc import Iterator
from pathlib import Path

CHUNK = 1024 * 1024


class InputProblem(Exception):
    """An input that cannot be read; `code` is one of `CODES`, `detail` the words."""

    CODES = ("missing", "dangling", "loop", "folder", "special", "large", "unreadable")

    def __init__(self, code: str, detail: str) -> None:
        assert code in self.CODES, code
        super().__init__(detail)
        self.code = code
        self.detail = detail


def special_kind(mode: int) -> str | None:
    """What a file of `mode` is when it is not a regular file ("a FIFO", ...), else None."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"  # pragma: no cover - no other kinds on POSIX


def _stat_problem(path: Path, exc: OSError) -> InputProblem:
    if exc.errno == errno.ENOENT:
        if os.path.islink(path):
            return InputProblem("dangling", f"a symbolic link to {os.readlink(path)}, which "
                                "does not exist")
        return InputProblem("missing", "no such file")
    if exc.errno == errno.ELOOP:
        return InputProblem("loop", "a symbolic link loop (too many levels of symbolic links)")
    if exc.errno == errno.ENOTDIR:
        return InputProblem("missing", "no such file (a part of the path is not a folder)")
    return InputProblem("unreadable", f"cannot read file: {exc.strerror or exc}")


def _refuse_special(mode: int) -> None:
    kind = special_kind(mode)
    if kind == "a folder":
        raise InputProblem("folder", "is a folder")
    if kind is not None:
        raise InputProblem("special", f"is {kind}, not a regular file; incsym reads its "
                           "inputs from regular files only")


def check_file(path: Path) -> os.stat_result:
    """The `os.stat` of `path` if it is a regular file (links followed), else `InputProblem`.

    Reads nothing: for code that only needs to know an input is usable.
    """
    try:
        st = os.stat(path)
    except OSError as exc:
        raise _stat_problem(path, exc) from None
    _refuse_special(st.st_mode)
    return st


def read_file(path: Path, cap: int) -> bytes:
    """The bytes of the regular file `path`, at most `cap` of them (see the module).

    Raises `InputProblem` (code ``large`` when the file holds more than `cap`
    bytes: the first ``cap + 1`` are never all held for a file whose size says so).
    """
    check_file(path)  # a FIFO is refused before open() could block on it
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0) | \
        getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise _stat_problem(path, exc) from None
    try:
        st = os.fstat(fd)
        _refuse_special(st.st_mode)  # replaced between the two checks
        if st.st_size > cap:
            raise InputProblem("large", f"larger than {cap} bytes ({st.st_size} bytes)")
        _record(st)
        chunks: list[bytes] = []
        total = 0
        while total <= cap:
            try:
                part = os.read(fd, min(CHUNK, cap + 1 - total))
            except OSError as exc:
                raise InputProblem("unreadable", f"cannot read file: "
                                   f"{exc.strerror or exc}") from None
            if not part:
                break
            chunks.append(part)
            total += len(part)
        if total > cap:
            raise InputProblem("large", f"larger than {cap} bytes")
        return b"".join(chunks)
    finally:
        os.close(fd)


# --- which files are inputs of the running command ----------------------------------
_INPUTS: set[tuple[int, int]] | None = None


@contextlib.contextmanager
def guarding() -> Iterator[None]:
    """Record every input read in the block (see the module); blocks nest."""
    global _INPUTS
    outer = _INPUTS
    _INPUTS = set() if outer is None else outer
    try:
        yield
    finally:
        _INPUTS = outer


def _record(st: os.stat_result) -> None:
    if _INPUTS is not None:
        _INPUTS.add((st.st_dev, st.st_ino))


def note_input(path: Path) -> None:
    """Record `path` as an input (for files read by other means, e.g. a library)."""
    if _INPUTS is not None:
        with contextlib.suppress(OSError):
            _record(os.stat(path))


def is_input(st: os.stat_result) -> bool:
    """Whether the file of `st` was read as an input under `guarding()`."""
    return _INPUTS is not None and (st.st_dev, st.st_ino) in _INPUTS
