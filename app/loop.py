"""Where a dashboard session's code runs: on the server's event loop, holding its document's lock, with its state
and Bokeh sources.

Bokeh server callbacks run on the loop holding the document's lock; with ``panel serve --num-threads N`` Panel
runs onload callbacks, periodic callbacks and widget watchers on a thread pool instead, where a Bokeh source
changed directly raises ``RuntimeError: _pending_writes should be non-None when we have a document lock`` (and
races the loop's own updates). The loop's thread is not enough either: a button clicked while a change from the
browser is still pending (a number typed, Enter, then Run at once; more often on a busy machine) is handled by
Panel in a task on the loop *without* the lock, and the same error ended the Run button's request half made
(CI, stop 29). Long exports go the other way, off the loop (views.download_button).
"""

from __future__ import annotations

import functools
import threading


def holds_document_lock(doc) -> bool:
    """Whether the caller may change ``doc``'s models now: it is not served yet (no session: nothing to send), or
    its Bokeh session holds the document lock. Bokeh keeps ``ServerSession._pending_writes`` a list exactly while
    the lock is held (its stated invariant, checked in ``_document_patched``); there is no public query, and
    tests/test_loop.py pins this against a real ServerSession."""
    context = doc.session_context
    session = getattr(context, "session", None) if context is not None else None
    return session is None or getattr(session, "_pending_writes", None) is not None


def on_loop(method):
    """Run a session entry point on the session's event loop holding the document lock (where Bokeh server
    callbacks run). Called from another thread (Panel's thread pool under ``--num-threads``: onload, periodic
    callbacks, widget watchers) or on the loop without the lock (Panel's handling of a click that came with a
    pending change), the call is queued with ``Document.add_next_tick_callback`` and returns None. A session
    without a document (tests, scripts) runs the call at once."""

    @functools.wraps(method)
    def wrapper(self, *args, **kw):
        doc = self._doc
        if doc is None or (threading.get_ident() == self._loop_thread and holds_document_lock(doc)):
            return method(self, *args, **kw)
        doc.add_next_tick_callback(functools.partial(method, self, *args, **kw))
        return None

    return wrapper
