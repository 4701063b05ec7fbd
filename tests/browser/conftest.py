"""Fixtures for the browser suite (defined in browser_helpers, which the tests also import helpers from).

Every page the suite opens blocks and records any request that is not to loopback; a test during which one
was made fails, whatever it asserted (the dashboard must work with no network at all)."""

import pytest
from browser_helpers import EXTERNAL_REQUESTS, browser, server  # noqa: F401


@pytest.fixture(autouse=True)
def no_external_requests():
    EXTERNAL_REQUESTS.clear()
    yield
    assert EXTERNAL_REQUESTS == [], f"requests to external hosts: {sorted(set(EXTERNAL_REQUESTS))[:5]}"
