"""Session entry points change Bokeh sources only inside a callback Bokeh runs holding the document's lock
(app/loop.py), against a real Bokeh ``ServerSession``.

Called on the loop without the lock (how Panel handles a click that comes with a pending browser change), a
source change raised ``_pending_writes should be non-None`` and ended the Run button's request half made (CI,
stop 29). Called under the lock but elsewhere (Bokeh 3.10 runs locked callbacks on an executor thread, so the
loop's thread is no sign of the lock either way), the old thread test queued it again. Each entry point must be
queued, run exactly once holding the lock, and run in place, with its result, when a queued one calls it."""

import asyncio
import threading
import weakref

from bokeh.document import Document
from bokeh.models import ColumnDataSource
from bokeh.server.session import ServerSession
from rotor_dashboard.loop import on_loop
from tornado.ioloop import IOLoop


class _Entry:
    def __init__(self, doc):
        self._doc = doc
        self._build_thread = threading.get_ident()  # as attach_document records it
        self.source = ColumnDataSource(dict(x=[1.0]))
        doc.add_root(self.source)
        self.calls = []
        self.session = None

    @on_loop
    def clear(self, tag):
        # Bokeh keeps _pending_writes a list exactly while it holds the lock; a change without it raises
        self.calls.append((tag, self.session._pending_writes is not None))
        self.source.data = dict(x=[])
        return tag

    @on_loop
    def outer(self):
        self.calls.append(("outer", self.clear("nested")))  # in place, with its result


class _Context:  # the part of Bokeh's BokehSessionContext that the session reads
    def __init__(self, session):
        self.session = session


def _served():
    doc = Document()
    entry = _Entry(doc)  # the page is built before a session serves it
    session = ServerSession("test-session", doc, io_loop=IOLoop.current())
    entry.session = session
    context = _Context(session)
    doc._session_context = weakref.ref(context)
    return entry, session, context


async def _until(condition) -> None:
    for _ in range(100):
        await asyncio.sleep(0.01)
        if condition():
            return


def test_every_entry_point_is_queued_and_runs_once_holding_the_lock():
    async def scenario():
        entry, session, _context = _served()
        assert entry.clear("unlocked") is None  # on the loop without the lock: queued, not run
        assert entry.calls == []
        await _until(lambda: entry.calls)
        assert entry.calls == [("unlocked", True)] and entry.source.data["x"] == []
        returned = await session.with_document_locked(lambda: entry.clear("under the lock"))
        assert returned is None  # under the lock but not in a queued entry point: queued as well
        await _until(lambda: len(entry.calls) == 2)
        assert entry.calls[1] == ("under the lock", True)
        entry.outer()
        await _until(lambda: len(entry.calls) == 4)
        assert entry.calls[2:] == [("nested", True), ("outer", "nested")]
        await asyncio.sleep(0.05)
        assert len(entry.calls) == 4  # each ran once
        session.destroy()

    asyncio.run(scenario())


def test_a_session_without_a_document_runs_at_once():
    entry = _Entry(Document())
    entry._doc = None  # a script's or a unit test's session
    entry.session = type("Unlocked", (), {"_pending_writes": None})()
    assert entry.clear("script") == "script" and entry.calls == [("script", False)]


def test_while_the_page_is_built_its_thread_runs_calls_in_place_and_no_other_does():
    """Before a session serves the document (the page's build, where a link's machine is set up), a call on the
    building thread runs at once; queued, it came after the first run had started and replaced it. Another
    thread's call is queued even then."""
    entry = _Entry(Document())
    entry.session = type("Unserved", (), {"_pending_writes": None})()
    assert entry.clear("building") == "building"
    other = []
    t = threading.Thread(target=lambda: other.append(entry.clear("elsewhere")))
    t.start()
    t.join()
    assert other == [None] and [c[0] for c in entry.calls] == ["building"]
