"""Fixtures for the browser suite (defined in browser_helpers, which the tests also import helpers from)."""

from browser_helpers import browser, server  # noqa: F401
