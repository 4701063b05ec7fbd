"""The Campbell view: natural frequencies against speed about static equilibrium, coloured by whirl, with the
modes that lose damping when the clearance is closed; a mode tapped draws its shape along the shaft below."""

from __future__ import annotations

from rotor_core.report import study_figures as sf
from rotor_core.report.figures import mode_shape_columns, mode_shape_figure, mode_shape_titles

from .base import KindView, register


@register
class CampbellView(KindView):
    kind = "campbell"
    view_name = "Campbell"
    title = "Campbell diagram and stability"
    help = (
        "Natural frequencies against speed for the ring chosen on the left, about static equilibrium: each mode "
        "followed across speeds as a line coloured by its damping ratio, marked by its whirl (triangle forward, "
        "inverted backward); red crosses: modes with negative damping when the clearance is closed. The table "
        "lists the critical speeds. Tap a mode to draw its shape along the shaft (x and y now and a quarter "
        "period on, its strain energy by element)."
    )
    fields = {"start": "From [rpm]", "stop": "To [rpm]", "n": "Speeds"}
    defaults = {"start": 0.0, "stop": 20000.0, "n": 41}

    def sources(self) -> dict:
        return {
            "src": ("source", sf.campbell_columns([])),
            "seg_src": ("lines_by_mode", sf.campbell_segment_columns(sf.campbell_columns([]))),
            "extra_src": ("unstable", sf.campbell_unstable_columns([])),
            "lines_src": ("lines", sf.order_line_columns(0.0, 0.0, 1.0)),
            "cross_src": ("crossings", sf.crossing_columns([])),
            "shape_src": ("shape", mode_shape_columns(None)),
        }

    def started(self, store, e) -> None:
        spec = store.spec()
        store.lines_src.data = sf.order_line_columns(spec.start, spec.stop, e.meta["b_n"])

    def points(self, store, e) -> None:
        # the whole diagram again: a new speed can re-pair the modes of the last (tracked lines)
        self._draw(store, store.rows)
        store.extra_src.stream(sf.campbell_unstable_columns(e.rows))

    def _draw(self, store, rows) -> None:
        points = sf.campbell_columns(rows)
        store.src.data = points
        store.seg_src.data = sf.campbell_segment_columns(points)

    def done(self, store, e) -> None:
        store.cross_src.data = sf.crossing_columns(store.meta["crossings"])
        rows = e.result["rows"]
        self._draw(store, rows)
        store.extra_src.data = sf.campbell_unstable_columns(rows)
        if not store.shape_src.data.get("z") and store.src.data["row"]:
            # none tapped: the first point's shape (a figure with nothing to draw is not displayed, app.displayed)
            store.src.selected.indices = [0]

    def figures(self, view) -> list:
        s = view.store
        fig = sf.campbell_live_plot(
            s.src, s.extra_src, s.lines_src, s.cross_src, seg_src=s.seg_src, sizing_mode="stretch_width"
        )

        def frequency_range(event) -> None:
            freqs = s.src.data["freq"]
            if freqs:
                fig.y_range.end = 1.15 * max(freqs)

        s.param.watch(frequency_range, ["points"])
        shape = mode_shape_figure(s.shape_src, mode_shape_titles(None), sizing_mode="stretch_width")

        def titled(shown: dict | None) -> None:
            shape.title.text, shape.above[0].text = mode_shape_titles(shown)

        def tapped(attr, old, new) -> None:
            data = s.src.data
            if not new or new[0] >= len(data["row"]):
                return
            row, mode = data["row"][new[0]], data["mode"][new[0]]
            shapes = s.rows[row].get("shapes") if row < len(s.rows) else None
            if not shapes or mode >= len(shapes):
                return
            s.shape_src.data = mode_shape_columns(shapes[mode], s.meta["node_z_m"])
            titled(shapes[mode])

        def emptied(attr, old, new) -> None:
            if not new.get("z"):  # a new study started: its rows are not the tapped one's
                titled(None)

        s.src.selected.on_change("indices", tapped)
        s.shape_src.on_change("data", emptied)
        return [fig, shape]

    def extra_panes(self, view) -> list:
        """The critical speeds as an escaped HTML table (a Bokeh DataTable in a tab not yet shown fails to lay
        out: the environment view's note)."""
        import panel as pn

        store = view.store
        return [
            pn.pane.HTML(
                pn.bind(lambda summary: crossings_html(store.meta.get("crossings") or []), store.param.summary),
                sizing_mode="stretch_width",
                css_classes=["w-campbell-criticals"],
            )
        ]


def crossings_html(crossings: list) -> str:
    """The critical speeds (the tracked mode lines' crossings with 1X and VC) as an HTML table."""
    import html

    if not crossings:
        return ""
    heads = ("line", "speed [rpm]", "frequency [Hz]", "mode (tracked)", "whirl there", "damping ratio")
    body = "".join(
        "<tr>"
        + "".join(
            f"<td>{html.escape(v)}</td>"
            for v in (
                c["line"],
                f"{c['speed_rpm']:.0f}",
                f"{c['freq_hz']:.1f}",
                str(c.get("line_whirl") or ""),
                str(c.get("whirl") or ""),
                f"{c.get('damping_ratio', float('nan')):.4f}",
            )
        )
        + "</tr>"
        for c in crossings
    )
    head = "".join(f"<th>{h}</th>" for h in heads)
    title = "Crossings with 1X and VC (on a forward or planar mode, 1X is an unbalance critical speed)"
    return f"<p><b>{title}</b></p><table class='rotor-table'><tr>{head}</tr>{body}</table>"
