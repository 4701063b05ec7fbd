"""The server process's garbage collector, kept off the event loop's critical path.

A full (generation-2) collection walks every tracked object. After Panel, Bokeh, scipy and rotor_core are
imported the server holds ~250 thousand of them that live as long as the process, and every full collection
walked them all inside whatever callback triggered it: measured 120-710 ms on this 2-core machine (gc callbacks
in the served process), one of them made `/liveness` take 956 ms in CI during a run. ``gc.freeze()`` moves the
objects alive at that moment into the permanent generation, which collections skip; objects made later (each
session's) are collected as before. It is called once per process, at the first session, so no session's own
objects are frozen."""

from __future__ import annotations

import gc

_frozen = False


def freeze_startup_heap() -> int:
    """Collect once, then freeze what survives (the imported modules); later calls do nothing.
    Returns how many objects are frozen."""
    global _frozen
    if not _frozen:
        gc.collect()
        gc.freeze()
        _frozen = True
    return gc.get_freeze_count()
