"""Independent cases run in parallel: local worker processes by default, or a Dask distributed cluster given
its scheduler's address, the way past one machine. Each case is a picklable function of one payload dict, so
both paths give identical numbers; sweeps (:mod:`rotor_core.sweep`), the paper's studies and the study engine
(:mod:`rotor_core.studies`) share this one runner.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as futures_wait
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .sweep import SweepResult


TLS_ENV = ("ROTOR_DASK_TLS_CA", "ROTOR_DASK_TLS_CERT", "ROTOR_DASK_TLS_KEY")


def dask_security():
    """The client's ``distributed.Security``: the certificate files ``ROTOR_DASK_TLS_CA``, ``ROTOR_DASK_TLS_CERT``
    and ``ROTOR_DASK_TLS_KEY`` (all three: Dask's TLS is mutual, the scheduler checks the client's certificate
    against the same authority), else Dask's own configuration (``distributed.comm.tls.*``, e.g. the
    ``DASK_DISTRIBUTED__COMM__TLS__CA_FILE`` variable). A file that is not there is refused naming it."""
    from distributed import Security

    ca, cert, key = (os.environ.get(name) or None for name in TLS_ENV)
    if not (ca or cert or key):
        return Security()
    for name, value in zip(TLS_ENV, (ca, cert, key)):
        if not value:
            raise ValueError(f"scheduler: {name} is not set; TLS needs all of {', '.join(TLS_ENV)}")
        if not os.path.isfile(value):
            raise ValueError(f"scheduler: {name}={value[:120]!r} is not a file")
    return Security(tls_ca_file=ca, tls_client_cert=cert, tls_client_key=key, require_encryption=True)


def plain_scheduler_warning(address: str) -> str | None:
    """A warning for a plain ``tcp://`` scheduler outside loopback (None otherwise): Dask's TCP has no
    authentication, and anyone who reaches the port runs code on every worker."""
    import ipaddress
    from urllib.parse import urlsplit

    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    if parts.scheme != "tcp" or not parts.hostname:
        return None
    try:
        loopback = parts.hostname == "localhost" or ipaddress.ip_address(parts.hostname).is_loopback
    except ValueError:
        loopback = False
    if loopback:
        return None
    return (
        f"warning: the Dask scheduler {address[:120]} is reached over plain TCP, with no encryption and no "
        "authentication: anyone who reaches its port can run code on every worker. Use tls:// with certificates "
        "(ROTOR_DASK_TLS_CA, ROTOR_DASK_TLS_CERT, ROTOR_DASK_TLS_KEY; README, 'Dask over TLS')"
    )


def check_scheduler(address: str, timeout_s: float = 3.0) -> None:
    """Fail within timeout_s, naming the address, when no Dask scheduler answers there (a plain TCP connect:
    Dask's own client waits its whole timeout and then raises an OSError that names neither), or when a
    ``tls://`` scheduler refuses this client's certificate (or it has none)."""
    import socket
    from urllib.parse import urlsplit

    parts = urlsplit(address if "://" in address else f"tcp://{address}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError:
        host = port = None
    if parts.scheme not in ("tcp", "tls") or not host or not port:
        raise ValueError(f"scheduler: cannot read {address[:120]!r}; use tcp://HOST:PORT or tls://HOST:PORT")
    security = dask_security()
    if parts.scheme == "tls" and not security.get_connection_args("client").get("ssl_context"):
        raise ValueError(
            f"scheduler: {address} speaks TLS; give this client its certificates ({', '.join(TLS_ENV)}, or Dask's "
            "distributed.comm.tls configuration)"
        )
    try:
        socket.create_connection((host, port), timeout=timeout_s).close()
    except OSError as e:
        raise ValueError(f"scheduler: nothing answers at {address} within {timeout_s:g} s ({e})") from None
    # something accepts connections there (a proxy may accept any): ask it to speak Dask
    from distributed import Client

    try:
        Client(address, timeout=f"{timeout_s:g}s", security=security).close()
    except Exception as e:  # OSError, TimeoutError, an SSL refusal, or garbage read as a frame length
        why = type(e).__name__ + (": is it a TLS scheduler? use tls://" if parts.scheme == "tcp" else "")
        if parts.scheme == "tls":
            why += ": its certificate authority and this client's certificate must match"
        raise ValueError(
            f"scheduler: {address} accepts connections but no Dask scheduler answered within {timeout_s:g} s ({why})"
        ) from None


def iter_cases(
    func: Callable[[dict], dict],
    payloads: list,
    workers: int | None = None,
    scheduler: str | None = None,
    tick_s: float | None = None,
) -> Iterator[tuple[int, dict] | None]:
    """Apply a picklable ``func`` to every payload in parallel, yielding ``(index, result)`` as each finishes
    (completion order). With ``tick_s`` it also yields None at least that often while waiting, so a caller that
    streams (the dashboard's worker) can look for a cancel; closing the generator cancels the cases not started
    (local processes are shut down, Dask futures released). The backend's name is in :func:`backend_name`.
    """
    if scheduler:
        from distributed import Client, wait

        check_scheduler(scheduler)
        with Client(scheduler, timeout="10s", security=dask_security()) as client:
            futures = client.map(func, payloads, pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            pending = set(futures)
            try:
                while pending:
                    done, pending = wait(list(pending), timeout=tick_s, return_when="FIRST_COMPLETED")
                    for fut in done:
                        yield index[fut.key], fut.result()
                    if not done:
                        yield None
            finally:
                client.cancel(list(pending))
        return
    n = _local_workers(workers, len(payloads))
    if n <= 1:
        for i, pl in enumerate(payloads):
            yield i, func(pl)
        return
    # fork is cheap and works from any script; beside other working threads (a server) forking is unsafe, so
    # spawn then (which needs the caller's script to be import-safe). Daemon helpers such as tqdm's monitor do
    # not count.
    busy = any(t is not threading.main_thread() and not t.daemon for t in threading.enumerate())
    ctx = multiprocessing.get_context("spawn" if busy else "fork")
    ex = ProcessPoolExecutor(max_workers=n, mp_context=ctx)
    finished = False
    before = set(multiprocessing.active_children())
    pool: set = set()
    try:
        futures = {ex.submit(func, pl): i for i, pl in enumerate(payloads)}
        pool = set(multiprocessing.active_children()) - before  # this pool's processes
        pending = set(futures)
        while pending:
            done, pending = futures_wait(pending, timeout=tick_s, return_when=FIRST_COMPLETED)
            for fut in done:
                yield futures[fut], fut.result()
            if not done:
                yield None
        finished = True
    finally:
        # all done: wait for the pool's threads to end (a later call must not see them and pick spawn);
        # closed early: cancel what has not started and do not wait for the cases running
        ex.shutdown(wait=finished, cancel_futures=not finished)
        if not finished:  # closed early (a Ctrl-C, a Stop): the cases running are ended, not waited for
            for proc in pool:
                if proc.is_alive():
                    proc.terminate()


def _local_workers(workers: int | None, n_payloads: int) -> int:
    return min(workers or os.cpu_count() or 1, max(n_payloads, 1))


def backend_name(workers: int | None, scheduler: str | None, n_payloads: int) -> str:
    return f"dask {scheduler}" if scheduler else f"local processes x{_local_workers(workers, n_payloads)}"


def map_cases(
    func: Callable[[dict], dict],
    payloads: list,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool | Callable | None = None,
    desc: str = "sweep",
) -> tuple[list, str]:
    """Apply a picklable ``func`` to every payload in parallel (:func:`iter_cases`); results in payload order,
    and the backend name.

    ``progress``: None, True (tqdm on stderr), or a callable ``(done, total)``.
    """
    out = [None] * len(payloads)
    bar = None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=len(payloads), unit="case", desc=desc)
    count = 0
    cases = iter_cases(func, payloads, workers, scheduler)
    try:
        for i, value in cases:
            out[i] = value
            count += 1
            if bar is not None:
                bar.update(1)
            elif callable(progress):
                progress(count, len(payloads))
    except KeyboardInterrupt as e:
        cases.close()  # the cases not finished are cancelled (processes shut down, futures released)
        raise CasesInterrupted(out) from e
    finally:
        if bar is not None:
            bar.close()
    return out, backend_name(workers, scheduler, len(payloads))


class CasesInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`map_cases`: ``results`` holds the finished cases' results (None where not finished);
    :func:`rotor_core.sweep.run_sweep` raises it with ``table``, the finished cases' table marked partial."""

    def __init__(self, results: list, table: SweepResult | None = None) -> None:
        super().__init__()
        self.results, self.table = results, table
