"""The bifurcation view: one steady run per f_base, its Poincare samples stacked against f_base; a point tapped
opens that run."""

from __future__ import annotations

from rotor_core.report import study_figures as sf

from . import motion as mo
from .base import KindView, register


@register
class BifurcationView(mo.OnTop, KindView):
    kind = "bifurcation"
    view_name = "bifurcation"
    title = "Bifurcation diagram"
    help = (
        "One steady run per f_base: its Poincare samples (once per base period) stacked against f_base, each run "
        "classified by the stated test; tones or random motion may ride on the sine (the section still samples "
        "its period). Tap a point to open that run."
    )
    fields = {
        "start": "From f_base [Hz]",
        "stop": "To f_base [Hz]",
        "n": "Runs",
        "duration_s": "Steady window per run [s]",
        "max_discard_s": "Longest start-up discarded [s]",
        **mo.FIELDS,
    }
    widgets = mo.WIDGETS
    defaults = {"start": 60.0, "stop": 140.0, "n": 17, "duration_s": 1.0, "max_discard_s": 4.0}

    def opens(self, store) -> str:
        return "base_frequency_hz"

    def sources(self) -> dict:
        return {"src": ("source", sf.bifurcation_columns([]))}

    def points(self, store, e) -> None:
        store.src.stream(sf.bifurcation_columns(e.rows))

    def done(self, store, e) -> None:
        store.src.data = sf.bifurcation_columns(e.result["rows"])  # in full and in order

    def figures(self, view) -> list:
        fig = sf.bifurcation_plot(view.store.src, sizing_mode="stretch_width")
        fig.add_tools("tap")
        view.tap(view.store.src, column="f")
        return [fig]
