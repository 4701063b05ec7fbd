"""The simulation worker: one process per browser session, streaming results back over a pipe.

Why a process per session: simulations are CPU-bound Python/numba work, so threads would stall the server's
event loop (Panel's concurrency docs); a process per session also gives "latest wins" for free (the worker
checks its pipe between chunks and drops a run as soon as a newer request arrives) and a closed tab simply
terminates its process, so memory does not grow over sessions. The worker is started (and its numba kernel
loaded) when the session opens, so the first slider move does not pay for it.

Messages, server -> worker: ``("run", job, params, options)``, ``("batch", job, [(label, params)], options)``,
``("cancel", job)``, ``("stop",)``.
Worker -> server: ``("started", job, info)``, ``("chunk", job, data)``, ``("spectrum", job, data)``,
``("modes", job, data)``, ``("batch_item", job, data)``, ``("done", job, data)``, ``("error", job, text)``.
"""
from __future__ import annotations

import atexit
import multiprocessing as mp
import os
import time
import traceback

import numpy as np

DEFAULT_OPTIONS = dict(run_s=1.5, window_s=0.5, first_chunk_s=0.02, chunk_wall_s=0.1, spectrum_every_s=0.4,
                       max_points_per_chunk=500, f_max_hz=None)


class _Preempted(Exception):
    """A newer request arrived while a run was going: drop the run."""


def _decimate(t, x, y, n_max):
    k = max(1, int(np.ceil(len(t) / n_max)))
    return t[::k], x[::k], y[::k]


