"""Fixtures for the browser suite (defined in browser_helpers, which the tests also import helpers from).

Every page the suite opens blocks and records any request that is not to loopback; a test during which one
was made fails, whatever it asserted (the dashboard must work with no network at all). So does a test during
which a server wrote a traceback to its log: an exception in a callback on the server's loop is invisible in the
page (the Run button's request ended half made and the page waited; stop 29) until it is looked for here."""

import os

import pytest
from browser_helpers import EXTERNAL_REQUESTS, SERVER_LOGS, browser, server, server_log_tracebacks  # noqa: F401


@pytest.fixture(autouse=True)
def no_external_requests():
    EXTERNAL_REQUESTS.clear()
    yield
    assert EXTERNAL_REQUESTS == [], f"requests to external hosts: {sorted(set(EXTERNAL_REQUESTS))[:5]}"


@pytest.fixture(autouse=True)
def no_server_tracebacks():
    offsets = {p: os.path.getsize(p) for p in SERVER_LOGS if os.path.exists(p)}
    yield
    found = server_log_tracebacks(offsets)
    assert not found, f"{len(found)} traceback(s) in the server's log during this test; the last:\n{found[-1]}"
