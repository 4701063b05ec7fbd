"""The environment view: one run of the machine in a described foundation motion (tones, random from a PSD
table, a shock or an uploaded record), the input's realised PSD beside its table, the response PSDs, and per
bearing the numbers of the finished run."""

from __future__ import annotations

import html

import panel as pn
import param

from rotor_core.report import environment_figures as ef

from ..displayed import want
from ..text import plain
from . import motion as mo
from .base import KindView, register

MOTION_KINDS = ("random", "tones", "shock", "record")
#: the table's columns: (row key, heading, scale to the unit shown)
TABLE = (
    ("where", "where", None),
    ("measured", "measured", None),
    ("rms_x_m", "RMS x [um]", 1e6),
    ("rms_y_m", "RMS y [um]", 1e6),
    ("peak_x_m", "peak x [um]", 1e6),
    ("peak_y_m", "peak y [um]", 1e6),
    ("clearance_open_fraction", "clearance open [%]", 100.0),
    ("peak_ball_load_n", "peak ball load [N]", 1.0),
)


def _cell(v, scale) -> str:
    if v is None:
        return ""
    return f"{v * scale:.4g}" if scale is not None and not isinstance(v, bool) else str(v)


def table_html(rows) -> str:
    """The rows as an HTML table whose every cell is escaped (a station's name comes from a model file)."""
    if not rows:
        return ""
    head = "".join(f"<th>{html.escape(title)}</th>" for _, title, _ in TABLE)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(_cell(r.get(key), scale))}</td>" for key, _, scale in TABLE) + "</tr>"
        for r in rows
    )
    return f"<table class='rotor-table'><tr>{head}</tr>{body}</table>"


@register
class EnvironmentView(KindView):
    kind = "environment"
    view_name = "environment"
    title = "Foundation environment: tones, random motion, a shock or a record"
    help = (
        "One run of the machine on the left (its base sine off: this motion replaces it) in the foundation motion "
        "described here, on every support. Random motion is synthesised from the PSD table (log-log between its "
        "points) with the seed; the tones are added on top (sine on random) or run alone; a shock is a half-sine or "
        "haversine pulse SHAPE:PEAK_G:MS; a record is an uploaded acceleration file (time_s, accel_y_g, ...). "
        "Shown: the input's realised PSD beside its table, the response PSDs, and per bearing the RMS, peaks, the "
        "fraction of time its clearance is open and its peak ball load (docs/base_motion.md)."
    )
    fields = {
        **mo.FIELDS,
        "motion_kind": "Motion",
        "duration_s": "Record [s]",
        "max_discard_s": "Lead-in from rest [s]",
    }
    # no range: one run in the motion the view describes; the record and the lead-in from rest
    defaults = {"start": 0.0, "stop": 0.0, "n": 1, "duration_s": 2.0, "max_discard_s": 0.5}
    widgets = mo.WIDGETS
    shared = mo.SHARED  # a link carries neither the PSD table nor an upload

    def parameters(self) -> dict:
        return dict(
            mo.parameters(MOTION_KINDS, "random"),
            record_path=param.String("", doc="The uploaded record's file on this server (set by the upload)"),
            record_name=param.String("", doc="The uploaded record's name, as shown"),
        )

    def applies(self, store, name: str | None) -> bool:
        if name is None:  # the record's upload box
            return store.motion_kind == "record"
        return mo.applies(store, name, MOTION_KINDS)

    def sources(self) -> dict:
        return {
            "input_src": ("input_psd", ef.input_columns(None)),
            "table_src": ("psd_table", ef.table_columns(None)),
            "response_src": ("response_psd", ef.response_columns(None)),
            "srs_src": ("srs", ef.srs_columns(None)),
        }

    def form(self, store) -> dict:
        """The motion the view describes (rotor_core.environment.motion_from_spec)."""
        return {"motion": mo.described(store)}

    def points(self, store, e) -> str:
        return f"study {store.job}: running, {store.progress}%"

    def done(self, store, e) -> None:
        store.input_src.data = ef.input_columns(store.meta)
        store.table_src.data = ef.table_columns(store.meta)
        store.response_src.data = ef.response_columns(store.meta)
        store.srs_src.data = ef.srs_columns(store.meta)
        store.table_rows = e.result["rows"]

    def what(self, result: dict) -> str:
        meta = result.get("meta") or {}
        if meta.get("diverged"):  # said in the status, not only under the (empty) plots
            return f"one run, DIVERGED at t = {meta['diverged_at_s']:.4g} s ({meta.get('divergence_reason')})"
        return "one run"

    def figures(self, view) -> list:
        s = view.store
        psds = ef.environment_plots(s.input_src, s.table_src, s.response_src, sizing_mode="stretch_width")
        srs = ef.srs_plot(s.srs_src, sizing_mode="stretch_width")

        def shown(event=None) -> None:  # a shock: its SRS, not empty PSD axes; any other motion: the PSDs
            shock = bool(s.srs_src.data["f"])
            want(srs, shock)
            for fig in psds:
                want(fig, not shock)

        s.param.watch(shown, ["summary"])
        shown()
        return [*psds, srs]

    def extra_inputs(self, view) -> list:
        """The record's upload box: the file is checked as it arrives (refusals in the view's status)."""
        drop = pn.widgets.FileDropper(
            name="Record (CSV or NPZ)", multiple=False, max_file_size="100KB", css_classes=["w-environment-record"]
        )
        shown = pn.pane.Str(pn.bind(plain, view.store.param.record_name), css_classes=["w-environment-record-name"])

        def uploaded(event) -> None:
            for name, data in (event.new or {}).items():
                data = data.encode("utf-8") if isinstance(data, str) else data
                view.session.store_record(data, name)  # checked off the loop; a refusal goes to the status

        drop.param.watch(uploaded, ["value"])
        return [pn.Column(drop, shown)]

    def extra_panes(self, view) -> list:
        """Per bearing (and the node) the finished run's numbers, as escaped HTML. (Bokeh's DataTable in a tab not
        yet shown fails to lay out: "resizeCanvas" of undefined, and the page with it.)"""
        store = view.store
        return [
            pn.pane.HTML(
                pn.bind(lambda summary: table_html(store.table_rows), store.param.summary),  # set with the rows
                sizing_mode="stretch_width",
                css_classes=["w-environment-table"],
            )
        ]
