"""One browser session's store: its parameters, its worker and running job, and the data the views draw.

A ``param.Parameterized`` store (Panel's "structure with a DataStore" pattern): views watch its parameters and
draw from its ``ColumnDataSource``s; the store alone talks to the worker (:mod:`rotor_dashboard.protocol` messages).
Everything that changes the session's state or its Bokeh sources runs on the server's event loop, holding the
document's lock: with ``panel serve --num-threads N`` Panel calls onload callbacks, periodic callbacks and
widget watchers on a thread pool, so each entry point below (:func:`on_loop`) hands itself to the loop when
called from another thread. The simulation itself runs in the session's worker process.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import param
from bokeh.models import ColumnDataSource

from rotor_core import RotorParams
from rotor_core.atomic import atomic_open
from rotor_core.live import RunChunk, RunDone, RunModes, RunSpectrum, RunStarted
from rotor_core.model.builtin import NAMES as MACHINES
from rotor_core.model.resolve import PAPER, mirrored_values, resolve_model
from rotor_core.params import assumption_text, live_params
from rotor_core.report.figures import table_columns
from rotor_core.studies import StudyCurve, StudyDone, StudyPoint, StudyStarted, StudyTick

from . import protocol as msg
from .loop import on_loop
from .machines import NODE_CHOICES, MachineChoice
from .studies import MAX_STUDY_STEPS, VIEWS, StudyStore
from .worker import WorkerPool, default_pool, write_export

# Changing any of these starts a new run (latest wins); the rest are set in the advanced section.
LIVE_PARAMS = live_params()
#: the operating point a preset switch keeps (the preset changes the model, not where it runs)
OPERATING_POINT = ("speed_rpm", "base_frequency_hz", "base_amplitude_m", "base_direction", "unbalance_kgm")
#: the first view: the paper's machine at its operating point, shaken at 100 Hz, 0.2 mm
FIRST_VIEW = dict(speed_rpm=4200.0, base_frequency_hz=100.0, base_amplitude_m=2e-4)
#: session settings a shared link carries besides the live parameters
SHARED_SESSION = ("machine", "preset", "run_seconds", "orbit_node", "view")
STUDY_EVENTS = (StudyStarted, StudyPoint, StudyCurve, StudyTick, StudyDone)
#: a study view's settings a shared link carries (as ``<kind>.<name>``)
SHARED_STUDY = (
    "start",
    "stop",
    "n",
    "variable",
    "duration_s",
    "max_discard_s",
    "accel_rad_s2",
    "unbalance_g_mm",
    "with_base_excitation",
    "harmonic_balance",
)
#: the environment view's motion, carried by a link beside SHARED_STUDY (its PSD table and an upload are not)
SHARED_ENVIRONMENT = ("motion_kind", "tones", "seed", "shock")
#: an uploaded foundation record above this is refused (the page's upload limit)
MAX_RECORD_BYTES = 100_000
#: the dashboard refuses a run above this many time steps (about a minute of one core at 3 us a step); the CLI
#: runs more with --yes
MAX_RUN_STEPS = 2e7
#: an uploaded parameters file above this is refused (one is ~3 kB); the page says so beside the upload box, and
#: the browser's upload box refuses a larger file before sending it
MAX_UPLOAD_BYTES = 100_000
#: every serving command's --websocket-max-message-size (the README's, scripts/serve.sh's, the tests'): the
#: largest message the server takes from a browser. An upload at MAX_UPLOAD_BYTES is one message of about 4/3 of
#: it (base64); Bokeh's default, 20 MB, let any client push 20 MB messages at the server.
WEBSOCKET_MAX_MESSAGE_BYTES = 1_000_000
EXPORT_TIMEOUT_S = 120.0  # an export the worker has not written by then is reported as failed
ORBIT_ROLLOVER = 6000
WAVE_ROLLOVER = 4000
OVERLAY_COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"]


def _shared_fields(kind: str) -> tuple:
    """What a link carries of a study view's settings."""
    return SHARED_STUDY + (SHARED_ENVIRONMENT if kind == "environment" else ())


