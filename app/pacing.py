"""Pages built one at a time, with the server's other work let in before each.

A page is built on the server's loop (Bokeh runs the app script in the GET: 0.35 s here, the whole session's
models), and the loop serves nothing else meanwhile. Eight tabs opened at once were eight builds back to back
(8 x 1.0 s before the study views were built late), and ``/liveness`` and every open page's clicks waited behind
all of them: 4.74 s measured. Here each page's session is made under one lock, after a short pause on the loop
(:data:`BREATH_S`), so a health check, a Stop click or a chunk of results waits for one build at most, never for
the queue of them.

Installed at the server's start by the ``rotor_dashboard.downloads`` plugin (the README's command, serve.sh and
the tests load it). It wraps Panel's ``DocHandler.get_session`` (Panel's GET handler; authentication and Panel's
own session reuse stay inside it); with a Panel that has no such method it does nothing.
"""

from __future__ import annotations

import asyncio
import functools
import inspect

BREATH_S = 0.02  # the loop's turn before each build: pending requests and messages are served first
_lock: asyncio.Lock | None = None


def install() -> bool:
    """Pace page builds (once per process); whether Panel's handler was found."""
    try:
        from panel.io.server import DocHandler
    except ImportError:
        return False
    original = getattr(DocHandler, "get_session", None)  # async, behind tornado's @authenticated (a plain def)
    if original is None:
        return False
    if getattr(original, "_paced", False):
        return True

    @functools.wraps(original)
    async def get_session(self, *args, **kwargs):
        global _lock
        if _lock is None:
            _lock = asyncio.Lock()  # made on the server's loop, by the first page's request
        async with _lock:
            await asyncio.sleep(BREATH_S)
            session = original(self, *args, **kwargs)
            return (await session) if inspect.isawaitable(session) else session

    get_session._paced = True
    DocHandler.get_session = get_session
    return True
