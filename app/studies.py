"""One session's study views' stores: what each study runs over (in display units), its state, and the sources
its figures stream from. The session owns one :class:`StudyStore` per kind and routes the worker's
:mod:`rotor_core.studies` events to it; the store turns rows into columns with the report's own functions
(:mod:`rotor_core.report.study_figures`), so the dashboard and the study report draw the same thing.
"""

from __future__ import annotations

import param
from bokeh.models import ColumnDataSource

from rotor_core.report import environment_figures as ef
from rotor_core.report import study_figures as sf
from rotor_core.studies import Spec, StudyCurve, StudyDone, StudyPoint, StudyStarted, StudyTick, kind_of, spec_fields
from rotor_core.studies import study_spec as make_spec

#: the views, as the page's selector names them (the first is the single run)
VIEWS = {
    "single run": None,
    "frequency response": "response",
    "run-up": "runup",
    "Campbell": "campbell",
    "bifurcation": "bifurcation",
    "environment": "environment",
}
#: each study's defaults: (from, to, points) in the unit its view shows
DEFAULTS = {
    "response": (10.0, 300.0, 20),
    "runup": (0.0, 10000.0, 50),
    "campbell": (0.0, 20000.0, 41),
    "bifurcation": (60.0, 140.0, 17),
    "environment": (0.0, 0.0, 1),  # no range: one run in the motion the view describes
}
#: the environment view's first PSD table: assets/environments/helicopter_like_psd.csv's (a stated, helicopter-like
#: profile, not a standard's), with the 4/rev and 8/rev tones of a 5.4 Hz main rotor on top
DEFAULT_PSD = "frequency_hz,psd_g2_hz\n10,0.002\n40,0.02\n300,0.02\n500,0.004\n"
DEFAULT_TONES = "21.6:2.66e-4,43.2:4.0e-5"
MOTION_KINDS = ("random", "tones", "shock", "record")
#: the frequency response's range per swept quantity: f_base [Hz] or A [mm]
RESPONSE_RANGES = {"base_frequency_hz": (10.0, 300.0, 20), "base_amplitude_m": (0.1, 0.8, 8)}
#: a study above this many time steps at most is refused (about 5 minutes of one core at 3 us a step)
MAX_STUDY_STEPS = 1e8