def _shown_value(v) -> str:
    return f"{v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def _merge(chunks: list[RunChunk]) -> RunChunk:
    last = chunks[-1]
    return RunChunk(
        *(np.concatenate([getattr(c, k) for c in chunks]) for k in ("t", "x", "y")), last.progress, last.sim_t
    )


class DashboardSession(MachineChoice, param.Parameterized):
    """State of one dashboard session (testable without a browser)."""

    preset = param.Selector(
        default="passive",
        objects=sorted(RotorParams.PRESETS),
        doc="Model preset: 'passive' (the recommended causal hysteretic ring) or 'paper' (the paper's skew ring); "
        "switching keeps the operating point",
    )
    machine = param.Selector(
        default="paper",
        objects=list(MACHINES),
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
    runs_started = param.Integer(0)
    runs_cancelled = param.Integer(0)
    table_rows = param.List([], doc="Combination-resonance table of the last spectrum: one dict per peak")
    marks = param.Dict(dict(f_vc_hz=None, f_base_hz=None), doc="Frequencies marked on the spectrum [Hz]")
    share_query = param.String("", doc="URL query that opens this view with the same parameters")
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
        self.rotor = rotor or RotorParams.preset(self.preset, **FIRST_VIEW)
        self.pool = pool if pool is not None else default_pool()  # (an empty pool is falsy: it has a len)
        self.worker = None
        self._pending = None  # a request waiting for a worker
        self._idle_since = time.perf_counter()
        self._connected = connected  # () -> bool: a browser is attached (None: always)
        self._doc = None  # the Bokeh document served (attach_document); None: calls run where they are made
        self._last_heard = time.perf_counter()  # the worker's last message or CPU progress (_watch_stall)
        self._last_cpu = None
        self._loop_thread = threading.get_ident()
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
        self.studies = {kind: StudyStore(kind) for kind in VIEWS.values() if kind}  # the views the page has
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
            store.param.watch(lambda *e: self._update_share(), list(_shared_fields(store.kind)))
        self._update_share()

    def attach_document(self, doc) -> None:
        """Serve this session in ``doc``: entry points called off the loop (see :func:`on_loop`) are queued on
        it. Call from the thread that builds the page (the server's loop)."""
        self._doc = doc
        self._loop_thread = threading.get_ident()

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
        """Close this session's worker (the next run starts a new one)."""
        if self.worker is not None:
            self.pool.release(self)
            self.worker = None
            self.status = f"worker released ({why}); the next run starts a new one"

    def _send(self, request) -> None:
        """Send a run request now, or keep it until the pool grants a worker."""
        self._last_heard = time.perf_counter()  # the stall clock starts with the request, not the last poll
        if self.start_worker():
            self._pending = None
            self.worker.send(request)
        else:
            self._pending = request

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

    def _update_share(self) -> None:
        from urllib.parse import urlencode

        values = {k: getattr(self.rotor, k) for k in LIVE_PARAMS}
        values.update({k: getattr(self, k) for k in SHARED_SESSION})
        if not self.machine_shareable():  # an upload or an edit lives on this server only: the page says so
            del values["machine"], values["orbit_node"]
        kind = VIEWS.get(self.view)
        if kind:  # a study view: its range too
            store = self.studies[kind]
            values.update({f"{kind}.{k}": getattr(store, k) for k in _shared_fields(kind)})
        self.share_query = "?" + urlencode({k: f"{v:.10g}" if isinstance(v, float) else v for k, v in values.items()})

    def apply_query(self, args: dict) -> list[str]:
        """Set parameters from a shared link's query (``{name: [bytes or str]}``, as Panel gives them): each
        checked like a typed value; returns the reasons for the ones refused (the rest are applied)."""
        refused = []
        with param.parameterized.batch_call_watchers(self.rotor):
            for key, raw in args.items():
                try:
                    text = raw[0].decode("utf-8") if isinstance(raw[0], bytes) else str(raw[0])
                except UnicodeDecodeError:
                    refused.append(f"{key}: not UTF-8 text ({bytes(raw[0])[:40]!r})")
                    continue
                if len(text) > 200:
                    refused.append(f"{key}: a value of {len(text)} characters (at most 200)")
                    continue
                try:
                    reason = self._apply_link_value(key, text)
                except Exception as e:  # whatever a link holds, the page is built and says why
                    reason = f"{key[:60]}: {type(e).__name__}: {e}"
                if reason:
                    refused.append(reason)
        self.input_error = ""
        self.link_notice = self._refusal_notice("The link", refused)
        return refused

    def _apply_link_value(self, key: str, text: str) -> str | None:
        """One value of a shared link, checked as if typed; the reason if refused."""
        if "." in key and key.split(".", 1)[0] in self.studies:
            kind, name = key.split(".", 1)
            reason = self._apply_study_value(self.studies[kind], name, text)
            return f"{key[:60]}: {reason}" if reason else None
        if key in SHARED_SESSION:
            par = self.param[key]
            try:
                value = float(text) if isinstance(par, param.Number) else text
                if isinstance(value, float) and not np.isfinite(value):
                    raise ValueError(f"must be finite, got {text}")
                self.param.update(**{key: value})
            except (ValueError, TypeError) as e:
                return f"{key}: {e}"
            return None
        if key in LIVE_PARAMS:
            par = self.rotor.param[key]
            try:
                value = text if isinstance(par, param.Selector) else float(text)
            except ValueError:
                return f"{key}: cannot read {text!r}"
            return self.set_value(key, value)
        return f"{key[:60]}: not a setting a link can carry"

    def _refusal_notice(self, source: str, refused: list[str]) -> str:
        """What the page says at its top about values it refused: each with its reason, and what it uses."""
        if not refused:
            return ""
        shown = refused[:8] + ([f"... and {len(refused) - 8} more"] if len(refused) > 8 else [])
        in_force = ", ".join(f"{k} = {_shown_value(getattr(self.rotor, k))}" for k in OPERATING_POINT)
        return (
            f"{source} had {len(refused)} value(s) this page refused: "
            + "; ".join(shown)
            + f". It runs with the values shown instead ({in_force}, preset {self.preset}, "
            f"ring {self.rotor.ring_model})."
        )

    @staticmethod
    def _apply_study_value(store: StudyStore, name: str, text: str) -> str | None:
        if name not in _shared_fields(store.kind):
            return "not a study setting"
        par = store.param[name]
        try:
            if isinstance(par, param.Boolean):
                value = {"true": True, "false": False}[text.lower()]
            elif isinstance(par, param.Integer):
                value = int(text)
            elif isinstance(par, param.Number):
                value = float(text)
                if not np.isfinite(value):
                    raise ValueError(f"must be finite, got {text}")
            else:
                value = text
            store.param.update(**{name: value})
        except (ValueError, KeyError, TypeError) as e:
            return str(e) or f"cannot read {text!r}"
        return None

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
        name = {"response": self.studies["response"].variable, "bifurcation": "base_frequency_hz"}[kind]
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
                self._on_chunk(_merge(chunks))
                chunks = []
            self._dispatch(m)
        if chunks:
            self._on_chunk(_merge(chunks))
        if not self.busy() and self._idle_since is None:
            self._idle_since = time.perf_counter()

    def _watch_connection(self) -> bool:
        """A session whose browser has gone (tab closed: no websocket) for a second gives its worker back at
        once, not when the server discards the session many seconds later. False while gone."""
        if self._connected is None or self._connected():
            self._gone_since = None
            return True
        now = time.perf_counter()
        if self._gone_since is None:
            self._gone_since = now
        elif now - self._gone_since >= 1.0 and (self.worker is not None or self._pending is not None):
            self._pending = None
            self.give_up_worker("the page was closed")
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
            self._lose_worker(
                f"the simulation worker stopped answering: no message and no CPU time for {now - self._last_heard:.0f} "
                f"s (process state {state}); it was ended and replaced"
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

    def _dispatch(self, m) -> None:
        if isinstance(m, msg.Ready):
            if self.status.startswith("starting the worker"):
                self.status = "ready: move a slider or press Run"
            return
        if isinstance(m, msg.Cancelled):
            self.worker_cancelled_jobs.append(m.job)
        if getattr(m, "job", None) != self.job:
            return  # a dropped run's last words
        study = self.studies.get(self.active_study) if self.active_study else None
        if study is not None:
            self._dispatch_study(study, m)
            return
        if isinstance(m, msg.Event):
            handler = {
                RunStarted: self._on_started,
                RunSpectrum: self._on_spectrum,
                RunModes: self._on_modes,
                RunDone: self._on_done,
            }.get(type(m.event))
            if handler:
                handler(m.event)
        elif isinstance(m, msg.BatchItem):
            self._on_batch_item(m)
        elif isinstance(m, msg.BatchDone):
            self.running = False
            self._idle_since = time.perf_counter()
            self.progress = 100
            self.status = f"run {self.job}: comparison set done"
        elif isinstance(m, msg.Cancelled):
            if self.running:  # dropped without a final result (a run that had not started)
                self.running = False
                self._idle_since = time.perf_counter()
                self.status = f"run {self.job}: stopped at {self.progress}%"
        elif isinstance(m, msg.Failed):
            self.running = False
            self.alert_text = f"Simulation error: {m.text.splitlines()[0]}"
            self.status = f"run {self.job}: failed"

    def _dispatch_study(self, store: StudyStore, m) -> None:
        if isinstance(m, msg.Event) and isinstance(m.event, STUDY_EVENTS):
            store.on_event(m.event)
            if isinstance(m.event, StudyDone):
                self._idle_since = time.perf_counter()
        elif isinstance(m, msg.Failed):
            store.failed(m.text.splitlines()[0])
        elif isinstance(m, msg.Cancelled) and store.running:
            store.running = False
            store.status = f"study {store.job}: stopped after {store.points} points"

    def _on_started(self, e: RunStarted) -> None:
        self.marks = dict(f_vc_hz=e.f_vc_hz, f_base_hz=e.f_base_hz)
        self.static_xy = (e.static_x_m, e.static_y_m)
        self.steady_from_s = e.steady_from_s
        # at a bearing node the orbit is relative to its outer ring: the clearance circle, centred where the
        # rings are concentric (the orbit is drawn about static equilibrium)
        at_bearing = e.node in (0, self.rotor.n_elements) and e.relative_to_housing
        c = self.rotor.clearance_m * 1e6
        self.clearance.data = (
            dict(x=[-e.static_x_m * 1e6], y=[-e.static_y_m * 1e6], r=[c]) if at_bearing else dict(x=[], y=[], r=[])
        )
        self.poincare.data = dict(x=[], y=[])
        self.peak_labels.data = dict(f=[], a=[], text=[])
        self.status = f"run {self.job}: running (dt {e.dt_s * 1e6:.1f} us, {e.n_steps} steps)"

    def _on_chunk(self, c: RunChunk) -> None:
        x0, y0 = self.static_xy
        xs = (np.asarray(c.x) - x0) * 1e6
        ys = (np.asarray(c.y) - y0) * 1e6
        steady = np.asarray(c.t) >= self.steady_from_s  # the orbit leaves the start-up transient out
        if steady.any():
            self.orbit.stream(dict(x=xs[steady], y=ys[steady]), rollover=ORBIT_ROLLOVER)
        self.wave.stream(dict(t=np.asarray(c.t), x=xs, y=ys), rollover=WAVE_ROLLOVER)
        self.chunks_received += 1
        if self.first_points_s is None and self._t_request is not None:
            self.first_points_s = time.perf_counter() - self._t_request
        self.progress = int(round(100 * min(c.progress, 1.0)))
        self.status = f"run {self.job}: t = {c.sim_t:.3f} s ({self.progress}%)"

    def _on_spectrum(self, s: RunSpectrum) -> None:
        self.spectrum.data = dict(f=np.asarray(s.f_hz), a_x=np.maximum(s.a_x_m, 1e-13), a_y=np.maximum(s.a_y_m, 1e-13))
        cols = table_columns(s.table)
        self.table_rows = [dict(zip(cols, row)) for row in zip(*cols.values())]
        self.spectrum_resolution_hz = s.resolution_hz
        labelled = sorted((r for r in s.table if r["relation"]), key=lambda r: -r["amplitude_m"])[:10]
        self.peak_labels.data = dict(
            f=[r["freq_hz"] for r in labelled],
            a=[max(r["amplitude_m"], 1e-13) for r in labelled],
            text=[r["relation"] for r in labelled],
        )
        if s.poincare_x_m is not None:
            x0, y0 = self.static_xy
            self.poincare.data = dict(
                x=(np.asarray(s.poincare_x_m) - x0) * 1e6, y=(np.asarray(s.poincare_y_m) - y0) * 1e6
            )

    def _on_modes(self, e: RunModes) -> None:
        d = e.summary
        flexible = [(f, z, w) for f, z, w in zip(d["frequencies_hz"], d["damping_ratios"], d["whirl"]) if f > 1.0]
        freqs = ", ".join(f"{f:.1f} Hz ({w[0]}, zeta {z:.3f})" for f, z, w in flexible[:4])
        cc = d["closed_clearance"]
        unstable = cc["unstable_modes"]
        verdict = "stable" if d["stable"] else "UNSTABLE"
        cc_text = (
            "stable"
            if not unstable
            else "UNSTABLE: "
            + ", ".join(f"{u['whirl']} {u['freq_hz']:.1f} Hz zeta {u['damping_ratio']:.3f}" for u in unstable)
        )
        from rotor_core import paper

        if self.machine == PAPER:
            what = f"{d['ring_model']} ring, Rayleigh xi {100 * d['rayleigh_xi'][0]:.2g}%"
            paper_line = f" Paper: first natural frequency {paper.FIRST_NATURAL_HZ:g} Hz."
        else:
            what, paper_line = assumption_text(self.rotor.values()), ""
        self.modes_text = (
            f"**Modes** ({what}, linearised about static equilibrium): {freqs}; {verdict}. With the clearance "
            f"closed (bearings {cc['bearing_stiffness_n_m']:.2g} N/m): {cc_text}.{paper_line}"
        )

    def _on_done(self, e: RunDone) -> None:
        self.running = False
        self._idle_since = time.perf_counter()
        self.progress = int(round(100 * e.progress))
        self.last_done = e
        self.last_result, self.last_result_job = e.result, self.job
        st = e.steady
        if e.stopped:
            t_end = float(e.result.t[-1]) if len(e.result.t) else 0.0
            self.status = f"run {self.job}: stopped at {self.progress}% (t = {t_end:.3f} s); its data can be exported"
        elif st.diverged:
            self.alert_text = st.divergence_reason or "diverged"
            self.status = f"run {self.job}: DIVERGED at t = {st.diverged_at_s:.3f} s"
        else:
            change = e.result.settle_change
            how = (
                "settled"
                if st.settled
                else (
                    f"not settled yet (last windows differ by {100 * change:.2g}%): run longer"
                    if np.isfinite(change)
                    else "too short to judge settling"
                )
            )
            self.status = f"run {self.job}: done, {how}"

    def _on_batch_item(self, d: msg.BatchItem) -> None:
        x = (np.asarray(d.x) - np.mean(d.x)) * 1e6
        y = (np.asarray(d.y) - np.mean(d.y)) * 1e6
        label = d.label + (f" (diverged at {d.diverged_at_s:.2f} s)" if d.diverged_at_s is not None else "")
        self._add_overlay(x, y, label)
        self.progress = int(100 * (d.index + 1) / d.count)
        self.status = f"run {self.job}: comparison {d.index + 1}/{d.count}"

    # ------------------------------------------------------------------ export
    def export(self, kind: str, path: str, study: str | None = None) -> None:
        """Write the last finished run's (or study's) ``kind`` file ("csv", "npz", "report") at ``path``; called
        from an export's thread. The worker, which holds the same result, writes it: this process only waits on
        the pipe, so its loop and GIL stay free (a 35 MB CSV formatted on a thread here held /liveness 2.6 s
        under Panel 1.11). A worker started since that run (the old one was lost) is sent the result first."""
        store = self.studies[study] if study else None
        source, job = (store.result, store.job) if store else (self.last_result, self.last_result_job)
        if source is None:
            raise LookupError(f"no finished {'study' if study else 'run'} yet")
        if self.worker is None:
            write_export(kind, source, path, study=store is not None)  # no worker (tests): here, on this thread
            return
        self._export_token += 1
        request = msg.ExportRequest(f"export-{self._export_token}", kind, path, job, study)
        answer = self.worker.request_export(request, EXPORT_TIMEOUT_S)
        if answer is not None and answer.missing:
            request.source = source
            answer = self.worker.request_export(request, EXPORT_TIMEOUT_S)
        if answer is None:
            raise RuntimeError(f"the worker gave no answer within {EXPORT_TIMEOUT_S:g} s")
        if answer.error:
            raise RuntimeError(answer.error)

    def export_params(self, path: str) -> None:
        """Every parameter in force as JSON (what ``rotor-core ... --params FILE`` and the upload read)."""
        with atomic_open(path, "w") as fh:
            fh.write(self.rotor.to_json())

    @on_loop
    def load_params(self, data: bytes) -> str | None:
        """Take every parameter from an uploaded JSON file (checked as a whole first); the reason if refused."""
        try:
            if len(data) > MAX_UPLOAD_BYTES:
                raise ValueError(
                    f"parameters file: {len(data):,} bytes, above the {MAX_UPLOAD_BYTES // 1000:,} kB a parameters "
                    "file may have here"
                )
            try:
                text = data.decode("utf-8")
            except UnicodeDecodeError as e:
                raise ValueError(f"parameters file: not UTF-8 text (byte {e.start})") from None
            loaded = RotorParams.from_json(text, models=False)  # the page runs the paper's machine
            cost = self._cost_problem(loaded)
            if cost:
                raise ValueError(f"parameters file: {cost}")
        except ValueError as e:
            self.input_error = str(e)
            self.link_notice = f"The uploaded file was refused: {e}. The page keeps the values shown."
            return self.input_error
        self.input_error = ""
        self.link_notice = ""
        with param.parameterized.batch_call_watchers(self.rotor):
            self.rotor.param.update(**loaded.values())
        self.status = "parameters loaded from the file"
        return None

    @on_loop
    @on_loop
    def store_record(self, data: bytes, filename: str) -> str | None:
        """An uploaded foundation record kept on this server for the environment view (checked when the study
        starts: refusals name the line there). Returns the reason if refused now (its size)."""
        import hashlib
        import re
        import tempfile
        from pathlib import Path

        from rotor_core.atomic import atomic_open

        store = self.studies["environment"]
        if len(data) > MAX_RECORD_BYTES:
            return f"{len(data):,} bytes, above the {MAX_RECORD_BYTES // 1000} kB a record may have here"
        suffix = ".npz" if str(filename).lower().endswith(".npz") else ".csv"
        folder = Path(tempfile.gettempdir()) / "rotor-records" / hashlib.sha256(data).hexdigest()[:16]
        folder.mkdir(parents=True, exist_ok=True)
        stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", Path(filename or "record").stem)[:60].strip("._") or "record"
        path = folder / (stem + suffix)
        with atomic_open(path, "wb") as fh:
            fh.write(data)
        store.param.update(
            record_path=str(path), record_name=f"{stem}{suffix} ({len(data):,} bytes)", motion_kind="record"
        )
        return None

    def export_failed(self, what: str, why: str) -> None:
        """An export that could not be made (called from the export's thread or the loop): said in the page."""
        self.alert_text = f"The {what} download could not be made: {why}"

    def close(self) -> None:
        self._pending = None
        self.pool.release(self)
        self.worker = None
