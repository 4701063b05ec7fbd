"""The Campbell view: natural frequencies against speed about static equilibrium, coloured by whirl, with the
modes that lose damping when the clearance is closed."""

from __future__ import annotations

from rotor_core.report import study_figures as sf

from .base import KindView, register


@register
class CampbellView(KindView):
    kind = "campbell"
    view_name = "Campbell"
    title = "Campbell diagram and stability"
    help = (
        "Natural frequencies against speed for the ring chosen on the left, about static equilibrium (colour: "
        "whirl); red crosses: modes with negative damping when the clearance is closed."
    )
    fields = {"start": "From [rpm]", "stop": "To [rpm]", "n": "Speeds"}
    defaults = {"start": 0.0, "stop": 20000.0, "n": 41}

    def sources(self) -> dict:
        return {
            "src": ("source", sf.campbell_columns([])),
            "extra_src": ("unstable", sf.campbell_unstable_columns([])),
            "lines_src": ("lines", sf.order_line_columns(0.0, 0.0, 1.0)),
            "cross_src": ("crossings", sf.crossing_columns([])),
        }

    def started(self, store, e) -> None:
        spec = store.spec()
        store.lines_src.data = sf.order_line_columns(spec.start, spec.stop, e.meta["b_n"])

    def points(self, store, e) -> None:
        store.src.stream(sf.campbell_columns(e.rows))
        store.extra_src.stream(sf.campbell_unstable_columns(e.rows))

    def done(self, store, e) -> None:
        store.cross_src.data = sf.crossing_columns(store.meta["crossings"])
        rows = e.result["rows"]
        store.src.data = sf.campbell_columns(rows)
        store.extra_src.data = sf.campbell_unstable_columns(rows)

    def figures(self, view) -> list:
        s = view.store
        fig = sf.campbell_live_plot(s.src, s.extra_src, s.lines_src, s.cross_src, sizing_mode="stretch_width")

        def frequency_range(event) -> None:
            freqs = s.src.data["freq"]
            if freqs:
                fig.y_range.end = 1.15 * max(freqs)

        s.param.watch(frequency_range, ["points"])
        return [fig]
