"""Files written whole or not at all.

Every output (a run's NPZ, a sweep's table, a study's file, a report, a PDF, a JSON) is written to a temporary file
in the same folder and renamed over the target only when complete: an interrupted write (Ctrl-C, a full disk, a
killed process) leaves the old file or none, never a truncated one that looks like a result. The rename is atomic
on POSIX within one file system, which the same folder guarantees.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[str]:
    """A temporary path beside ``path`` (same extension: numpy adds ``.npz`` to a name without it) that becomes
    ``path`` when the block ends without an exception; on any exception (KeyboardInterrupt included) it is
    removed and ``path`` is untouched."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    stem, ext = os.path.splitext(os.path.basename(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{stem}.", suffix=f".partial{ext}")
    os.close(fd)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a result file gets the usual permissions
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.remove(tmp)
        raise


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w", **kw):
    """``open(path, mode)`` written through :func:`atomic_path` (text modes default to UTF-8)."""
    if "b" not in mode:
        kw.setdefault("encoding", "utf-8")
    with atomic_path(path) as tmp, open(tmp, mode, **kw) as fh:
        yield fh
        fh.flush()
        os.fsync(fh.fileno())
