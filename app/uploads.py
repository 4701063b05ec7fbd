"""The files a session leaves on this server (uploaded model files, their bearing-panel edits, foundation records):
one bounded store per server process, one folder per session.

* Nothing is written before it has been checked in memory (the callers check; :meth:`UploadStore.put` only
  stores), so a refused file leaves nothing behind.
* Quotas: :data:`MAX_SESSION_FILES` files and :data:`MAX_SESSION_BYTES` per session, :data:`MAX_SERVER_BYTES` for
  the whole server; a file past one is refused in one line naming it.
* A session's folder goes when the session ends (:meth:`UploadStore.drop`); the whole store when the server stops
  (at exit, and on SIGTERM, which a container's stop sends); a store left by a server that was killed is swept
  when the next one starts (its folder name carries its process id).
* The server's paths stay on the server: :func:`public` turns them into file names in what a session downloads.
"""

from __future__ import annotations

import atexit
import os
import re
import shutil
import signal
import tempfile
import threading
import time
from pathlib import Path

from rotor_core.atomic import atomic_open

MAX_SESSION_FILES = 20
MAX_SESSION_BYTES = 2_000_000
MAX_SERVER_BYTES = 200_000_000
PREFIX = "rotor-uploads-"
#: folders of older versions (no process id in their names), swept when a day old
_LEGACY = ("rotor-models-*", "rotor-records")


class QuotaError(ValueError):
    """A file past a session's or the server's quota (one line, naming the limit)."""


def safe_stem(name: str, default: str) -> str:
    """A file name's stem reduced to letters, digits, '_', '.' and '-' (at most 60 characters)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", Path(name or default).stem)[:60].strip("._") or default


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def sweep_stale(temp: Path | None = None) -> list[Path]:
    """Remove the stores of server processes no longer running (and older versions' folders a day old); the
    folders removed."""
    temp = Path(temp or tempfile.gettempdir())
    gone = []
    for folder in temp.glob(PREFIX + "*"):
        m = re.match(re.escape(PREFIX) + r"(\d+)-", folder.name)
        if folder.is_dir() and m and int(m.group(1)) != os.getpid() and not _alive(int(m.group(1))):
            shutil.rmtree(folder, ignore_errors=True)
            gone.append(folder)
    for pattern in _LEGACY:
        for folder in temp.glob(pattern):
            if folder.is_dir() and time.time() - folder.stat().st_mtime > 86400:
                shutil.rmtree(folder, ignore_errors=True)
                gone.append(folder)
    return gone


class UploadStore:
    """One per server process (:func:`store`); thread-safe."""

    def __init__(self, temp: Path | None = None) -> None:
        self._lock = threading.Lock()
        self._temp = temp
        self._root: Path | None = None
        self._bytes: dict[str, dict[Path, int]] = {}  # session -> {file: bytes}

    @property
    def root(self) -> Path:
        with self._lock:
            if self._root is None:
                sweep_stale(self._temp)
                self._root = Path(tempfile.mkdtemp(prefix=f"{PREFIX}{os.getpid()}-", dir=self._temp))
            return self._root

    def folder(self, session: str) -> Path:
        return self.root / session

    def put(self, session: str, relative: str, data: bytes) -> Path:
        """Store ``data`` (already checked) as ``relative`` in the session's folder; its path. The same file
        again costs nothing."""
        path = self.folder(session) / relative
        with self._lock:
            mine = self._bytes.setdefault(session, {})
            if path in mine:
                return path
            if len(mine) >= MAX_SESSION_FILES:
                raise QuotaError(
                    f"this session has stored {len(mine)} files, the most it may (reload the page for a new session)"
                )
            if sum(mine.values()) + len(data) > MAX_SESSION_BYTES:
                raise QuotaError(
                    f"this session's files would pass {MAX_SESSION_BYTES // 1000:,} kB, the most it may store"
                )
            total = sum(sum(f.values()) for f in self._bytes.values())
            if total + len(data) > MAX_SERVER_BYTES:
                raise QuotaError(f"this server holds {total // 1000:,} kB of uploads, its limit; try again later")
            path.parent.mkdir(parents=True, exist_ok=True)
            with atomic_open(path, "wb") as fh:
                fh.write(data)
            mine[path] = len(data)
        return path

    def owns(self, session: str, path: str | Path) -> bool:
        """``path`` is a file this session stored."""
        with self._lock:
            return Path(path) in self._bytes.get(session, {})

    def drop(self, session: str) -> None:
        """The session has ended: its files go."""
        with self._lock:
            self._bytes.pop(session, None)
            root = self._root
        if root is not None:
            shutil.rmtree(root / session, ignore_errors=True)

    def close(self) -> None:
        """The server stops: the whole store goes."""
        with self._lock:
            root, self._root = self._root, None
            self._bytes.clear()
        if root is not None:
            shutil.rmtree(root, ignore_errors=True)


_store: UploadStore | None = None
_store_lock = threading.Lock()


def store() -> UploadStore:
    """This server process's store, removed at exit and on SIGTERM."""
    global _store
    with _store_lock:
        if _store is None:
            _store = UploadStore()
            atexit.register(_store.close)
            _on_sigterm(_store.close)
        return _store


def _on_sigterm(cleanup) -> None:
    """Run ``cleanup`` on SIGTERM, then end as SIGTERM would (a handler already set is chained to instead)."""
    if threading.current_thread() is not threading.main_thread():
        return
    previous = signal.getsignal(signal.SIGTERM)

    def handler(signum, frame):
        cleanup()
        if callable(previous):
            previous(signum, frame)
        else:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            os.kill(os.getpid(), signal.SIGTERM)

    try:
        signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread's interpreter
        pass


def public(value, root: Path | None = None):
    """``value`` (a result's params, spec or rows: dicts, lists, strings) with every path under this server's
    temporary folder replaced by its file name: what a session downloads names no server path."""
    temp = str(root or tempfile.gettempdir()).rstrip(os.sep) + os.sep
    if isinstance(value, str):
        return Path(value).name if value.startswith(temp) else value
    if isinstance(value, dict):
        return {k: public(v, root) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(public(v, root) for v in value)
    return value


def scrub_text(text: str) -> str:
    """``text`` (a rendered report) with every path into this server's upload stores cut to its file name."""
    temp = re.escape(tempfile.gettempdir().rstrip(os.sep) + os.sep)
    return re.sub(temp + r"(?:rotor-uploads-|rotor-models-|rotor-records)[^\s\"'<>&]*/([^/\s\"'<>&]+)", r"\1", text)
