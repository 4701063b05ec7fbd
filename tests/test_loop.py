"""Session entry points change Bokeh sources only while their document's lock is held (app/loop.py).

Against a real Bokeh ``ServerSession``: called on the loop's thread without the lock (how Panel handles a click
that comes with a pending browser change), a change to a source raised ``_pending_writes should be non-None``
and ended the Run button's request half made (CI, stop 29); ``on_loop`` must queue it instead, and run it at
once when the lock is held."""

import asyncio
import threading
import weakref

from bokeh.document import Document
from bokeh.models import ColumnDataSource
from bokeh.server.session import ServerSession
from rotor_dashboard.loop import holds_document_lock, on_loop
from tornado.ioloop import IOLoop


class _Entry:
    def __init__(self, doc):
        self._doc = doc
        self._loop_thread = threading.get_ident()
        self.source = ColumnDataSource(dict(x=[1.0]))
        doc.add_root(self.source)
        self.calls = []

    @on_loop
    def clear(self, tag):
        self.source.data = dict(x=[])  # raises without the lock once a session serves the document
        self.calls.append(tag)
        return tag


class _Context:  # the part of Bokeh's BokehSessionContext that the check reads
    def __init__(self, session):
        self.session = session


def _served():
    doc = Document()
    entry = _Entry(doc)  # the page is built before a session serves it
    session = ServerSession("test-session", doc, io_loop=IOLoop.current())
    context = _Context(session)
    doc._session_context = weakref.ref(context)
    return entry, session, context


def test_a_call_on_the_loop_without_the_lock_is_queued_and_runs_with_it():
    async def scenario():
        entry, session, _context = _served()
        doc = entry._doc
        assert not holds_document_lock(doc)
        assert entry.clear("unlocked") is None  # queued, not run: running it here raised
        assert entry.calls == []
        for _ in range(20):
            await asyncio.sleep(0.01)
            if entry.calls:
                break
        assert entry.calls == ["unlocked"] and entry.source.data["x"] == []

        async def locked():
            return await session.with_document_locked(lambda: (holds_document_lock(doc), entry.clear("locked")))

        held, returned = await locked()
        assert held and returned == "locked"  # under the lock: at once, with its result
        assert entry.calls == ["unlocked", "locked"]
        session.destroy()

    asyncio.run(scenario())


def test_a_document_not_yet_served_is_changed_at_once():
    doc = Document()
    entry = _Entry(doc)
    assert holds_document_lock(doc)
    assert entry.clear("building") == "building"
