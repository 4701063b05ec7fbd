"""One browser session's store: its parameters, its worker and running job, and the data the views draw.

A ``param.Parameterized`` store (Panel's "structure with a DataStore" pattern): views watch its parameters and
draw from its ``ColumnDataSource``s; the store alone talks to the worker (:mod:`rotor_dashboard.protocol` messages).
Everything that changes the session's state or its Bokeh sources runs on the server's event loop, holding the
document's lock: with ``panel serve --num-threads N`` Panel calls onload callbacks, periodic callbacks and
widget watchers on a thread pool, so each entry point below (:func:`on_loop`) hands itself to the loop when
called from another thread. The simulation itself runs in the session's worker process.

The class is put together from one part per job, each a file: :mod:`.links` (what a shared link carries and
applies), :mod:`.supervision` (the worker: requests, pushed messages, the watches), :mod:`.results` (what the
worker sends, into the sources) and :mod:`.files` (exports and uploads); this file keeps the parameters, the
sources and the requests (run, study, stop, overlays). The limits all parts read are in
:mod:`.session_settings`.
"""

from __future__ import annotations

import secrets
import threading
import time

import numpy as np
import param
from bokeh.models import ColumnDataSource

from rotor_core import RotorParams
from rotor_core.live import RunDone
from rotor_core.model.builtin import NAMES as MACHINES
from rotor_core.model.resolve import PAPER, mirrored_values, resolve_model

from . import protocol as msg
from .comparison import RunComparison
from .files import SessionFiles
from .links import SharedLink
from .loop import on_loop
from .machines import NODE_CHOICES, MachineChoice
from .results import RunResults
from .session_settings import (  # noqa: F401 (re-exported: tests and the dashboard import them from here)
    EXPORT_TIMEOUT_S,
    FIRST_VIEW,
    LIVE_PARAMS,
    MAX_RECORD_BYTES,
    MAX_RUN_STEPS,
    MAX_UPLOAD_BYTES,
    OPERATING_POINT,
    ORBIT_ROLLOVER,
    OVERLAY_COLORS,
    SHARED_SESSION,
    STUDY_EVENTS,
    WAVE_ROLLOVER,
    WEBSOCKET_MAX_MESSAGE_BYTES,
    merge_chunks,
    shared_fields,
    shown_value,
)
from .studies import MAX_STUDY_STEPS, VIEWS, StudyStore
from .supervision import WorkerSupervision
from .worker import WorkerPool, default_pool


