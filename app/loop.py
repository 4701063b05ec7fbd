"""Where a dashboard session's code runs: in a callback the session's Bokeh server runs holding the document's
lock, so that its state and Bokeh sources change in one place at a time.

Panel calls the session from many places that do not hold that lock: its thread pool under ``panel serve
--num-threads N`` (onload, periodic callbacks, widget watchers), the worker handle's watcher thread, and, on the
loop itself, the task in which it handles a click that came with a pending browser change (a number typed, then
Run at once). A Bokeh source changed there raises ``_pending_writes should be non-None when we have a document
lock`` or races the server's own updates; in the click's case it ended the Run button's request half made (CI,
stop 29). Nor is the loop's thread a sign of the lock: Bokeh 3.10 runs locked callbacks on an executor thread,
and under 3.9 an unlocked task runs on the loop. So every entry point is queued with
``Document.add_next_tick_callback`` (whose callbacks Bokeh runs holding the lock, on whichever thread) and runs
at once only inside such a queued call: a nested entry point (the Run button's ``run_now`` calling
``start_run``) then runs in place, with its result. So does one called while the page is built, on the thread
building it, before a session serves the document (nothing to send, nobody else holds it): a shared link's
machine is set up there, and queued it came after the first run had started, which it then replaced. Long
exports go the other way, off the loop (views.download_button).
"""

from __future__ import annotations

import functools
import threading

_inside = threading.local()  # .doc: the document whose queued entry point this thread is running


def _run_locked(doc, method, obj, args, kw):
    """A queued entry point, run by Bokeh holding ``doc``'s lock: entry points it calls run in place. Panel's
    current document is ``doc`` meanwhile: a component made here (a study view built when its tab first opens)
    takes its stylesheets from the server, not Panel's CDN, which Panel falls back to with no current document."""
    from panel.io.state import set_curdoc

    outer = getattr(_inside, "doc", None)
    _inside.doc = doc
    try:
        with set_curdoc(doc):
            return method(obj, *args, **kw)
    finally:
        _inside.doc = outer


def _building(obj, doc) -> bool:
    """The page is being built: no Bokeh session serves ``doc`` yet, and this is the thread that attached it."""
    context = doc.session_context
    served = context is not None and getattr(context, "session", None) is not None
    return not served and threading.get_ident() == getattr(obj, "_build_thread", None)


def on_loop(method):
    """Run a session entry point holding its document's lock: queued with ``add_next_tick_callback`` (the call
    returns None), unless it is called from inside a queued entry point of the same document or while the page
    is built (see above), where it runs at once and returns its result. A session without a document (tests,
    scripts) runs the call at once."""

    @functools.wraps(method)
    def wrapper(self, *args, **kw):
        doc = self._doc
        if doc is None or getattr(_inside, "doc", None) is doc or _building(self, doc):
            return method(self, *args, **kw)
        doc.add_next_tick_callback(functools.partial(_run_locked, doc, method, self, args, kw))
        return None

    return wrapper
