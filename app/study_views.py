"""The study views: one :class:`StudyView` per study kind, on its :class:`~rotor_dashboard.studies.StudyStore`.
Each has its range inputs (in the view's units), Start / Stop, a status line and progress bar, the figures of
:mod:`rotor_core.report.study_figures` streaming from the store's sources, what it found in words, and its
exports (CSV, NPZ, offline HTML report). Tapping a frequency-response or bifurcation point opens that case in
the single-run view.
"""

from __future__ import annotations

import panel as pn

from rotor_core.report import environment_figures as ef
from rotor_core.report import study_figures as sf

from .session import DashboardSession
from .text import markdown_values, plain
from .views import ParamBox, download_button

#: per kind: (title, help, the store fields shown with their labels)
LAYOUT = {
    "response": (
        "Frequency response (the paper's Figs. 11, 13, 14)",
        "First the harmonic-balance curve (solid stable, dashed unstable, diamonds where it jumps: a fold), then "
        "one steady time simulation per value at the parameters on the left, plus a fixed-foundation reference for "
        "the amplitude ratio; cases without a steady state are marked with their growth. Tap a point to open it.",
        {
            "variable": "Swept quantity",
            "start": "From [Hz, or mm for A]",
            "stop": "To [Hz, or mm for A]",
            "n": "Cases",
            "duration_s": "Steady window per case [s]",
            "max_discard_s": "Longest start-up discarded [s]",
            "harmonic_balance": "Harmonic-balance curve first",
        },
    ),
    "runup": (
        "Run-up (the paper's Figs. 7, 8)",
        "A speed ramp with unbalance: the amplitude envelope against speed, and the cascade of spectra with the "
        "1X and VC (B_N x speed) lines; triangles and circles mark where the Campbell diagram crosses them.",
        {
            "start": "From [rpm]",
            "stop": "To [rpm]",
            "n": "Frames",
            "accel_rad_s2": "Acceleration [rad/s^2]",
            "unbalance_g_mm": "Unbalance [g mm]",
            "with_base_excitation": "With the base excitation",
        },
    ),
    "campbell": (
        "Campbell diagram and stability",
        "Natural frequencies against speed for the ring chosen on the left, about static equilibrium (colour: "
        "whirl); red crosses: modes with negative damping when the clearance is closed.",
        {"start": "From [rpm]", "stop": "To [rpm]", "n": "Speeds"},
    ),
    "bifurcation": (
        "Bifurcation diagram",
        "One steady run per f_base: its Poincare samples (once per base period) stacked against f_base, each run "
        "classified by the stated test. Tap a point to open that run.",
        {
            "start": "From f_base [Hz]",
            "stop": "To f_base [Hz]",
            "n": "Runs",
            "duration_s": "Steady window per run [s]",
            "max_discard_s": "Longest start-up discarded [s]",
        },
    ),
}
LAYOUT["environment"] = (
    "Foundation environment: tones, random motion, a shock or a record",
    "One run of the machine on the left (its base sine off: this motion replaces it) in the foundation motion "
    "described here, on every support. Random motion is synthesised from the PSD table (log-log between its "
    "points) with the seed; the tones are added on top (sine on random) or run alone; a shock is a half-sine or "
    "haversine pulse SHAPE:PEAK_G:MS; a record is an uploaded acceleration file (time_s, accel_y_g, ...). "
    "Shown: the input's realised PSD beside its table, the response PSDs, and per bearing the RMS, peaks, the "
    "fraction of time its clearance is open and its peak ball load (docs/base_motion.md).",
    {
        "motion_kind": "Motion",
        "tones": "Tones f_hz:amplitude_m[:phase_deg[:x|y|xy]],...",
        "psd_csv": "PSD table (CSV: frequency_hz,psd_g2_hz)",
        "seed": "Seed",
        "shock": "Shock SHAPE:PEAK_G:MS",
        "duration_s": "Record [s]",
        "max_discard_s": "Lead-in from rest [s]",
    },
)


def _cell(v, scale) -> str:
    if v is None:
        return ""
    return f"{v * scale:.4g}" if scale is not None and not isinstance(v, bool) else str(v)