class _Runner:
    def __init__(self, conn):
        self.conn = conn
        self.pending = None
        self.last_result = None

    def check(self, job):
        """Between chunks: a newer request (or a cancel of this job) preempts the current run; a report
        request is answered on the spot and the run goes on."""
        while self.conn.poll():
            msg = self.conn.recv()
            if msg[0] == "cancel":
                if msg[1] == job:
                    raise _Preempted()
                continue
            if msg[0] == "report":
                self.report(msg[1])
                continue
            self.pending = msg          # latest wins: keep only the newest request
            raise _Preempted()

    def report(self, token):
        """The offline HTML report of the last finished run. Made here, not in the server: a Panel server
        process adds Panel's CDN stylesheets to every Bokeh document it renders, which breaks offline use."""
        if self.last_result is None:
            self.send("report", token, None)
            return
        import tempfile
        from rotor_core.cli import summarise
        from rotor_core.report import run_report
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "report.html")
            run_report(self.last_result, path, summarise(self.last_result))
            with open(path, "rb") as fh:
                self.send("report", token, fh.read())

    def send(self, *msg):
        self.conn.send(msg)

    def modes(self, job, params, sim):
        """Modal summary about the run's own static equilibrium (no second static solve)."""
        from rotor_core.modal import closed_clearance_modes, coupled_modes, linearise
        system = sim.system
        lin = linearise(system, sim.static)
        m = coupled_modes(params, system=system, lin=lin)
        cc, k_b = closed_clearance_modes(params, system=system, lin=lin)
        flex = [i for i, f in enumerate(m.frequencies_hz) if f > 1.0][:6]
        self.send("modes", job, dict(
            frequencies_hz=[float(m.frequencies_hz[i]) for i in flex],
            damping_ratios=[float(m.damping_ratios[i]) for i in flex], whirl=[m.whirl[i] for i in flex],
            stable=m.stable, closed_clearance_stable=cc.stable, closed_clearance_k_n_m=k_b,
            unstable=[dict(freq_hz=float(cc.frequencies_hz[i]), zeta=float(cc.damping_ratios[i]),
                           whirl=cc.whirl[i]) for i in cc.unstable_modes()]))

    def run(self, job, values, options):
        from rotor_core import RotorParams, Simulation
        from rotor_core.analysis import amplitude_spectrum, result_combination_table
        from rotor_core.results import window_change
        o = dict(DEFAULT_OPTIONS, **(options or {}))
        params = RotorParams(**values)
        sim = Simulation(params)
        total = int(round(o["run_s"] / sim.dt))
        window_n = max(16, int(round(o["window_s"] / sim.dt)))
        x0, y0 = sim.x[sim.rec_idx]            # the static equilibrium: orbits are drawn about it
        self.send("started", job, dict(dt_s=sim.dt, f_vc_hz=params.f_vc_hz, f_rot_hz=params.f_rot_hz,
                                       n_steps=total, run_s=o["run_s"], x0=float(x0), y0=float(y0)))
        buf_t = np.zeros(0); buf_v = np.zeros((0, 2))
        steps = max(50, int(o["first_chunk_s"] / sim.dt))
        last_spec = 0.0
        modes_sent = False
        f_max = o["f_max_hz"] or max(3.2 * params.f_vc_hz, 2.5 * params.base_frequency_hz, 300.0)
        while sim.step < total and sim.status == 0:
            t0 = time.perf_counter()
            c = sim.advance(min(steps, total - sim.step))
            wall = time.perf_counter() - t0
            if len(c.t):
                td, xd, yd = _decimate(c.t, c.values[:, 0], c.values[:, 1], o["max_points_per_chunk"])
                self.send("chunk", job, dict(t=td, x=xd, y=yd, progress=sim.step / total, sim_t=sim.t))
                buf_t = np.concatenate([buf_t, c.t])[-2 * window_n:]
                buf_v = np.concatenate([buf_v, c.values])[-2 * window_n:]
            # next chunk takes about chunk_wall_s
            per_step = wall / max(c.steps, 1)
            steps = int(np.clip(o["chunk_wall_s"] / max(per_step, 1e-7), 200, 200000))
            if not modes_sent:
                self.modes(job, params, sim)
                modes_sent = True
            now = time.perf_counter()
            if len(buf_t) >= 64 and (now - last_spec > o["spectrum_every_s"] or sim.step >= total):
                last_spec = now
                tail_t, tail_v = buf_t[-window_n:], buf_v[-window_n:]
                if np.all(np.isfinite(tail_v)):
                    res = sim.result_from(tail_t, tail_v, False, float("inf"), 0.0)
                    spec = {}
                    for k, name in enumerate("xy"):
                        f, a = amplitude_spectrum(tail_t, tail_v[:, k])
                        keep = f <= f_max
                        stride = max(1, int(keep.sum() // 1200))
                        spec["f"] = f[keep][::stride]
                        spec[f"a_{name}"] = a[keep][::stride]
                    spec["table"] = result_combination_table(res)
                    spec["pp_x_m"] = float(np.ptp(tail_v[:, 0])); spec["pp_y_m"] = float(np.ptp(tail_v[:, 1]))
                    self.send("spectrum", job, spec)
            self.check(job)
        # the last window, and whether it had settled (against the window before it)
        n = min(window_n, len(buf_t))
        settled, change = False, float("inf")
        if len(buf_t) >= 2 * window_n and sim.status == 0:
            change = window_change(buf_v[:window_n], buf_v[window_n:], 1e-3 * params.clearance_m)
            settled = change <= 0.01
        result = sim.result_from(buf_t[-n:], buf_v[-n:], settled, change, max(sim.t - o["window_s"], 0.0))
        self.last_result = result
        self.send("done", job, dict(status="diverged" if result.diverged else "ok", settled=settled,
                                    settle_change=change, diverged_at_s=result.diverged_at_s,
                                    reason=result.divergence_reason, result=result, wall_s=sim.wall_s))

    def batch(self, job, items, options):
        """Several short runs in sequence (e.g. the paper's Fig. 10 set): their final orbits, for overlays."""
        from rotor_core import RotorParams, Simulation
        o = dict(DEFAULT_OPTIONS, **(options or {}))
        for i, (label, values) in enumerate(items):
            sim = Simulation(RotorParams(**values))
            window = o["window_s"]
            for _ in sim.stream(o["run_s"] - window, chunk_s=0.05):
                self.check(job)
            c = sim.advance_time(window)
            td, xd, yd = _decimate(c.t, c.values[:, 0], c.values[:, 1], 3000)
            self.send("batch_item", job, dict(label=label, t=td, x=xd, y=yd, index=i, count=len(items),
                                              status="diverged" if sim.status else "ok",
                                              diverged_at_s=sim.failed_at_s))
            self.check(job)
        self.send("done", job, dict(status="batch done"))

    def serve(self):
        from rotor_core import RotorParams, Simulation
        import rotor_core.analysis  # noqa: F401  (scipy.signal: ~0.3 s to import, not at the first run)
        import rotor_core.modal  # noqa: F401
        Simulation(RotorParams.preset("paper")).advance(10)   # load the compiled kernel now, not at the first run
        self.send("ready", None, dict(pid=os.getpid()))
        while True:
            msg = self.pending or self.conn.recv()
            self.pending = None
            kind = msg[0]
            if kind == "stop":
                return
            if kind == "cancel":
                continue
            if kind == "report":
                self.report(msg[1])
                continue
            job = msg[1]
            try:
                if kind == "run":
                    self.run(job, msg[2], msg[3])
                elif kind == "batch":
                    self.batch(job, msg[2], msg[3])
            except _Preempted:
                self.send("cancelled", job, None)
            except Exception as e:  # reported to the session, the worker lives on
                self.send("error", job, f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=3)}")


def worker_main(conn):
    try:
        os.nice(10)      # below the server: with many sessions the event loop and the pages stay responsive
    except OSError:
        pass
    try:
        _Runner(conn).serve()
    except (EOFError, BrokenPipeError, KeyboardInterrupt):
        pass


_LIVE: set = set()


class WorkerHandle:
    """The server side of one session's worker process."""

    # One BLAS thread per worker: with several workers on two cores, OpenBLAS's own spinning threads were
    # measured to slow every process several-fold. Set for the child only (spawn copies the environment).
    CHILD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

    def __init__(self):
        ctx = mp.get_context("spawn")      # the server has threads: never fork it
        self.conn, child = ctx.Pipe(duplex=True)
        self.process = ctx.Process(target=worker_main, args=(child,), daemon=True, name="rotor-worker")
        saved = {k: os.environ.get(k) for k in self.CHILD_ENV}
        os.environ.update(self.CHILD_ENV)
        try:
            self.process.start()
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        child.close()
        self.ready = False
        self._stash = []            # messages read while waiting for a reply, handed out by messages()
        _LIVE.add(self)

    def send(self, *msg) -> bool:
        try:
            self.conn.send(msg)
            return True
        except (BrokenPipeError, OSError):
            return False

    def request(self, kind: str, token, timeout: float = 30.0):
        """Send (kind, token) and wait for the worker's (kind, token, reply); other messages are kept."""
        if not self.send(kind, token):
            return None
        t0 = time.time()
        while time.time() - t0 < timeout:
            if self.conn.poll(0.05):
                try:
                    msg = self.conn.recv()
                except (EOFError, OSError):
                    return None
                if msg[0] == kind and msg[1] == token:
                    return msg[2]
                self._stash.append(msg)
            elif not self.alive:
                return None
        return None

    def messages(self, limit: int = 200) -> list:
        out, self._stash = self._stash, []
        try:
            while len(out) < limit and self.conn.poll():
                msg = self.conn.recv()
                if msg[0] == "ready":
                    self.ready = True
                out.append(msg)
        except (EOFError, OSError):
            pass
        return out

    @property
    def alive(self) -> bool:
        return self.process.is_alive()

    def close(self, timeout: float = 1.0) -> None:
        _LIVE.discard(self)
        self.send("stop")
        self.process.join(timeout)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(timeout)
        try:
            self.conn.close()
        except OSError:
            pass


@atexit.register
def _close_all():
    for w in list(_LIVE):
        w.close(0.5)
