"""Downloads served as files over HTTP, not pushed through the page's websocket.

A ``FileDownload`` widget sends its file base64-encoded through the websocket, written by the server's loop: a
35 MB CSV held every session's callbacks (and ``/liveness``) for about a second. Here an export is written whole
(``rotor_core.atomic``), by the session's worker process for a run's or study's files, into this server's download
folder under an unguessable token, and the browser fetches it from ``/rotor-downloads/<token>/<name>``, which
Tornado streams in chunks.

The route comes from this module as a Panel plugin: serve with ``--plugins rotor_dashboard.downloads`` (the
README's command, scripts/serve.sh and the tests do). The token (192 random bits, given only to the session that
asked) is the file's only key: the login does not guard this route. Files are removed after
``LIFETIME_S``.
"""

from __future__ import annotations

import atexit
import os
import secrets
import shutil
import tempfile
import time
from urllib.parse import quote

import tornado.web

ROUTE = "/rotor-downloads"
LIFETIME_S = 600.0  # a download link works this long
FOLDER = tempfile.mkdtemp(prefix="rotor-downloads-")  # one per server process, removed when it ends
atexit.register(shutil.rmtree, FOLDER, True)


def _server_start() -> None:
    """What a server does as it starts, run when ``panel serve --plugins`` reads ``ROUTES`` (its main thread,
    before the loop; never when a module merely imports this one):

    * the upload store's removal at exit and on SIGTERM (a handler cannot be set from a session's thread), and
      the stores of servers that were killed swept;
    * the pool's warm worker started: the first page's first run does not wait for a process to start;
    * page builds paced, one at a time with the loop's turn before each (app/pacing.py);
    * the page's modules imported: the first page's build (on the loop) took 1.2 s of imports and first uses,
      three times a later page's.
    """
    import importlib

    from .pacing import install as pace_page_builds
    from .uploads import store, sweep_stale
    from .worker import warm_start

    store()
    sweep_stale()
    warm_start()
    pace_page_builds()
    for name in ("session", "views", "study_views", "bearing_panel", "kinds", "links"):
        importlib.import_module(f"rotor_dashboard.{name}")
    importlib.import_module("rotor_core.report.figures")


_served = False


def served() -> bool:
    """Whether this server was started with the plugin (its route exists)."""
    return _served


def publish(filename: str, write) -> str:
    """Have ``write(path)`` write ``filename`` (whole or not at all) under a new token; the page-relative URL
    that downloads it."""
    _expire()
    token = secrets.token_urlsafe(24)
    os.makedirs(os.path.join(FOLDER, token))
    write(os.path.join(FOLDER, token, filename))
    return f".{ROUTE}/{token}/{quote(filename)}"


def _expire() -> None:
    now = time.time()
    for token in os.listdir(FOLDER):
        path = os.path.join(FOLDER, token)
        try:
            if now - os.path.getmtime(path) > LIFETIME_S:
                shutil.rmtree(path, ignore_errors=True)
        except OSError:
            pass


class DownloadHandler(tornado.web.StaticFileHandler):
    """A published file, as an attachment, never cached, never compressed."""

    def get_content_type(self) -> str:
        # Not text/csv or text/html: Panel 1.10+ turns on Tornado's compress_response, which gzips text responses
        # on the server's loop as they are written (a 35 MB CSV held /liveness 2.3 s, a report 0.85 s). The
        # browser names the file from Content-Disposition.
        return "application/octet-stream"

    def set_extra_headers(self, path: str) -> None:
        self.set_header("Content-Disposition", f"attachment; filename*=UTF-8''{quote(os.path.basename(path))}")
        self.set_header("Cache-Control", "no-store")
        self.set_header("X-Content-Type-Options", "nosniff")


def __getattr__(name: str):
    """``ROUTES``, read by ``panel serve --plugins``: reading it marks the route as served."""
    global _served
    if name == "ROUTES":
        if not _served:
            _served = True
            _server_start()
        return [(rf"{ROUTE}/(.*)", DownloadHandler, {"path": FOLDER})]
    raise AttributeError(name)
