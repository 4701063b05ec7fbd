"""Ctrl-C, recognised however it arrives.

A KeyboardInterrupt raised while numba's compiled kernel runs comes back as a ``SystemError`` whose context is the
KeyboardInterrupt; code that records a failed case and goes on (a sweep, a study) must not take that for the
case's failure.
"""

from __future__ import annotations


def interrupted(e: BaseException | None) -> bool:
    """Whether an exception is, or was caused by, a KeyboardInterrupt (its cause and context chains)."""
    seen = set()
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return True
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return False


def reraise_interrupt(e: BaseException) -> None:
    """Raise KeyboardInterrupt if ``e`` was one in disguise; else return (the caller records the failure)."""
    if interrupted(e):
        raise KeyboardInterrupt from e
