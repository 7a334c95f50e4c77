"""incsym's one disk cache: saved controllers (data only: nothing read from it runs code).

Location: ``$INCSYM_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/incsym``, else
``~/.cache/incsym``. Setting ``INCSYM_CACHE_DIR`` to the empty string turns
the cache off (nothing is read or written). Nothing else incsym writes lives
outside the output folder a command is given.

Every entry is published atomically: written in a private temporary folder
inside the cache, then renamed into place. Concurrent runs that build the
same entry both succeed; one rename wins and the other run's copy is
removed. A damaged or foreign entry is removed (`discard`) and rebuilt; the
cache holds data only (JSON), so nothing read from it can run code, and a
controller read from it is verified before it is used
(`incsym.assess.run._from_cache`). Keys are content
hashes, so a changed spec, variant, semantics or incsym version never meets
a stale entry; old entries are never needed again and may be deleted at any
time (``rm -rf ~/.cache/incsym``).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

ENV = "INCSYM_CACHE_DIR"


def cache_dir() -> Path | None:
    """The cache folder (not created here), or None when the cache is off."""
    explicit = os.environ.get(ENV)
    if explicit is not None:
        return Path(explicit).expanduser() if explicit.strip() else None
    xdg = os.environ.get("XDG_CACHE_HOME", "").strip()
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "incsym"


def entry(kind: str, key: str) -> Path | None:
    """Where the entry `key` of `kind` (a subfolder) lives, if the cache is on."""
    root = cache_dir()
    return None if root is None else root / kind / key


@contextlib.contextmanager
def publishing(final: Path) -> Iterator[Path]:
    """Yield a private folder to fill; on success it becomes `final` atomically.

    If another run published `final` first, this run's folder is discarded.
    Errors propagate (the folder is removed); callers treat an `OSError` as
    "not cached" and carry on.
    """
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=str(final.parent), prefix=f".{final.name}."))
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())
        # a failure means another run published `final` meanwhile: keep theirs
        with contextlib.suppress(OSError):
            os.rename(tmp, final)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def discard(final: Path) -> None:
    """Remove the entry `final` (renamed aside first, so a reader that resolved it keeps
    its files and a new entry can take the name at once); errors are ignored."""
    trash = final.with_name(f".{final.name}.discarded-{os.getpid()}-{time.monotonic_ns()}")
    try:
        os.rename(final, trash)
    except OSError:
        with contextlib.suppress(OSError):
            final.unlink()  # a file or a link, not a folder
        return
    shutil.rmtree(trash, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
