"""BLAS threads: one per process unless told otherwise.

The eigenproblems and least-squares solves here are on ~100x100 matrices, far too small for threaded BLAS to
help; OpenBLAS's spinning threads instead stall when another process keeps a core busy (issue 7 measured
``campbell --points 41`` at 2.7 s idle, 88-127 s beside one busy process, 2.45 s with one BLAS thread).
So every command-line entry point, sweep worker and dashboard worker calls :func:`single_blas_thread`
(threadpoolctl), and ``ROTOR_CORE_BLAS_THREADS=N`` raises the limit for whoever wants it.
"""

from __future__ import annotations

import os

ENV = "ROTOR_CORE_BLAS_THREADS"


def blas_threads() -> int:
    """The limit in force: ROTOR_CORE_BLAS_THREADS if set (a whole number >= 1), else 1."""
    text = os.environ.get(ENV, "1")
    try:
        n = int(text)
    except ValueError:
        raise ValueError(f"{ENV} must be a whole number >= 1, got {text!r}") from None
    if n < 1:
        raise ValueError(f"{ENV} must be a whole number >= 1, got {text!r}")
    return n


def single_blas_thread(limit: int | None = None) -> object:
    """Limit BLAS and OpenMP thread pools of this process (default: :func:`blas_threads`). Returns the
    threadpoolctl limiter (usable as a context manager to restore the previous limits)."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=limit or blas_threads())
