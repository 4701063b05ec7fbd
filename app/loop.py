"""Where a dashboard session's code runs: on the server's event loop, with its state and Bokeh sources.

Bokeh server callbacks run on the loop holding the document's lock; with ``panel serve --num-threads N`` Panel
runs onload callbacks, periodic callbacks and widget watchers on a thread pool instead, where a Bokeh source
changed directly raises ``RuntimeError: _pending_writes should be non-None when we have a document lock`` (and
races the loop's own updates). Long exports go the other way, off the loop (views.download_button).
"""

from __future__ import annotations

import functools
import threading


def on_loop(method):
    """Run a session entry point on the session's event loop (Bokeh server callbacks hold the document lock
    there). Called from another thread (Panel's thread pool under ``--num-threads``: onload, periodic callbacks,
    widget watchers), the call is queued with ``Document.add_next_tick_callback`` and returns None; a Bokeh
    source changed on a pool thread raises ``_pending_writes should be non-None`` or races the loop's updates.
    A session without a document (tests, scripts) runs the call at once."""

    @functools.wraps(method)
    def wrapper(self, *args, **kw):
        doc = self._doc
        if doc is None or threading.get_ident() == self._loop_thread:
            return method(self, *args, **kw)
        doc.add_next_tick_callback(functools.partial(method, self, *args, **kw))
        return None

    return wrapper
