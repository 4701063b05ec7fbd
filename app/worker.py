"""The simulation worker: one process per browser session, moving :mod:`rotor_core.live` events over a pipe.

Why a process per session: simulations are CPU-bound Python/numba work, so threads would stall the server's
event loop (Panel's concurrency docs); a process also gives "latest wins" for free (the worker looks at its pipe
between events and drops a run as soon as a newer request arrives) and a closed tab simply terminates its
process, so memory does not grow over sessions. The worker is started (and its numba kernel loaded) when a
browser connects, so the first run does not pay for it; :class:`WorkerPool` caps how many run at once. This
module is only process, pipe and cancellation: what a run computes is :func:`rotor_core.live.live_run`; the
messages are :mod:`rotor_dashboard.protocol`.
"""

from __future__ import annotations

import atexit
import contextlib
import multiprocessing as mp
import os
import sys
import threading
import time
import traceback

from . import protocol as msg


class _Preempted(Exception):
    """A newer request (or a cancel of this job) arrived while a run was going: drop the run."""


class _Stopped(_Preempted):
    """A cancel of this job (the Stop button): end the run keeping what it computed."""


class _Runner:
    def __init__(self, conn) -> None:
        self.conn = conn
        self.pending = None
        self.last_result = None  # (job, result) of the last finished (or stopped) run
        self.last_study: dict = {}  # kind -> (job, result) of the last finished (or stopped) study of that kind
        self.job = None  # the job being forwarded
        self._interrupt = None  # a Stop or newer request seen inside long work, raised at the next check

    def send(self, message) -> None:
        self.conn.send(message)

    def check(self, job: int) -> None:
        """Between events: a newer request or a cancel of this job preempts the run; an export request is
        answered on the spot and the run goes on."""
        if self._interrupt is not None:  # seen inside long work (interrupt_requested): raised at the next event
            seen, self._interrupt = self._interrupt, None
            raise seen
        while self.conn.poll():
            m = self.conn.recv()
            if isinstance(m, msg.Cancel):
                if m.job == job:
                    raise _Stopped()
                continue
            if isinstance(m, msg.ExportRequest):
                self.export(m)
                continue
            self.pending = m  # latest wins: keep only the newest request
            raise _Preempted()

    def interrupt_requested(self, job: int) -> bool:
        """Inside work that runs long between two events (a harmonic-balance point): whether a Stop of this job or
        a newer request has come, which the next :meth:`check` then raises."""
        if self._interrupt is None:
            try:
                self.check(job)
            except (_Stopped, _Preempted) as e:
                self._interrupt = e
        return self._interrupt is not None

    def export(self, m: msg.ExportRequest) -> None:
        """Write the run's (or study's) file that ``m`` asks for, if this worker holds that job's result."""
        held = self.last_study.get(m.study) if m.study else self.last_result
        source = m.source if m.source is not None else held[1] if held and held[0] == m.job else None
        if source is None:
            self.send(msg.Exported(m.token, missing=True))
            return
        try:
            write_export(m.kind, source, m.path, study=m.study is not None, pinned=m.pinned)
        except Exception as e:  # a full disk, a figure that fails: said in the page; the worker lives on
            self.send(msg.Exported(m.token, error=f"{type(e).__name__}: {e}"))
            return
        self.send(msg.Exported(m.token))

    def run(self, request: msg.Run) -> None:
        from rotor_core import RotorParams
        from rotor_core.live import RunOptions, live_run

        self._forward(request.job, live_run(RotorParams(**request.params), RunOptions(**request.options)))

    def study(self, request: msg.Study) -> None:
        from rotor_core import RotorParams
        from rotor_core.studies import Context, run_study, study_spec

        ctx = Context(
            workers=request.workers,
            scheduler=request.scheduler,
            interrupt=lambda: self.interrupt_requested(request.job),
        )
        events = run_study(RotorParams(**request.params), study_spec(**request.spec), ctx)
        self._forward(request.job, events)

    def _forward(self, job: int, events) -> None:
        """Send each event of a live run or study, looking at the pipe between them; Stop throws StopRun in
        (the generator ends with what it has, which is sent), a newer request closes it."""
        from rotor_core.live import StopRun

        self.job = job
        try:
            for event in events:
                self._keep(event)
                self.send(msg.Event(job, event))
                try:
                    self.check(job)
                except _Stopped:  # Stop: the run ends with what it has (shown and exportable), then Cancelled
                    final = events.throw(StopRun())
                    self._keep(final)
                    self.send(msg.Event(job, final))
                    raise
        finally:
            events.close()

    def _keep(self, event) -> None:
        """Remember a finished run or study (with its job) for its exports."""
        from rotor_core.live import RunDone
        from rotor_core.studies import StudyDone

        if isinstance(event, RunDone):
            self.last_result = (self.job, event.result)
        elif isinstance(event, StudyDone):
            self.last_study[event.kind] = (self.job, event.result)

    def batch(self, request: msg.Batch) -> None:
        from rotor_core import RotorParams, Simulation
        from rotor_core.analysis import every_kth

        for i, (label, values) in enumerate(request.items):
            sim = Simulation(RotorParams(**values))
            for _ in sim.stream(request.run_s - request.window_s, chunk_s=0.05):
                self.check(request.job)
            c = sim.advance_time(request.window_s)
            x, y = every_kth(3000, c.values[:, 0], c.values[:, 1])
            self.send(
                msg.BatchItem(
                    request.job, label, x, y, i, len(request.items), sim.failed_at_s if sim.finished_badly else None
                )
            )
            self.check(request.job)
        self.send(msg.BatchDone(request.job))

    def serve(self) -> None:
        import rotor_core.live  # noqa: F401  (scipy.signal: ~0.3 s to import, now rather than at the first run)
        import rotor_core.modal  # noqa: F401
        from rotor_core import RotorParams, Simulation, single_blas_thread

        single_blas_thread()
        Simulation(RotorParams.preset("paper")).advance(10)  # load the compiled kernel now, not at the first run
        self.send(msg.Ready(os.getpid()))
        while True:
            m = self.pending or self.conn.recv()
            self.pending = None
            if isinstance(m, msg.Stop):
                return
            if isinstance(m, msg.ExportRequest):
                self.export(m)
                continue
            handler = {msg.Run: self.run, msg.Batch: self.batch, msg.Study: self.study}.get(type(m))
            if handler is None:
                continue  # a cancel for a run that already ended
            self._interrupt = None  # (one seen as the last job ended belongs to it)
            try:
                handler(m)
            except _Preempted:
                self.send(msg.Cancelled(m.job))
            except Exception as e:  # reported to the session, the worker lives on
                self.send(msg.Failed(m.job, f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=3)}"))


