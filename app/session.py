"""One browser session's state: its parameters, its worker and running job, and the data the views draw.

Everything here runs on the server's event loop (from widget watchers and a periodic poll), so the Bokeh
sources are changed under the document lock; the simulation itself runs in the session's worker process.
"""
from __future__ import annotations

import io
import json
import os
import tempfile
import time

import numpy as np
import param
from bokeh.models import ColumnDataSource

from rotor_core import RotorParams

from .worker import WorkerHandle

# Changing any of these starts a new run (latest wins); the rest are set in the advanced section.
LIVE_PARAMS = ["speed_rpm", "loss_factor", "base_frequency_hz", "base_amplitude_m", "base_direction",
               "unbalance_kgm", "ring_model"]
ORBIT_ROLLOVER = 6000
WAVE_ROLLOVER = 4000
OVERLAY_COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"]


def _merge(chunks: list) -> dict:
    out = {k: np.concatenate([np.asarray(c[k]) for c in chunks]) for k in ("t", "x", "y")}
    out.update(progress=chunks[-1]["progress"], sim_t=chunks[-1]["sim_t"])
    return out


class DashboardSession(param.Parameterized):
    """State of one dashboard session (testable without a browser)."""

    preset = param.Selector(default="paper", objects=sorted(RotorParams.PRESETS), doc="Parameter preset")
    run_seconds = param.Number(1.5, bounds=(0.1, 30.0), doc="Simulated time per run [s]")
    auto_run = param.Boolean(True, doc="Start a run whenever a parameter changes")
    status = param.String("starting the worker...")
    progress = param.Integer(0, bounds=(0, 100))
    job = param.Integer(0, doc="Id of the newest run request")
    running = param.Boolean(False)
    alert_text = param.String("", doc="Divergence or error explanation, empty when all is well")
    modes_text = param.String("modal summary: waiting for the first run")
    runs_started = param.Integer(0)
    runs_cancelled = param.Integer(0)
    table_rows = param.List([], doc="Combination-resonance table of the last spectrum: one dict per peak")

    def __init__(self, rotor: RotorParams | None = None, worker_factory=WorkerHandle, **kw):
        super().__init__(**kw)
        self.rotor = rotor or RotorParams.preset(self.preset)
        self.worker = worker_factory()
        self.orbit = ColumnDataSource(dict(x=[], y=[]), name="orbit_source")
        self.wave = ColumnDataSource(dict(t=[], x=[], y=[]), name="wave_source")
        self.spectrum = ColumnDataSource(dict(f=[], a_x=[], a_y=[]), name="spectrum_source")
        self.overlays = ColumnDataSource(dict(xs=[], ys=[], label=[], color=[]), name="overlay_source")
        self.marks = dict(f_vc_hz=None, f_base_hz=None)
        self.static_xy = (0.0, 0.0)
        self.last_result = None
        self.last_done = None
        self.chunks_received = 0
        self.worker_cancelled_jobs: list = []     # jobs the worker confirmed it dropped
        self.first_points_s: float | None = None
        self._t_request = None
        self._pending_request = False
        self.rotor.param.watch(self._on_param_change, LIVE_PARAMS)
        self.param.watch(self._on_preset, ["preset"])

    # ------------------------------------------------------------------ requests
    def _on_param_change(self, *events):
        if self.auto_run:
            self.start_run()

    def _on_preset(self, event):
        values = RotorParams.preset(event.new).values()
        with param.parameterized.batch_call_watchers(self.rotor):
            self.rotor.param.update(**{k: v for k, v in values.items() if k in self.rotor.param})
        if self.auto_run:
            self.start_run()

    def start_run(self):
        """Ask the worker for a new run with the current parameters; the previous run is dropped."""
        try:
            self.rotor.check()
        except ValueError as e:
            self.alert_text = f"Parameters rejected: {e}"
            return
        self.job += 1
        self.runs_started += 1
        dropped = self.running
        if dropped:
            self.runs_cancelled += 1
        self.running = True
        self.progress = 0
        self.alert_text = ""
        self.first_points_s = None
        self._t_request = time.perf_counter()
        self.chunks_received = 0
        self.last_result = None
        self.orbit.data = dict(x=[], y=[])
        self.wave.data = dict(t=[], x=[], y=[])
        self.spectrum.data = dict(f=[], a_x=[], a_y=[])
        self.table_rows = []
        self.status = f"run {self.job}: starting" + (f" (run {self.job - 1} cancelled)" if dropped else "")
        self.worker.send("run", self.job, self.rotor.values(), dict(run_s=self.run_seconds))

    def stop(self):
        if self.running:
            self.worker.send("cancel", self.job)
            self.running = False
            self.runs_cancelled += 1
            self.status = f"run {self.job}: stopped"

    def run_comparison_set(self, ratios=(1 / 3, 0.5, 2.0, 3.0)):
        """The paper's Fig. 10 set: f_base = f_vc x ratios at the current parameters, overlaid."""
        self.job += 1
        self.running = True
        base = self.rotor.values()
        amp = base["base_amplitude_m"] or 2e-4
        items = []
        for r in ratios:
            values = dict(base, base_amplitude_m=amp, base_frequency_hz=float(self.rotor.f_vc_hz * r))
            items.append((f"f_base = {r:.3g} f_vc", values))
        self.status = f"run {self.job}: comparison set of {len(items)} runs"
        self.worker.send("batch", self.job, items, dict(run_s=max(self.run_seconds, 1.0), window_s=0.2))

    def keep_orbit(self, label: str | None = None):
        """Overlay the current orbit for comparison with later runs."""
        x, y = list(self.orbit.data["x"]), list(self.orbit.data["y"])
        if not x:
            return
        p = self.rotor
        label = label or f"{p.speed_rpm:g} rpm, {p.base_amplitude_m:g} m at {p.base_frequency_hz:g} Hz, {p.ring_model}"
        self._add_overlay(x[-3000:], y[-3000:], label)

    def _add_overlay(self, x, y, label):
        d = {k: list(v) for k, v in self.overlays.data.items()}
        n = len(d["xs"])
        d["xs"].append(list(x)); d["ys"].append(list(y)); d["label"].append(label)
        d["color"].append(OVERLAY_COLORS[n % len(OVERLAY_COLORS)])
        self.overlays.data = d          # replaced whole (a handful of orbits) so the legend follows

    def clear_overlays(self):
        self.overlays.data = dict(xs=[], ys=[], label=[], color=[])

    # ------------------------------------------------------------------ results
    def poll(self):
        """Take what the worker has sent (called every ~100 ms by a periodic callback)."""
        chunks = []
        for msg in self.worker.messages():
            kind, job, data = msg[0], msg[1], msg[2] if len(msg) > 2 else None
            if kind == "cancelled":
                self.worker_cancelled_jobs.append(job)
            if kind == "chunk" and job == self.job:
                chunks.append(data)        # merged below: one stream to the browser per poll
                continue
            if chunks:
                self._on_chunk(_merge(chunks))
                chunks = []
            if kind == "ready":
                if self.status.startswith("starting the worker"):
                    self.status = "ready: move a slider or press Run"
                continue
            if job != self.job:
                continue           # a dropped run's last words
            getattr(self, f"_on_{kind}", lambda d: None)(data)
        if chunks:
            self._on_chunk(_merge(chunks))
        if not self.worker.alive and self.running:
            self.running = False
            self.alert_text = "The simulation worker stopped unexpectedly; reload the page to start a new one."

    def _on_started(self, d):
        self.marks = dict(f_vc_hz=d["f_vc_hz"],
                          f_base_hz=self.rotor.base_frequency_hz if self.rotor.base_amplitude_m > 0 else None)
        self.static_xy = (d.get("x0", 0.0), d.get("y0", 0.0))
        self.status = f"run {self.job}: running (dt {d['dt_s'] * 1e6:.1f} us, {d['n_steps']} steps)"

    def _on_chunk(self, d):
        x0, y0 = self.static_xy
        xs = (np.asarray(d["x"]) - x0) * 1e6
        ys = (np.asarray(d["y"]) - y0) * 1e6
        self.orbit.stream(dict(x=xs, y=ys), rollover=ORBIT_ROLLOVER)
        self.wave.stream(dict(t=np.asarray(d["t"]), x=xs, y=ys), rollover=WAVE_ROLLOVER)
        self.chunks_received += 1
        if self.first_points_s is None and self._t_request is not None:
            self.first_points_s = time.perf_counter() - self._t_request
        self.progress = int(round(100 * min(d["progress"], 1.0)))
        self.status = f"run {self.job}: t = {d['sim_t']:.3f} s ({self.progress}%)"

    def _on_spectrum(self, d):
        self.spectrum.data = dict(f=np.asarray(d["f"]), a_x=np.maximum(d["a_x"], 1e-13),
                                  a_y=np.maximum(d["a_y"], 1e-13))
        self.table_rows = [dict(direction=r["direction"], freq_hz=round(r["freq_hz"], 2),
                                amplitude_m=float(f"{r['amplitude_m']:.3g}"), relation=r["relation"] or "unexplained",
                                order=r["order"] if r["order"] is not None else None) for r in d["table"]]

    def _on_modes(self, d):
        freqs = ", ".join(f"{f:.1f} Hz ({w[0]}, zeta {z:.3f})"
                          for f, z, w in zip(d["frequencies_hz"][:4], d["damping_ratios"][:4], d["whirl"][:4]))
        verdict = "stable" if d["stable"] else "UNSTABLE"
        cc = ("stable" if d["closed_clearance_stable"] else "UNSTABLE: " + ", ".join(
            f"{u['whirl']} {u['freq_hz']:.1f} Hz zeta {u['zeta']:.3f}" for u in d["unstable"]))
        self.modes_text = (f"**Modes** (linearised about static equilibrium): {freqs}; {verdict}. "
                           f"With the clearance closed (bearings {d['closed_clearance_k_n_m']:.2g} N/m): {cc}. "
                           "Paper: first natural frequency 85 Hz.")

    def _on_done(self, d):
        self.running = False
        self.progress = 100
        self.last_done = d
        if d.get("result") is not None:
            self.last_result = d["result"]
        if d["status"] == "diverged":
            self.alert_text = d["reason"]
            self.status = f"run {self.job}: DIVERGED at t = {d['diverged_at_s']:.3f} s"
        elif d["status"] == "batch done":
            self.status = f"run {self.job}: comparison set done"
        else:
            how = "settled" if d["settled"] else (
                f"not settled yet (last windows differ by {100 * d['settle_change']:.2g}%): run longer"
                if np.isfinite(d["settle_change"]) else "too short to judge settling")
            self.status = f"run {self.job}: done, {how}"

    def _on_cancelled(self, d):
        self.running = False

    def _on_error(self, text):
        self.running = False
        self.alert_text = f"Simulation error: {text.splitlines()[0]}"
        self.status = f"run {self.job}: failed"

    def _on_batch_item(self, d):
        x = (np.asarray(d["x"]) - np.mean(d["x"])) * 1e6
        y = (np.asarray(d["y"]) - np.mean(d["y"])) * 1e6
        label = d["label"] + (f" (diverged at {d['diverged_at_s']:.2f} s)" if d["status"] != "ok" else "")
        self._add_overlay(x, y, label)
        self.progress = int(100 * (d["index"] + 1) / d["count"])
        self.status = f"run {self.job}: comparison {d['index'] + 1}/{d['count']}"

    # ------------------------------------------------------------------ export
    def export_csv(self) -> io.BytesIO:
        r = self.last_result
        buf = io.StringIO()
        if r is None or len(r.t) == 0:
            buf.write("# no finished run yet\n")
        else:
            buf.write(f"# rotor_core run: {json.dumps(r.params)}\n")
            buf.write("t_s," + ",".join(f"{n}_m" for n in r.dof_names) + "\n")
            np.savetxt(buf, np.column_stack([r.t, r.values]), delimiter=",", fmt="%.9g")
        return io.BytesIO(buf.getvalue().encode())

    def export_npz(self) -> io.BytesIO:
        out = io.BytesIO()
        if self.last_result is not None:
            with tempfile.TemporaryDirectory() as d:
                path = os.path.join(d, "run.npz")
                self.last_result.save(path)
                out.write(open(path, "rb").read())
        out.seek(0)
        return out

    def export_report(self) -> io.BytesIO:
        """The last finished run's offline HTML report, made by the worker (see worker.report)."""
        self._report_token = getattr(self, "_report_token", 0) + 1
        html = self.worker.request("report", f"report-{self._report_token}") if self.last_result is not None else None
        return io.BytesIO(html or b"<html><body><p>No finished run yet.</p></body></html>")

    def close(self):
        self.worker.close()
