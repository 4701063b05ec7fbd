"""One session's study views' stores: what each study runs over (in display units), its state, and the sources
its figures stream from. The session owns one :class:`StudyStore` per kind and routes the worker's
:mod:`rotor_core.studies` events to it; what differs between kinds (defaults, sources, how rows fill them) is the
kind's :class:`~rotor_dashboard.kinds.KindView`, so this file has no switch over kinds.
"""

from __future__ import annotations

import param
from bokeh.models import ColumnDataSource

from rotor_core.studies import Spec, StudyCurve, StudyDone, StudyPoint, StudyStarted, StudyTick, kind_of, spec_fields
from rotor_core.studies import study_spec as make_spec

from .kinds import KIND_VIEWS, kind_view

#: the views, as the page's selector names them (the first is the single run)
VIEWS = {"single run": None, **{name: v.kind for name, v in KIND_VIEWS.items()}}
#: a study above this many time steps at most is refused (about 5 minutes of one core at 3 us a step)
MAX_STUDY_STEPS = 1e8
_STORE_CLASSES: dict = {}  # kind -> its store's class (StudyStore.of)


class StudyStore(param.Parameterized):
    """One study view's state: the range it runs over (display units: Hz, mm, rpm), what it has received, its
    sources; :meth:`spec` makes the SI :class:`~rotor_core.studies.Spec` of its kind."""

    start = param.Number(0.0, doc="From (Hz, mm or rpm as the view says)")
    stop = param.Number(1.0, doc="To (Hz, mm or rpm as the view says)")
    n = param.Integer(10, bounds=(1, 400), doc="Number of cases, speeds or frames")
    duration_s = param.Number(0.5, bounds=(0.05, 10.0), doc="Steady window recorded per case [s]")
    max_discard_s = param.Number(4.0, bounds=(0.0, 20.0), doc="Longest start-up discarded while settling [s]")
    status = param.String("not run yet: press Start (it uses the parameters on the left)")
    progress = param.Integer(0, bounds=(0, 100))
    running = param.Boolean(False)
    job = param.Integer(0)
    points = param.Integer(0, doc="Points received")
    summary = param.String("", doc="What the finished study found, in computed words")
    snippet = param.String("", doc="The notebook API's code that runs the finished study again")
    command = param.String("", doc="The shell command that runs the finished study again")
    pin_job = param.Integer(0, doc="Counts pins and clears of A (the view redraws A on it)")
    comparison_text = param.String("", doc="A against B (the last study): what differs")
    kind_view = None  # the kind's KindView: set on the kind's subclass (StudyStore.of)

    @classmethod
    def of(cls, kind: str, **kw) -> StudyStore:
        """The store of ``kind``: an instance of the subclass that declares the kind's own fields
        (:meth:`KindView.parameters <rotor_dashboard.kinds.KindView.parameters>`), made once per registered view."""
        view = kind_view(kind)
        made = _STORE_CLASSES.get(kind)
        if made is None or made.kind_view is not view:  # a view registered again (a test's) gets a class of its own
            made = type(f"{type(view).__name__}Store", (cls,), dict(view.parameters(), kind_view=view))
            _STORE_CLASSES[kind] = made
        return made(kind, **kw)

    def __init__(self, kind: str, **kw) -> None:
        super().__init__(**kw)
        self.kind = kind
        view = self.kind_view
        if view is None or view.kind != kind:
            raise TypeError(f"make a study store with StudyStore.of({kind!r}), which declares its kind's fields")
        self.param.update(**view.defaults)
        self.result: dict | None = None
        self.pinned: dict | None = None  # a finished study pinned as A
        self.pinned_job = 0
        self.rows: list = []
        self.meta: dict = {}
        self.started: StudyStarted | None = None
        self.curve_rows: list = []  # a curve's rows (the frequency response's harmonic balance)
        self.table_rows: list = []  # a finished study's table (the environment's per bearing)
        for attr, (suffix, columns) in view.sources().items():
            setattr(self, attr, ColumnDataSource(columns, name=f"{kind}_{suffix}"))
        view.setup(self)

    # ------------------------------------------------------------------ the request
    def spec(self) -> Spec:
        """The SI spec of what the view shows (A is typed in mm, unbalance in g mm), with the fields its kind
        takes."""
        scale = self.kind_view.scale(self)
        form = dict(
            start=float(self.start) * scale,
            stop=float(self.stop) * scale,
            n=int(self.n),
            duration_s=float(self.duration_s),
            max_discard_s=float(self.max_discard_s),
            **self.kind_view.form(self),
        )
        taken = spec_fields(self.kind)
        return make_spec(self.kind, **{k: v for k, v in form.items() if k in taken})

    def begin(self, job: int, spec: Spec, steps: int, backend: str) -> None:
        self.job, self.running, self.progress, self.points = job, True, 0, 0
        self.result, self.rows, self.meta, self.started, self.summary = None, [], {}, None, ""
        self.snippet = self.command = ""
        self.curve_rows, self.table_rows = [], []
        for attr in self.kind_view.sources():
            getattr(self, attr).data = self.kind_view.empty(attr, self)
        self.status = f"study {job}: starting ({f'at most {steps:,} time steps, ' if steps else ''}{backend})"

    # ------------------------------------------------------------------ the events
    def on_event(self, e) -> None:
        if isinstance(e, StudyStarted):
            self.started, self.meta = e, dict(e.meta)
            self.kind_view.started(self, e)
            self.status = f"study {self.job}: {e.text}"
        elif isinstance(e, StudyPoint):
            self.rows += e.rows
            self.points = len(self.rows)
            self.progress = int(round(100 * e.done / max(e.total, 1)))
            said = self.kind_view.points(self, e)
            self.status = said or f"study {self.job}: {e.done} of {e.total} ({self.progress}%)"
        elif isinstance(e, StudyCurve):
            self.kind_view.curve(self, e)
            what = "complete" if e.done else "so far"
            self.status = f"study {self.job}: {e.text}: {len(self.curve_rows)} points {what}; time simulations next"
        elif isinstance(e, StudyTick):
            self.status = f"study {self.job}: {e.done} of {e.total} done, waiting for cases running elsewhere"
        elif isinstance(e, StudyDone):
            self.result, self.running = e.result, False
            self.meta = e.result["meta"]
            self.kind_view.done(self, e)  # the whole study once more: what was streamed, in full and in order
            self.summary = kind_of(self.kind).summary(e.result)
            from rotor_core.studies.snippet import result_line, result_snippet

            from .comparison import study_comparison_text
            from .uploads import public

            # a record by its file name (the model is named by its file name by the writers themselves: its
            # parameters must still name the file they were read from)
            shown = dict(e.result, spec=public(e.result["spec"]))
            self.snippet, self.command = result_snippet(shown), result_line(shown)
            self.comparison_text = study_comparison_text(self)
            how = "stopped" if e.stopped else "done"
            what = self.kind_view.what(e.result)
            self.status = f"study {self.job}: {how}, {what} in {e.wall_s:.1f} s; it can be exported"

    def pin(self) -> str | None:
        """The finished study as A (the reason if there is none)."""
        from .comparison import study_comparison_text

        if self.result is None or self.running:
            self.comparison_text = "Nothing to pin yet: pin a finished study."
            return self.comparison_text
        self.pinned, self.pinned_job = self.result, self.job
        self.pin_job += 1
        self.comparison_text = study_comparison_text(self)
        return None

    def clear_pin(self) -> None:
        self.pinned, self.comparison_text = None, ""
        self.pin_job += 1

    def failed(self, text: str) -> None:
        self.running = False
        self.status = f"study {self.job}: failed: {text}"
