"""The session's worker: taken from the pool, sent requests, read when it has sent something (its
handle's watcher pushes) and watched: a closed page gives it back, one over its memory or stalled is replaced,
one that died is said in the open tab.

A part of :class:`rotor_dashboard.session.DashboardSession` (one job a file; the session class puts them
together), written against the session's attributes."""

from __future__ import annotations

import time

from rotor_core.live import RunChunk

from . import protocol as msg
from .loop import on_loop
from .session_settings import merge_chunks

#: how long a session's browser must have been gone before its worker is given back [s]: the next 500 ms poll
GONE_S = 0.4


class WorkerSupervision:
    def start_worker(self) -> bool:
        """This session's worker from the pool: True when it has one, else it waits in the queue (said in the
        status) and gets one on a later poll."""
        if self.worker is None:
            self.worker = self.pool.request(self)
            if self.worker is not None and self._doc is not None and hasattr(self.worker, "watch"):
                self.worker.watch(self.poll)  # its messages are pushed: poll, from its thread, queues on the loop
            if self.worker is None:
                pos = self.pool.position(self)
                self.status = (
                    f"waiting for a simulation worker: all {self.pool.cap} are busy"
                    + (f", {pos - 1} session(s) ahead" if pos and pos > 1 else "")
                    + "; it starts when one is free"
                )
                return False
        return True

    def busy(self) -> bool:
        """A run or a study is going."""
        return self.running or any(s.running for s in self.studies.values())

    def idle_s(self) -> float:
        """How long this session has had nothing running [s] (the pool reclaims idle workers for others)."""
        if self.busy() or self._idle_since is None:
            return 0.0
        return time.perf_counter() - self._idle_since

    def give_up_worker(self, why: str) -> None:
        """Close this session's worker (the next run starts a new one). The status keeps what the last run said
        (its outcome, e.g. "run 1: done, settled") and adds the release: an idle session's worker taken for a
        waiting one had replaced the line, so the run's outcome was gone from the page (stop 41, eight pages at
        once beside a CPU hog)."""
        if self.worker is not None:
            self.pool.release(self)
            self.worker = None
            said = (self.status or "").split("; worker released (")[0]  # one release note, the newest
            note = f"worker released ({why}); the next run starts a new one"
            self.status = f"{said}; {note}" if said else note

    def _send(self, request) -> None:
        """Send a run request now, or keep it until the pool grants a worker."""
        self._last_heard = time.perf_counter()  # the stall clock starts with the request, not the last poll
        if self.start_worker():
            self._pending = None
            self.worker.send(request)
        else:
            self._pending = request

    @on_loop
    def poll(self) -> None:
        """Take what the worker has sent: called when it has sent something (its handle's watcher, queued on the
        session's loop) and every 500 ms by a periodic callback, for the watches below (a closed page, a worker
        over its memory or stalled, a queued request that can start)."""
        chunks: list[RunChunk] = []
        if not self._watch_connection():
            return
        if self.worker is None:
            if self._pending is not None and self.start_worker():
                self._last_heard = time.perf_counter()
                self.worker.send(self._pending)
                self._pending = None
                self.status = f"run {self.job}: worker started, running"
            return
        if not self.worker.alive:
            self._worker_died()
            return
        if not self._watch_memory():
            return
        messages = self.worker.messages()
        if not self._watch_stall(bool(messages)):
            return
        for m in messages:
            if isinstance(m, msg.Event) and m.job == self.job and isinstance(m.event, RunChunk):
                chunks.append(m.event)  # merged below: one stream to the browser per poll
                continue
            if chunks:
                self._on_chunk(merge_chunks(chunks))
                chunks = []
            self._dispatch(m)
        if chunks:
            self._on_chunk(merge_chunks(chunks))
        if not self.busy() and self._idle_since is None:
            self._idle_since = time.perf_counter()

    def _watch_connection(self) -> bool:
        """A session whose browser has gone (tab closed: no websocket) on two polls in a row, GONE_S apart, gives
        its worker back then, and its uploaded files go, not when the server discards the session many seconds
        later. Panel's ``reconnect``
        is off, so a closed websocket is not reopened; the second look is a margin all the same (a second's
        grace, with the 500 ms poll and a worker still importing, put a closed tab's worker at 2.07 s on CI).
        False while gone."""
        if self._connected is None or self._connected():
            self._gone_since = None
            return True
        now = time.perf_counter()
        if self._gone_since is None:
            self._gone_since = now
        elif now - self._gone_since >= GONE_S:
            if self.worker is not None or self._pending is not None:
                self._pending = None
                self.give_up_worker("the page was closed")
            from .uploads import store

            store().drop(self.session_key)  # its uploads too: a closed page does not come back (no reconnect)
        return False

    def _watch_memory(self) -> bool:
        """Stop a worker above the pool's memory limit (checked once a second); False when stopped."""
        now = time.perf_counter()
        if now - self._mem_checked < 1.0 or not self.pool.max_mb:
            return True
        self._mem_checked = now
        rss = self.worker.rss_mb()
        if rss is not None and rss > self.pool.max_mb:
            self._lose_worker(
                f"the simulation worker used {rss:.0f} MB, above this server's limit of {self.pool.max_mb:.0f} MB "
                "(ROTOR_WORKER_MAX_MB), and was stopped"
            )
            return False
        return True

    def _watch_stall(self, heard: bool) -> bool:
        """Replace a worker that stopped answering: busy, yet no message and no CPU time used for the pool's
        ``stall_s`` (a stopped or deadlocked process; a long computation uses CPU, a case waiting on a Dask
        cluster sends ticks). False when replaced."""
        now = time.perf_counter()
        if heard or not self.busy():  # the usual poll: no /proc read
            self._last_heard, self._last_cpu = now, None
            return True
        cpu = getattr(self.worker, "cpu_s", lambda: None)()
        if self._last_cpu is None or cpu is None or cpu != self._last_cpu:
            self._last_heard, self._last_cpu = now, cpu
            return True
        limit = getattr(self.pool, "stall_s", 0.0)
        if limit and now - self._last_heard > limit:
            state = getattr(self.worker, "state", lambda: "?")()
            wchan = getattr(self.worker, "waiting_in", lambda: "")()
            where = f", in {wchan}" if wchan else ""
            if "read" in wchan or "recv" in wchan:  # idle: the request this session counts as running never came
                where += ": it was waiting for a request"
            self._lose_worker(
                f"the simulation worker stopped answering: no message and no CPU time for {now - self._last_heard:.0f} "
                f"s (process state {state}{where}); it was ended and replaced"
            )
            return False
        return True

    def _worker_died(self) -> None:
        self._lose_worker(f"the simulation worker stopped unexpectedly (exit code {self.worker.exitcode})")

    def _lose_worker(self, why: str) -> None:
        """The worker is gone (died, over its memory, stalled): said in the alert, the status and the open
        study's tab; the next run or study starts a new one."""
        self.pool.release(self)
        self.worker = None
        self._last_cpu = None
        was = self.running
        self.running = False
        self._idle_since = time.perf_counter()
        kind, self.active_study = self.active_study, None
        store = self.studies.get(kind) if kind else None
        what = f"run {self.job}" if was else (f"study {store.job}" if store is not None and store.running else None)
        self.alert_text = (
            f"{why[0].upper()}{why[1:]}" + (f" during {what}" if what else "") + ("; the next run starts a new one.")
        )
        if store is not None and store.running:
            store.running = False
            store.status = f"study {store.job}: stopped after {store.points} points: {why}; Start runs it again"
        self.status = f"run {self.job}: worker lost ({why})" if was else "worker lost; the next run starts a new one"