def write_export(kind: str, source, path: str, study: bool = False, pinned=None) -> None:
    """A run's (``SimulationResult``) or study's (result dict) file of ``kind`` ("csv", "npz", "report";
    "compare": the comparison report of ``pinned``, A, and ``source``, B) at ``path``, written whole or not at
    all. Reports are made in the worker, not the server: a Panel server process adds Panel's CDN stylesheets to
    every Bokeh document it renders, which breaks offline use."""
    from dataclasses import replace

    from rotor_core.atomic import atomic_open

    from .uploads import public, scrub_text

    if kind in ("report", "compare"):  # drawn from the server's files (the model), then their paths cut to names
        if kind == "compare":
            _comparison_report(pinned, source, path, study)
        else:
            from rotor_core.report import run_report
            from rotor_core.studies import study_report

            (study_report if study else run_report)(source, path)
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
        if scrub_text(text) != text:
            with atomic_open(path, "w") as fh:
                fh.write(scrub_text(text))
        return
    source = public(source) if study else replace(source, params=public(source.params))  # no server path
    if kind == "csv" and study:
        from rotor_core.studies import study_csv

        with atomic_open(path, "w", newline="") as fh:
            fh.write(study_csv(source))
    elif kind == "csv":
        source.save_csv(path)
    elif kind == "npz" and study:
        from rotor_core.studies import study_npz

        study_npz(source, path)
    elif kind == "npz":
        source.save(path)
    else:
        raise ValueError(f"no export of kind {kind!r}")


def _comparison_report(a, b, path: str, study: bool) -> None:
    """The page's comparison report: A (pinned) and B (the result shown), both runs or both studies."""
    if study:
        from rotor_core.studies.report import study_comparison_report

        study_comparison_report(a, b, path, "pinned", "the last study")
        return
    from rotor_core.analysis import steady_state
    from rotor_core.analysis.compare import measure_rows
    from rotor_core.model.diff import configuration_differences
    from rotor_core.report.compare import run_comparison_report

    from .comparison import RUN_MEASURES

    sa, sb = steady_state(a), steady_state(b)
    measures = measure_rows(sa.to_dict(), sb.to_dict(), RUN_MEASURES)
    differences = configuration_differences(a.params, b.params)
    run_comparison_report(path, a, sa, b, sb, measures, differences, ("pinned", "the run shown"))