VARIABLE_NAMES = {"f_base (Fig. 11/13)": "base_frequency_hz", "A (Fig. 14)": "base_amplitude_m"}
#: the environment table's columns: (row key, heading, scale to the unit shown)
ENVIRONMENT_TABLE = (
    ("where", "where", None),
    ("rms_x_m", "RMS x [um]", 1e6),
    ("rms_y_m", "RMS y [um]", 1e6),
    ("peak_x_m", "peak x [um]", 1e6),
    ("peak_y_m", "peak y [um]", 1e6),
    ("clearance_open_fraction", "clearance open [%]", 100.0),
    ("peak_ball_load_n", "peak ball load [N]", 1.0),
)


class StudyView(pn.viewable.Viewer):
    def __init__(self, session: DashboardSession, kind: str, **params) -> None:
        super().__init__(**params)
        self.session, self.kind = session, kind
        self.store = store = session.studies[kind]
        title, help_text, fields = LAYOUT[kind]
        inputs = []
        self.boxes = {}  # numeric inputs: they never show a value not in force (a refusal goes to the status)
        for name, lab in fields.items():
            css = [f"w-{kind}-{name}"]
            if name == "variable":
                inputs.append(
                    pn.widgets.Select.from_param(store.param[name], options=VARIABLE_NAMES, name=lab, css_classes=css)
                )
            elif name in ("with_base_excitation", "harmonic_balance"):
                inputs.append(pn.widgets.Checkbox.from_param(store.param[name], name=lab, css_classes=css))
            elif name == "motion_kind":
                inputs.append(pn.widgets.Select.from_param(store.param[name], name=lab, css_classes=css))
            elif name in ("tones", "shock"):
                inputs.append(pn.widgets.TextInput.from_param(store.param[name], name=lab, css_classes=css))
            elif name == "psd_csv":
                inputs.append(
                    pn.widgets.TextAreaInput.from_param(store.param[name], name=lab, height=120, css_classes=css)
                )
            else:
                box = pn.widgets.IntInput if name == "n" else pn.widgets.FloatInput
                self.boxes[name] = ParamBox(
                    store, name, box(label=lab, css_classes=css), refused=lambda r: setattr(store, "status", r)
                )
                inputs.append(self.boxes[name].widget)
        if kind == "environment":
            inputs.append(self._record_upload())
        # rows that wrap: a row of fixed-width inputs wider than the window widened the whole page (2439 px at 1280)
        self.inputs = pn.FlexBox(*inputs, sizing_mode="stretch_width")
        start = pn.widgets.Button(label="Start", color="primary", css_classes=[f"w-{kind}-run"])
        stop = pn.widgets.Button(label="Stop", color="warning", css_classes=[f"w-{kind}-stop-button"])
        start.on_click(lambda e: session.start_study(kind))
        stop.on_click(lambda e: session.stop())
        progress = pn.indicators.Progress(
            value=0, max=100, sizing_mode="stretch_width", css_classes=[f"w-{kind}-progress"]
        )
        store.param.watch(lambda e: setattr(progress, "value", e.new), ["progress"])
        status = pn.pane.Str(pn.bind(plain, store.param.status), css_classes=["rotor-status", f"w-{kind}-status"])
        summary = pn.pane.Markdown(
            pn.bind(markdown_values, store.param.summary),
            css_classes=[f"w-{kind}-summary"],
            sizing_mode="stretch_width",
        )
        fail = session.export_failed
        downloads = pn.FlexBox(
            *(
                download_button(
                    label, f"w-{kind}-{what}", lambda path, what=what: session.export(what, path, kind), name, fail
                )
                for label, what, name in (
                    ("Data (CSV)", "csv", f"rotor_{kind}.csv"),
                    ("Data (NPZ)", "npz", f"rotor_{kind}.npz"),
                    ("Report (HTML, offline)", "report", f"rotor_{kind}_report.html"),
                )
            ),
            sizing_mode="stretch_width",
        )
        self.figures = self._figures()
        self.layout = pn.Column(
            pn.pane.Markdown(f"### {title}\n{help_text}", sizing_mode="stretch_width"),
            self.inputs,
            pn.Row(start, stop),
            pn.Row(status, progress, sizing_mode="stretch_width"),
            *[pn.pane.Bokeh(f, sizing_mode="stretch_width") for f in self.figures],
            *([self._environment_table()] if kind == "environment" else []),
            summary,
            downloads,
            sizing_mode="stretch_width",
            css_classes=[f"w-view-{kind}"],
        )

    def _figures(self) -> list:
        s, kind = self.store, self.kind
        if kind == "response":
            figs = list(
                sf.response_plots(
                    s.src,
                    s.bad_src,
                    "base_frequency_hz",
                    hb_src=s.hb_src,
                    jump_src=s.jump_src,
                    sizing_mode="stretch_width",
                )
            )
            s.param.watch(self._relabel_response, ["variable"])
            s.src.selected.on_change("indices", self._tapped(s.src))
            s.bad_src.selected.on_change("indices", self._tapped(s.bad_src))
            return figs
        if kind == "campbell":
            fig = sf.campbell_live_plot(s.src, s.extra_src, s.lines_src, s.cross_src, sizing_mode="stretch_width")
            s.param.watch(lambda e: self._campbell_range(fig), ["points"])
            return [fig]
        if kind == "bifurcation":
            fig = sf.bifurcation_plot(s.src, sizing_mode="stretch_width")
            fig.add_tools("tap")
            s.src.selected.on_change("indices", self._tapped(s.src, column="f"))
            return [fig]
        if kind == "environment":
            return [*ef.environment_plots(s.input_src, s.table_src, s.response_src, sizing_mode="stretch_width")]
        env, cas = sf.runup_plots(s.env_src, s.src, s.lines_src, s.cross_src, 1000.0, sizing_mode="stretch_width")
        s.param.watch(lambda e: self._cascade_range(cas), ["points"])
        return [env, cas]

    def _record_upload(self):
        """The record's upload box: the file is checked when the study starts (refusals in its status)."""
        drop = pn.widgets.FileDropper(
            name="Record (CSV or NPZ)", multiple=False, max_file_size="100KB", css_classes=["w-environment-record"]
        )
        shown = pn.pane.Str(pn.bind(plain, self.store.param.record_name), css_classes=["w-environment-record-name"])

        def uploaded(event) -> None:
            for name, data in (event.new or {}).items():
                data = data.encode("utf-8") if isinstance(data, str) else data
                reason = self.session.store_record(data, name)
                if reason:
                    self.store.status = f"record refused: {reason}"

        drop.param.watch(uploaded, ["value"])
        return pn.Column(drop, shown)

    def _tapped(self, src, column: str = "si_value"):
        def cb(attr, old, new) -> None:
            if new and new[0] < len(src.data[column]):
                value = src.data[column][new[0]]
                src.selected.indices = []
                self.session.open_point(self.kind, value)

        return cb

    def _relabel_response(self, event) -> None:
        label, _ = sf.VARIABLE_AXIS[event.new]
        for f in self.figures:
            f.xaxis.axis_label = label

    def _campbell_range(self, fig) -> None:
        freqs = self.store.src.data["freq"]
        if freqs:
            fig.y_range.end = 1.15 * max(freqs)

    def _cascade_range(self, fig) -> None:
        f_max = self.store.meta.get("f_max_hz")
        if f_max:
            fig.y_range.end = f_max

    def _environment_table(self):
        """Per bearing (and the node) the numbers of the finished run, as an HTML table whose every cell is
        escaped (a station's name comes from a model file). (Bokeh's DataTable in a tab not yet shown fails to
        lay out: "resizeCanvas" of undefined, and the page with it.)"""
        import html

        def table(rows) -> str:
            if not rows:
                return ""
            head = "".join(f"<th>{html.escape(title)}</th>" for _, title, _ in ENVIRONMENT_TABLE)
            body = "".join(
                "<tr>"
                + "".join(f"<td>{html.escape(_cell(r.get(key), scale))}</td>" for key, _, scale in ENVIRONMENT_TABLE)
                + "</tr>"
                for r in rows
            )
            return f"<table class='rotor-table'><tr>{head}</tr>{body}</table>"

        return pn.pane.HTML(
            pn.bind(lambda summary: table(self.store.table_rows), self.store.param.summary),  # set with the rows
            sizing_mode="stretch_width",
            css_classes=["w-environment-table"],
        )

    def __panel__(self):
        return self.layout
