"""Downloads served as files over HTTP, not pushed through the page's websocket.

A ``FileDownload`` widget sends its file base64-encoded through the websocket, written by the server's loop: a
35 MB CSV held every session's callbacks (and ``/liveness``) for about a second. Here an export is made on a
thread, written whole (``rotor_core.atomic``) into this server's download folder under an unguessable token, and
the browser fetches it from ``/rotor-downloads/<token>/<name>``, which Tornado streams in chunks.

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

from rotor_core.atomic import atomic_open

ROUTE = "/rotor-downloads"
LIFETIME_S = 600.0  # a download link works this long
FOLDER = tempfile.mkdtemp(prefix="rotor-downloads-")  # one per server process, removed when it ends
atexit.register(shutil.rmtree, FOLDER, True)
_served = False


def served() -> bool:
    """Whether this server was started with the plugin (its route exists)."""
    return _served


def publish(data: bytes, filename: str) -> str:
    """Write ``data`` as ``filename`` under a new token; the page-relative URL that downloads it."""
    _expire()
    token = secrets.token_urlsafe(24)
    os.makedirs(os.path.join(FOLDER, token))
    with atomic_open(os.path.join(FOLDER, token, filename), "wb") as fh:
        fh.write(data)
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
    """A published file, as an attachment, never cached."""

    def set_extra_headers(self, path: str) -> None:
        self.set_header("Content-Disposition", f"attachment; filename*=UTF-8''{quote(os.path.basename(path))}")
        self.set_header("Cache-Control", "no-store")
        self.set_header("X-Content-Type-Options", "nosniff")


def __getattr__(name: str):
    """``ROUTES``, read by ``panel serve --plugins``: reading it marks the route as served."""
    global _served
    if name == "ROUTES":
        _served = True
        return [(rf"{ROUTE}/(.*)", DownloadHandler, {"path": FOLDER})]
    raise AttributeError(name)