def worker_main(conn, nice: int = 0) -> None:
    if nice:
        try:
            os.nice(nice)
        except OSError:
            pass
    try:
        _Runner(conn).serve()
    except (EOFError, BrokenPipeError, KeyboardInterrupt):
        pass
    # done (Stop, or the session's end of the pipe gone): leave without the interpreter's finalisation, which
    # takes 0.5-0.8 s with numba and scipy loaded (measured) and would outlast close()'s first wait, so a closed
    # tab's worker got SIGTERM; nothing is left to write (exports are written whole before they are answered)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


_LIVE: set = set()
_MAIN_LOCK = threading.Lock()


@contextlib.contextmanager
def _main_script_hidden():
    """Start a spawned child without re-running the server's main script in it. Spawn re-runs ``__main__`` in the
    child by its path when it was started as a script: the ``panel`` console script (the README's command), whose
    imports bring Panel into the worker, and with Panel imported the worker's offline reports came out referring to
    Panel's extension files (``python -m panel`` is not re-run: spawn skips ``*.__main__`` modules). The worker needs
    nothing from the main script: its code is ``rotor_dashboard.worker``, an installed module."""
    main = sys.modules.get("__main__")
    if main is None or getattr(main, "__spec__", None) is not None or not hasattr(main, "__file__"):
        yield
        return
    with _MAIN_LOCK:
        path = main.__file__
        del main.__file__
        try:
            yield
        finally:
            main.__file__ = path