class StudyStore(param.Parameterized):
    """One study view's state: the range it runs over (display units: Hz, mm, rpm), what it has received, its
    sources; :meth:`spec` makes the SI :class:`~rotor_core.studies.Spec` of its kind."""

    start = param.Number(0.0, doc="From (Hz, mm or rpm as the view says)")
    stop = param.Number(1.0, doc="To (Hz, mm or rpm as the view says)")
    n = param.Integer(10, bounds=(1, 400), doc="Number of cases, speeds or frames")
    variable = param.Selector(
        default="base_frequency_hz", objects=["base_frequency_hz", "base_amplitude_m"], doc="Swept quantity"
    )
    duration_s = param.Number(0.5, bounds=(0.05, 10.0), doc="Steady window recorded per case [s]")
    max_discard_s = param.Number(4.0, bounds=(0.0, 20.0), doc="Longest start-up discarded while settling [s]")
    accel_rad_s2 = param.Number(200.0, bounds=(1e-3, 1e5), doc="Run-up acceleration [rad/s^2]")
    unbalance_g_mm = param.Number(10.0, bounds=(0.0, 1e6), doc="Run-up unbalance [g mm] (paper: 10)")
    with_base_excitation = param.Boolean(False, doc="Run-up with the base excitation (the paper's have none)")
    harmonic_balance = param.Boolean(True, doc="Frequency response: the harmonic-balance curve first")
    motion_kind = param.Selector(default="random", objects=list(MOTION_KINDS), doc="Environment: the kind of motion")
    tones = param.String(
        DEFAULT_TONES, doc="Environment: tones f_hz:amplitude_m[:phase_deg[:x|y|xy]],... (on random too)"
    )
    psd_csv = param.String(DEFAULT_PSD, doc="Environment: the acceleration PSD table (CSV: frequency_hz,psd_g2_hz)")
    seed = param.Integer(1, bounds=(0, 2**31 - 1), doc="Environment: the random motion's seed")
    shock = param.String("half-sine:20:11", doc="Environment: shock SHAPE:PEAK_G:MS (half-sine or haversine)")
    record_path = param.String("", doc="Environment: the uploaded record's file on this server (set by the upload)")
    record_name = param.String("", doc="Environment: the uploaded record's name, as shown")
    status = param.String("not run yet: press Start (it uses the parameters on the left)")
    progress = param.Integer(0, bounds=(0, 100))
    running = param.Boolean(False)
    job = param.Integer(0)
    points = param.Integer(0, doc="Points received")
    summary = param.String("", doc="What the finished study found, in computed words")

    def __init__(self, kind: str, **kw) -> None:
        super().__init__(**kw)
        self.kind = kind
        self.start, self.stop, self.n = DEFAULTS[kind]
        if kind == "bifurcation":
            self.duration_s, self.max_discard_s = 1.0, 4.0
        if kind == "environment":
            self.duration_s, self.max_discard_s = 2.0, 0.5  # the record, the lead-in from rest
        self.param.watch(self._variable_range, ["variable"])
        self.result: dict | None = None
        self.rows: list = []
        self.meta: dict = {}
        self.started: StudyStarted | None = None
        self.src = ColumnDataSource(self._empty(), name=f"{kind}_source")
        self.bad_src = ColumnDataSource(sf.response_diverged_columns([], "base_frequency_hz"), name=f"{kind}_bad")
        self.extra_src = ColumnDataSource(sf.campbell_unstable_columns([]), name=f"{kind}_unstable")
        self.env_src = ColumnDataSource(sf.envelope_columns([], []), name=f"{kind}_envelope")
        self.lines_src = ColumnDataSource(sf.order_line_columns(0.0, 0.0, 1.0), name=f"{kind}_lines")
        self.cross_src = ColumnDataSource(sf.crossing_columns([]), name=f"{kind}_crossings")
        self.hb_src = ColumnDataSource(sf.hb_columns([], "base_frequency_hz"), name=f"{kind}_harmonic_balance")
        self.jump_src = ColumnDataSource(sf.jump_columns([], [], "base_frequency_hz"), name=f"{kind}_jumps")
        self.curve_rows: list = []
        self.input_src = ColumnDataSource(ef.input_columns(None), name=f"{kind}_input_psd")
        self.table_src = ColumnDataSource(ef.table_columns(None), name=f"{kind}_psd_table")
        self.response_src = ColumnDataSource(ef.response_columns(None), name=f"{kind}_response_psd")
        self.table_rows: list = []

    def _variable_range(self, event) -> None:
        """A sweep over A starts from its own range (mm), over f_base from its (Hz)."""
        self.start, self.stop, self.n = RESPONSE_RANGES[event.new]

    def _empty(self) -> dict:
        return {
            "response": lambda: sf.response_columns([], "base_frequency_hz"),
            "campbell": lambda: sf.campbell_columns([]),
            "bifurcation": lambda: sf.bifurcation_columns([]),
            "runup": lambda: sf.cascade_columns([]),
            "environment": lambda: {},
        }[self.kind]()

    # ------------------------------------------------------------------ the request
    def spec(self) -> Spec:
        """The SI spec of what the view shows (A is typed in mm, unbalance in g mm), with the fields its kind
        takes."""
        scale = 1e-3 if self.kind == "response" and self.variable == "base_amplitude_m" else 1.0
        form = dict(
            start=float(self.start) * scale,
            stop=float(self.stop) * scale,
            n=int(self.n),
            variable=self.variable,
            duration_s=float(self.duration_s),
            max_discard_s=float(self.max_discard_s),
            accel_rad_s2=float(self.accel_rad_s2),
            unbalance_kgm=float(self.unbalance_g_mm) * 1e-6,
            with_base_excitation=bool(self.with_base_excitation),
            harmonic_balance=bool(self.harmonic_balance),
            motion=self.motion() if self.kind == "environment" else {},
        )
        taken = spec_fields(self.kind)
        return make_spec(self.kind, **{k: v for k, v in form.items() if k in taken})

    def motion(self) -> dict:
        """The environment view's motion description (rotor_core.environment.motion_from_spec)."""
        tones = self.tones.strip()
        if self.motion_kind == "tones":
            return {"tones": tones}
        if self.motion_kind == "random":
            return {"psd_csv": self.psd_csv, "seed": int(self.seed), **({"tones": tones} if tones else {})}
        if self.motion_kind == "shock":
            return {"shock": self.shock.strip()}
        if not self.record_path:
            raise ValueError("record: upload a recorded acceleration (CSV or NPZ) first")
        return {"record_path": self.record_path}

    def begin(self, job: int, spec: Spec, steps: int, backend: str) -> None:
        self.job, self.running, self.progress, self.points = job, True, 0, 0
        self.result, self.rows, self.meta, self.started, self.summary = None, [], {}, None, ""
        self.src.data = self._empty()
        variable = getattr(spec, "variable", "base_frequency_hz")  # what a response sweeps
        if self.kind == "response":
            self.bad_src.data = sf.response_diverged_columns([], variable)
        self.extra_src.data = sf.campbell_unstable_columns([])
        self.env_src.data = sf.envelope_columns([], [])
        self.cross_src.data = sf.crossing_columns([])
        self.curve_rows = []
        self.hb_src.data = sf.hb_columns([], variable)
        self.jump_src.data = sf.jump_columns([], [], variable)
        self.input_src.data = ef.input_columns(None)
        self.table_src.data = ef.table_columns(None)
        self.response_src.data = ef.response_columns(None)
        self.table_rows = []
        self.status = f"study {job}: starting ({f'at most {steps:,} time steps, ' if steps else ''}{backend})"

    # ------------------------------------------------------------------ the events
    def on_event(self, e) -> None:
        if isinstance(e, StudyStarted):
            self.started, self.meta = e, dict(e.meta)
            spec = self.spec()
            if self.kind in ("campbell", "runup"):
                self.lines_src.data = sf.order_line_columns(spec.start, spec.stop, e.meta["b_n"])
            if self.kind == "runup":
                self.cross_src.data = sf.crossing_columns(e.meta["crossings"])
            self.status = f"study {self.job}: {e.text}"
        elif isinstance(e, StudyPoint):
            self._points(e)
        elif isinstance(e, StudyCurve):
            self.curve_rows += e.rows
            variable = self.meta.get("variable", "base_frequency_hz")
            self.hb_src.data = sf.hb_columns(self.curve_rows, variable)
            self.jump_src.data = sf.jump_columns(e.jumps, self.curve_rows, variable)
            what = "complete" if e.done else "so far"
            self.status = f"study {self.job}: {e.text}: {len(self.curve_rows)} points {what}; time simulations next"
        elif isinstance(e, StudyTick):
            self.status = f"study {self.job}: {e.done} of {e.total} done, waiting for cases running elsewhere"
        elif isinstance(e, StudyDone):
            self._done(e)

    def _points(self, e: StudyPoint) -> None:
        self.rows += e.rows
        self.points = len(self.rows)
        self.progress = int(round(100 * e.done / max(e.total, 1)))
        if self.kind == "environment":
            self.status = f"study {self.job}: running, {self.progress}%"
            return
        if self.kind == "response":
            ordered = sorted(self.rows, key=lambda r: r["value"])  # cases may finish out of order elsewhere
            variable = self.meta.get("variable", "base_frequency_hz")
            self.src.data = sf.response_columns(ordered, variable)
            self.bad_src.data = sf.response_diverged_columns(ordered, variable)
        elif self.kind == "campbell":
            self.src.stream(sf.campbell_columns(e.rows))
            self.extra_src.stream(sf.campbell_unstable_columns(e.rows))
        elif self.kind == "bifurcation":
            self.src.stream(sf.bifurcation_columns(e.rows))
        else:
            self.src.stream(sf.cascade_columns(e.rows))
            for r in e.rows:
                self.env_src.stream(sf.envelope_columns(r["env_speed_rpm"], r["env_amp_y_m"]))
        self.status = f"study {self.job}: {e.done} of {e.total} ({self.progress}%)"

    def _done(self, e: StudyDone) -> None:
        self.result, self.running = e.result, False
        self.meta = e.result["meta"]
        if self.kind == "campbell":
            self.cross_src.data = sf.crossing_columns(self.meta["crossings"])
        if self.kind == "runup":
            env = self.meta["envelope"]
            self.env_src.data = sf.envelope_columns(env["speed_rpm"], env["amp_y_m"])
        # the whole study once more as the figures' data: what was streamed point by point, in full and in order
        rows = e.result["rows"]
        if self.kind == "campbell":
            self.src.data = sf.campbell_columns(rows)
            self.extra_src.data = sf.campbell_unstable_columns(rows)
        elif self.kind == "bifurcation":
            self.src.data = sf.bifurcation_columns(rows)
        elif self.kind == "runup":
            self.src.data = sf.cascade_columns(rows)
        elif self.kind == "environment":
            self.input_src.data = ef.input_columns(self.meta)
            self.table_src.data = ef.table_columns(self.meta)
            self.response_src.data = ef.response_columns(self.meta)
            self.table_rows = rows
        self.summary = kind_of(self.kind).summary(e.result)
        how = "stopped" if e.stopped else "done"
        what = "one run" if self.kind == "environment" else f"{len(e.result['rows'])} points"
        self.status = f"study {self.job}: {how}, {what} in {e.wall_s:.1f} s; it can be exported"

    def failed(self, text: str) -> None:
        self.running = False
        self.status = f"study {self.job}: failed: {text}"