class DashboardSession(
    SharedLink, WorkerSupervision, RunResults, SessionFiles, MachineChoice, RunComparison, param.Parameterized
):
    """State of one dashboard session (testable without a browser)."""

    preset = param.Selector(
        default="passive",
        objects=sorted(RotorParams.PRESETS),
        doc="Model preset: 'passive' (the recommended causal hysteretic ring) or 'paper' (the paper's skew ring); "
        "switching keeps the operating point",
    )
    machine = param.Selector(
        default="paper",
        # the paper's machine as a file is for extending (the ring designer's files); the page has the paper's
        # own, with its knobs, and takes an uploaded file that extends paper-machine
        objects=[m for m in MACHINES if m != "paper-machine"],
        doc="The machine: the paper's (its knobs in the advanced parameters) or a built-in model (its file gives "
        "the shafts, bearings, rings and supports; the page runs it at the operating point set here)",
    )
    orbit_node = param.Selector(
        default="midspan", objects=list(NODE_CHOICES), doc="Shaft node drawn: midspan or a bearing's node"
    )
    run_seconds = param.Number(1.5, bounds=(0.1, 30.0), doc="Simulated time per run [s]")
    auto_run = param.Boolean(True, doc="Start a run whenever a parameter changes (in the single-run view)")
    view = param.Selector(default="single run", objects=list(VIEWS), doc="The view shown: the single run or a study")
    status = param.String("starting the worker...")
    progress = param.Integer(0, bounds=(0, 100))
    job = param.Integer(0, doc="Id of the newest run request")
    running = param.Boolean(False)
    alert_text = param.String("", doc="Divergence or error explanation, empty when all is well")
    input_error = param.String("", doc="Why the last value typed into a parameter box was refused (empty: none)")
    link_notice = param.String("", doc="Values a shared link or an uploaded file carried and the page refused")
    modes_text = param.String("modal summary: waiting for the first run")
    measures_text = param.String("", doc="The last run's p-p at its node, each named for its reference")
    results_strip = param.Dict({}, doc="The results strip's values: p-p and reference, settled, verdicts, first mode")
    runs_started = param.Integer(0)
    runs_cancelled = param.Integer(0)
    table_rows = param.List([], doc="Combination-resonance table of the last spectrum: one dict per peak")
    marks = param.Dict(dict(f_vc_hz=None, f_base_hz=None), doc="Frequencies marked on the spectrum [Hz]")
    share_query = param.String("", doc="URL query that opens this view with the same parameters")
    pin_job = param.Integer(0, doc="Counts pins and clears of the single run's A (the views redraw A on it)")
    comparison_text = param.String("", doc="A against B (the run shown): what differs, the measures")
    edit_refusals = param.Integer(0, doc="Bearing-panel edits refused (the panel shows the values in force again)")

    def __init__(
        self,
        rotor: RotorParams | None = None,
        pool: WorkerPool | None = None,
        start_worker: bool = True,
        connected=None,
        **kw,
    ) -> None:
        super().__init__(**kw)
        self.session_key = secrets.token_hex(8)  # this session's folder of uploads on the server (uploads.store)
        self.rotor = rotor or RotorParams.preset(self.preset, **FIRST_VIEW)
        self.pool = pool if pool is not None else default_pool()  # (an empty pool is falsy: it has a len)
        self.worker = None
        self._pending = None  # a request waiting for a worker
        self._idle_since = time.perf_counter()
        self._connected = connected  # () -> bool: a browser is attached (None: always)
        self._doc = None  # the Bokeh document served (attach_document); None: calls run where they are made
        self._last_heard = time.perf_counter()  # the worker's last message or CPU progress (_watch_stall)
        self._last_cpu = None
        self._gone_since = None
        self._mem_checked = 0.0
        if start_worker:
            self.start_worker()
        self.orbit = ColumnDataSource(dict(x=[], y=[]), name="orbit_source")
        self.wave = ColumnDataSource(dict(t=[], x=[], y=[]), name="wave_source")
        self.spectrum = ColumnDataSource(dict(f=[], a_x=[], a_y=[]), name="spectrum_source")
        self.overlays = ColumnDataSource(dict(xs=[], ys=[], label=[], color=[]), name="overlay_source")
        self.static_xy = (0.0, 0.0)
        self.last_result = None
        self.last_done: RunDone | None = None
        self.pinned_run: dict | None = None  # the single run pinned as A (comparison.RunComparison)
        self.chunks_received = 0
        self.worker_cancelled_jobs: list = []  # jobs the worker confirmed it dropped
        self.first_points_s: float | None = None
        self._t_request = None
        self._export_token = 0
        self.last_result_job = None  # the job of last_result
        self.poincare = ColumnDataSource(dict(x=[], y=[]), name="poincare_source")
        self.peak_labels = ColumnDataSource(dict(f=[], a=[], text=[]), name="peak_label_source")
        self.steady_from_s = 0.0
        self.spectrum_resolution_hz: float | None = None
        self.clearance = ColumnDataSource(dict(x=[], y=[], r=[]), name="clearance_source")
        self.studies = {kind: StudyStore.of(kind) for kind in VIEWS.values() if kind}  # the views the page has
        self.active_study: str | None = None  # the kind of the job in force, None: a run (or nothing)
        self._run_values: dict | None = None  # what the last single run was asked with
        self._switching = False
        self.rotor.param.watch(self._on_param_change, LIVE_PARAMS)
        self.rotor.param.watch(lambda *e: self._update_share(), LIVE_PARAMS)
        self.param.watch(self._on_preset, ["preset"])
        self.param.watch(self._on_machine, ["machine"])
        self.param.watch(self._on_param_change, ["orbit_node"])
        self.param.watch(self._on_view, ["view"])
        self.param.watch(lambda *e: self._update_share(), list(SHARED_SESSION))
        for store in self.studies.values():
            store.param.watch(lambda *e: self._update_share(), list(shared_fields(store.kind)))
        self._update_share()

    def attach_document(self, doc) -> None:
        """Serve this session in ``doc``: its entry points are then queued on it, to run holding its lock (see
        :func:`on_loop`); until a Bokeh session serves it, calls made on this thread (the page's build) run in
        place."""
        self._doc = doc
        self._build_thread = threading.get_ident()

    # ------------------------------------------------------------------ requests
    @on_loop
    def _on_param_change(self, *events) -> None:
        if self.auto_run and self.view == "single run":
            self.start_run()

    @on_loop
    def _on_view(self, event) -> None:
        """Back in the single-run view after changing parameters elsewhere: run them (a study's point may have
        been opened)."""
        if self._switching:
            return
        if event.new == "single run" and self.auto_run and self._run_values != self._request_values():
            self.start_run()

    @on_loop
    def run_now(self) -> None:
        """The Run button: a single run now, shown in the single-run view."""
        self._switching = True
        try:
            self.view = "single run"
        finally:
            self._switching = False
        self.start_run()

    def _request_values(self) -> dict:
        return dict(self.rotor.values(), run_seconds=self.run_seconds, node=self.node_index())

    @on_loop
    def _on_preset(self, event) -> None:
        """The preset's model, at the operating point in force (speed, base excitation, unbalance kept)."""
        values = RotorParams.preset(event.new).values()
        kept = {k: getattr(self.rotor, k) for k in (*OPERATING_POINT, "model")}
        with param.parameterized.batch_call_watchers(self.rotor):
            self.rotor.param.update(**{k: v for k, v in values.items() if k in self.rotor.param and k not in kept})
            if self.machine != PAPER:  # the preset's knobs are the paper's; the model keeps its own mirrors
                self.rotor.param.update(**mirrored_values(resolve_model(self.machine)))
        self.status = f"preset '{event.new}' ({self.rotor.ring_model} ring); operating point kept"
        if self.auto_run and self.view == "single run":
            self.start_run()

    @on_loop
    def start_first(self) -> None:
        """What a browser sees first: the open view's study if a link opened one, else the single run."""
        kind = VIEWS.get(self.view)
        if kind:
            self.start_study(kind)
        else:
            self.start_run()

    def set_value(self, name: str, value) -> str | None:
        """Set one parameter from the page (SI value) after checking that the model still runs with it: in its
        bounds, finite, consistent with the others (``RotorParams.check``) and within the run cost cap. Returns
        None when set, else the reason (also in ``input_error``), the parameter unchanged."""
        reason = self.check_value(name, value)
        if reason is None:
            self.input_error = ""
            if getattr(self.rotor, name) != value:
                setattr(self.rotor, name, value)
        else:
            self.input_error = reason
        return reason

    def check_value(self, name: str, value) -> str | None:
        """Why ``name = value`` cannot run (None: it can), without changing anything."""
        par = self.rotor.param[name]
        if isinstance(value, float) and not np.isfinite(value):
            return f"{name}: must be a finite number, got {value}"
        if value is None and not getattr(par, "allow_None", False):
            return f"{name}: a value is required"
        bounds = getattr(par, "bounds", None)
        if bounds is not None and value is not None and not isinstance(value, str):
            lo, hi = bounds
            if (lo is not None and value < lo) or (hi is not None and value > hi):
                return f"{name}: {value:g} is outside the allowed range [{lo:g}, {hi:g}]"
        try:
            trial = RotorParams(**dict(self.rotor.values(), **{name: value}))
            trial.check()
        except ValueError as e:
            return f"{name}: {e}"
        cost = self._cost_problem(trial)
        return f"{name}: {cost}" if cost else None

    def _cost_problem(self, p: RotorParams) -> str | None:
        steps = p.estimated_steps(self.run_seconds)
        if steps > MAX_RUN_STEPS:
            return (
                f"a {self.run_seconds:g} s run would take {steps:.3g} time steps (dt {p.time_step():.3g} s), above the "
                f"dashboard's cap of {MAX_RUN_STEPS:.0e}; use a larger time step or the CLI (with --yes)"
            )
        return None

    @on_loop
    def start_run(self) -> None:
        """Ask the worker for a new run with the current parameters; the previous run is dropped."""
        try:
            self.rotor.check()
        except ValueError as e:
            self.alert_text = f"Parameters rejected: {e}"
            return
        too_big = self._cost_problem(self.rotor)
        if too_big:
            self.alert_text = f"Run refused: {too_big}"
            return
        self._drop_study("a run started")
        self.job += 1
        self.runs_started += 1
        self._idle_since = None
        self._run_values = self._request_values()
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
        steps = self.rotor.estimated_steps(self.run_seconds)
        self.status = f"run {self.job}: starting, {steps:,} steps" + (
            f" (run {self.job - 1} cancelled)" if dropped else ""
        )
        self._send(msg.Run(self.job, self.rotor.values(), dict(run_s=self.run_seconds, node=self.node_index())))

    @on_loop
    def start_study(self, kind: str) -> str | None:
        """Start the study ``kind`` from the current parameters and its view's range (a run or another study
        in force is dropped). Returns the reason if refused (also in the study's status), else None."""
        store = self.studies[kind]
        try:
            spec = store.spec()
            self.rotor.check()
            spec.check(self.rotor)
        except ValueError as e:
            store.status = f"refused: {e}"
            return store.status
        steps = spec.estimated_steps(self.rotor)
        if steps > MAX_STUDY_STEPS:
            store.status = (
                f"refused: this study could take up to {steps:.3g} time steps, above the dashboard's cap of "
                f"{MAX_STUDY_STEPS:.0e}; fewer points, a shorter window, or the CLI's sweep"
            )
            return store.status
        if self.running:  # a single run in force is dropped
            self.runs_cancelled += 1
            self.running = False
            self.status = f"run {self.job}: cancelled (a {kind} study started)"
        self._drop_study("another study started")
        self.job += 1
        self.active_study = kind
        self._idle_since = None
        workers, scheduler = self.pool_settings()
        backend = (
            f"on the Dask scheduler {scheduler}"
            if scheduler
            else (f"{workers} local processes" if workers > 1 else "in this session's worker")
        )
        store.begin(self.job, spec, steps, backend)
        self._send(msg.Study(self.job, self.rotor.values(), spec.to_dict(), workers=workers, scheduler=scheduler))
        return None

    def pool_settings(self) -> tuple[int, str | None]:
        """(processes per study, Dask scheduler address or None): the server's, from its pool."""
        return getattr(self.pool, "study_workers", 1), getattr(self.pool, "scheduler", None)

    def _drop_study(self, why: str) -> None:
        kind, self.active_study = self.active_study, None
        if kind and self.studies[kind].running:
            store = self.studies[kind]
            store.running = False
            store.status = f"study {store.job}: cancelled ({why}) after {store.points} points"

    @on_loop
    def open_point(self, kind: str, si_value: float) -> None:
        """Open a study's point in the single-run view: its value set (f_base or A), the view switched (which
        runs it)."""
        store = self.studies[kind]
        name = store.kind_view.opens(store)
        if name is None:
            raise ValueError(f"a point of the {kind} study opens no single run")
        reason = self.set_value(name, float(si_value))
        if reason is None:
            self.view = "single run"
            if self._run_values != self._request_values():
                self.start_run()

    @on_loop
    def stop(self) -> None:
        """Stop the run or study: the worker ends it keeping what it computed (shown and exportable)."""
        kind = self.active_study
        if kind and self.studies[kind].running:
            store = self.studies[kind]
            if self.worker is not None and self._pending is None:
                self.worker.send(msg.Cancel(self.job))
                store.status = f"study {store.job}: stopping after {store.points} points"
            else:
                self._pending = None
                store.running = False
                store.status = f"study {store.job}: stopped before it started"
            return
        if self.running:
            self.runs_cancelled += 1
            if self.worker is not None and self._pending is None:
                self.worker.send(msg.Cancel(self.job))
                self.status = f"run {self.job}: stopping at {self.progress}%"
                return
            self._pending = None
            self.running = False
            self._idle_since = time.perf_counter()
            self.status = f"run {self.job}: stopped before it started"

    @on_loop
    def run_comparison_set(self, ratios=(1 / 3, 0.5, 2.0, 3.0)) -> None:
        """The paper's Fig. 10 set: f_base = f_vc x ratios at the current parameters, overlaid."""
        self.job += 1
        self.running = True
        self._idle_since = None
        base = self.rotor.values()
        amp = base["base_amplitude_m"] or 2e-4
        items = [
            (
                f"f_base = {r:.3g} f_vc",
                dict(base, base_amplitude_m=amp, base_frequency_hz=float(self.rotor.f_vc_hz * r)),
            )
            for r in ratios
        ]
        self.status = f"run {self.job}: comparison set of {len(items)} runs"
        self._send(msg.Batch(self.job, items, run_s=max(self.run_seconds, 1.0), window_s=0.2))

    @on_loop
    def keep_orbit(self, label: str | None = None) -> None:
        """Overlay the current orbit for comparison with later runs."""
        x, y = list(self.orbit.data["x"]), list(self.orbit.data["y"])
        if not x:
            return
        p = self.rotor
        label = label or f"{p.speed_rpm:g} rpm, {p.base_amplitude_m:g} m at {p.base_frequency_hz:g} Hz, {p.ring_model}"
        self._add_overlay(x[-3000:], y[-3000:], label)

    def _add_overlay(self, x, y, label) -> None:
        d = {k: list(v) for k, v in self.overlays.data.items()}
        n = len(d["xs"])
        d["xs"].append(list(x))
        d["ys"].append(list(y))
        d["label"].append(label)
        d["color"].append(OVERLAY_COLORS[n % len(OVERLAY_COLORS)])
        self.overlays.data = d  # replaced whole (a handful of orbits) so the legend follows

    @on_loop
    def clear_overlays(self) -> None:
        self.overlays.data = dict(xs=[], ys=[], label=[], color=[])

    # ------------------------------------------------------------------ results

    # ------------------------------------------------------------------ export

    def close(self) -> None:
        self._pending = None
        self.pool.release(self)
        self.worker = None
        from .uploads import store

        store().drop(self.session_key)  # its uploads and edits go with it