class WorkerHandle:
    """The server side of one session's worker process."""

    # One BLAS thread per worker, set for the child before it starts (spawn copies the environment; the worker
    # also limits its pools with threadpoolctl): OpenBLAS's spinning threads slowed every process several-fold.
    CHILD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

    def __init__(self, nice: int = 0) -> None:
        ctx = mp.get_context("spawn")  # the server has threads: never fork it
        self.conn, child = ctx.Pipe(duplex=True)
        self.process = ctx.Process(target=worker_main, args=(child, nice), daemon=True, name="rotor-worker")
        saved = {k: os.environ.get(k) for k in self.CHILD_ENV}
        os.environ.update(self.CHILD_ENV)
        try:
            with _main_script_hidden():
                self.process.start()
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        child.close()
        self.ready = False
        self._stash: list = []  # messages read while waiting for a reply, handed out by messages()
        self._answers: dict = {}  # token -> an export's answer, whichever reader took it off the pipe
        # the pipe has one reader at a time: the session's poll (on the server's loop) and an export request
        # (on a thread) both read it; each holds this for the reads of messages already there, never for a wait
        self._read_lock = threading.Lock()
        self._drained = threading.Event()  # set by messages() once it has read what the watcher saw arrive
        self._closed = False
        _LIVE.add(self)

    #: at most this many pushes a second: each makes a Bokeh update for the browser (chunks are merged per read),
    #: so the update rate stays the old 100 ms poll's, with eight or fifty sessions on two cores, while a
    #: message that comes after a quiet spell (a run's first chunk, its end) is read at once
    PUSHES_PER_S = 10

    def watch(self, notify) -> None:
        """Call ``notify()`` (from a thread of this handle's) whenever a message is waiting, so that its owner
        reads at once instead of polling (issue 17: results pushed to the session). The watcher only waits for
        the pipe to be readable; the reading stays with :meth:`messages`, on the owner's side, and the next push
        waits until it has read (or a second, should a push have been lost)."""

        def loop() -> None:
            while not self._closed:
                try:
                    ready = self.conn.poll(0.5)
                except (EOFError, OSError):
                    ready = True  # the pipe is gone: one last push lets the owner see the worker's end
                if not ready:
                    continue
                self._drained.clear()
                try:
                    notify()
                except Exception:  # the owner's document is gone: nobody to tell any more
                    return
                if self.conn.closed or not self.process.is_alive():
                    return
                self._drained.wait(1.0)
                time.sleep(1.0 / self.PUSHES_PER_S)

        threading.Thread(target=loop, name="rotor-worker-watch", daemon=True).start()

    def send(self, message) -> bool:
        try:
            self.conn.send(message)
            return True
        except (BrokenPipeError, OSError):
            return False

    def request_export(self, request: msg.ExportRequest, timeout: float) -> msg.Exported | None:
        """Send ``request`` and wait for its answer, which either reader may take off the pipe (other messages
        are kept for :meth:`messages`); None: no answer (the worker is gone, or silent for ``timeout`` s)."""
        if not self.send(request):
            return None
        t0 = time.time()
        while time.time() - t0 < timeout:
            answer = self._answers.pop(request.token, None)
            if answer is not None:
                return answer
            # wait without the lock: holding it through the wait starved the session's poll on the server's loop
            # (a lock is not fair) for as long as the worker took, 2.3 s for a 35 MB CSV
            try:
                readable = self.conn.poll(0.05)
            except (EOFError, OSError):
                return None
            if readable:
                with self._read_lock:
                    try:
                        if self.conn.poll():
                            self._route(self.conn.recv(), self._stash)
                    except (EOFError, OSError):
                        return None
            elif not self.alive:
                return None
        return None

    def _route(self, m, out: list) -> None:
        """A message read off the pipe: an export's answer is kept for its waiter, anything else goes to ``out``."""
        if isinstance(m, msg.Exported):
            self._answers[m.token] = m
        else:
            if isinstance(m, msg.Ready):
                self.ready = True
            out.append(m)

    def messages(self, limit: int = 200) -> list:
        with self._read_lock:
            out, self._stash = self._stash, []
            try:
                while len(out) < limit and self.conn.poll():
                    self._route(self.conn.recv(), out)
            except (EOFError, OSError):
                pass
        self._drained.set()
        return out

    @property
    def alive(self) -> bool:
        return self.process.is_alive()

    @property
    def exitcode(self) -> int | None:
        return self.process.exitcode

    def rss_mb(self) -> float | None:
        """The worker's resident memory [MB] (Linux /proc; None elsewhere or once it has ended)."""
        try:
            with open(f"/proc/{self.process.pid}/statm") as fh:
                return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
        except (OSError, ValueError, IndexError, TypeError):
            return None

    def _stat(self) -> list[str] | None:
        try:
            with open(f"/proc/{self.process.pid}/stat") as fh:
                return fh.read().rsplit(")", 1)[1].split()  # after "(comm)", which may hold spaces
        except (OSError, IndexError, TypeError):
            return None

    def cpu_s(self) -> float | None:
        """CPU time the worker has used [s] (Linux /proc; None elsewhere or once it has ended)."""
        f = self._stat()
        return None if f is None else (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")

    def state(self) -> str:
        """The process state letter (R running, S sleeping, T stopped, Z zombie; ? unknown)."""
        f = self._stat()
        return f[0] if f else "?"

    def waiting_in(self) -> str:
        """The kernel function the worker sleeps in (Linux /proc wchan; "" unknown or running): a worker waiting
        in a socket read is idle, waiting for a request, not stuck in a computation or a send."""
        try:
            with open(f"/proc/{self.process.pid}/wchan") as fh:
                name = fh.read().strip()
        except (OSError, TypeError):
            return ""
        return "" if name in ("", "0") else name

    def close(self, timeout: float = 0.5) -> None:
        """Ask the worker to stop; terminate, then kill, if it does not within ``timeout`` each (at most 3x). A
        worker not yet ready (importing, loading its kernel) reads no Stop until it is: terminated at once."""
        _LIVE.discard(self)
        self._closed = True
        self.send(msg.Stop())
        if self.ready or any(isinstance(m, msg.Ready) for m in self.messages()):
            self.process.join(timeout)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(timeout)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(timeout)
        try:
            self.conn.close()
        except OSError:
            pass

    def end(self) -> None:
        """:meth:`close` in a thread of its own, so that the caller (the server's loop, in a session's cleanup)
        never waits on a process: a worker still importing or compiling does not read Stop, and close's terminate
        and kill then take up to 1.5 s, in which every session on the server froze, once per closed tab."""
        threading.Thread(target=self.close, name="rotor-worker-close", daemon=True).start()


def _env_number(name: str, default: float, cast=float) -> float:
    text = os.environ.get(name)
    if not text:
        return default
    try:
        value = cast(text)
    except ValueError:
        raise SystemExit(f"{name}={text!r} is not a number") from None
    if value < 0:
        raise SystemExit(f"{name}={text!r} must be >= 0")
    return value


class WorkerPool:
    """The server's simulation workers, shared by its sessions: at most ``cap`` at once, beyond that a queue.

    Settings (environment, read once per server): ``ROTOR_MAX_WORKERS`` (default: the CPU count: each worker
    keeps a core busy while it runs), ``ROTOR_WORKER_MAX_MB`` (a worker above this resident memory is stopped
    and the page says so; default 1500, about 6x what a run of the paper's model needs), ``ROTOR_IDLE_RECLAIM_S``
    (a session idle this long gives its worker up when another session waits; default 10 s),
    ``ROTOR_WORKER_STALL_S`` (a busy worker that sends nothing and uses no CPU this long is replaced; default 15 s) and
    ``ROTOR_WORKER_NICE`` (default 0: a niced worker starved on a busy machine). A study's cases run in the
    session's worker, or in ``ROTOR_STUDY_WORKERS`` local processes, or on the Dask scheduler at
    ``ROTOR_SCHEDULER``. ``ROTOR_WARM_WORKERS`` (1, or 0): a worker started ahead and kept idle for the next
    session (a new page's first run then waits for no process start, imports or kernel load).
    """

    def __init__(
        self, cap: int | None = None, factory=None, max_mb: float | None = None, warm: int | None = None
    ) -> None:
        self.cap = int(cap if cap is not None else _env_number("ROTOR_MAX_WORKERS", os.cpu_count() or 1, int))
        # one worker started ahead, idle (imports done, compiled kernel loaded: about 5 s of a first run's 6.7 s
        # on an idle server), handed to the next session that needs one; ROTOR_WARM_WORKERS=0: none. A pool made
        # with its own factory (tests) keeps none unless asked.
        self.warm = min(
            1, int(warm if warm is not None else (_env_number("ROTOR_WARM_WORKERS", 1, int) if factory is None else 0))
        )
        self.spare = None
        if self.cap < 1:
            raise SystemExit("ROTOR_MAX_WORKERS must be at least 1")
        self.max_mb = max_mb if max_mb is not None else _env_number("ROTOR_WORKER_MAX_MB", 1500.0)
        self.idle_reclaim_s = _env_number("ROTOR_IDLE_RECLAIM_S", 10.0)
        # a study's cases: in the session's worker (1, the default: the cap above then bounds the cores used),
        # in that many local processes, or on a Dask cluster (ROTOR_SCHEDULER=tcp://host:8786)
        self.study_workers = max(1, int(_env_number("ROTOR_STUDY_WORKERS", 1, int)))
        # a busy worker with no message and no CPU time for this long is ended and replaced (0: never)
        self.stall_s = _env_number("ROTOR_WORKER_STALL_S", 15.0)
        self.scheduler = os.environ.get("ROTOR_SCHEDULER") or None
        if self.scheduler:
            from rotor_core.cases import plain_scheduler_warning

            warning = plain_scheduler_warning(self.scheduler)
            if warning:  # in the server's log, once
                print(f"ROTOR_SCHEDULER: {warning}", file=sys.stderr)
        nice = int(_env_number("ROTOR_WORKER_NICE", 0, int))
        self.factory = factory or (lambda: WorkerHandle(nice))
        self.holders: dict = {}  # owner -> WorkerHandle
        self.queue: list = []  # owners waiting, first come first served

    def request(self, owner):
        """The owner's worker: its own, a new one if a slot is free and nobody waits before it, else None (and
        the owner is queued). Idle owners give theirs up to the first in the queue."""
        if owner in self.holders:
            return self.holders[owner]
        if owner not in self.queue:
            self.queue.append(owner)
        if len(self.holders) >= self.cap:
            self._reclaim_idle()
        if len(self.holders) < self.cap and self.queue[0] is owner:
            self.queue.pop(0)
            self.holders[owner] = self._take()
            return self.holders[owner]
        return None

    def _take(self):
        """A worker for a session: the warm spare if it is alive, else a new one; a new spare is started."""
        w, self.spare = self.spare, None
        if w is not None and not w.alive:
            w.end()
            w = None
        w = w if w is not None else self.factory()
        self.prepare()
        return w

    def prepare(self) -> None:
        """Start the warm spare if the pool keeps one and has none (at the server's start, and after each take)."""
        if self.warm and self.spare is None:
            self.spare = self.factory()

    def position(self, owner) -> int | None:
        """1 for the first in the queue; None when not waiting."""
        return self.queue.index(owner) + 1 if owner in self.queue else None

    def _reclaim_idle(self) -> None:
        for holder in list(self.holders):
            if len(self.holders) < self.cap:
                return
            if getattr(holder, "idle_s", lambda: 0.0)() >= self.idle_reclaim_s:
                holder.give_up_worker("another session was waiting for a worker")

    def release(self, owner) -> None:
        """Close the owner's worker (if any) and leave the queue."""
        if owner in self.queue:
            self.queue.remove(owner)
        w = self.holders.pop(owner, None)
        if w is not None:
            w.end()

    def __len__(self) -> int:
        return len(self.holders)


_POOL: WorkerPool | None = None


def default_pool() -> WorkerPool:
    """The process-wide pool (one per server)."""
    global _POOL
    if _POOL is None:
        _POOL = WorkerPool()
    return _POOL


def warm_start() -> None:
    """At the server's start (the downloads plugin): the pool's warm worker starts now, before the first page."""
    default_pool().prepare()


@atexit.register
def _close_all() -> None:
    for w in list(_LIVE):
        w.close(0.5)
