"""The frequency-response view: the harmonic-balance curve first (solid stable, dashed unstable, diamonds at its
jumps), then one steady time simulation per value; a point tapped opens that case in the single run."""

from __future__ import annotations

import panel as pn
import param

from rotor_core.report import study_figures as sf

from . import motion as mo
from .base import KindView, register

#: the range per swept quantity, in the unit the view shows: f_base [Hz] or A [mm]
RANGES = {"base_frequency_hz": (10.0, 300.0, 20), "base_amplitude_m": (0.1, 0.8, 8)}
#: the selector's names for the swept quantity
VARIABLE_NAMES = {"f_base (Fig. 11/13)": "base_frequency_hz", "A (Fig. 14)": "base_amplitude_m"}


@register
class ResponseView(mo.OnTop, KindView):
    kind = "response"
    view_name = "frequency response"
    title = "Frequency response (the paper's Figs. 11, 13, 14)"
    help = (
        "First the harmonic-balance curve (solid stable, dashed unstable, diamonds where it jumps: a fold), then "
        "one steady time simulation per value at the parameters on the left, plus a fixed-foundation reference for "
        "the amplitude ratio; cases without a steady state are marked with their growth. Tones or random motion "
        "may ride on the sine (in the harmonic balance each tone is a base frequency; under random motion it says it "
        "is not drawn). Tap a point to open it."
    )
    fields = {
        "variable": "Swept quantity",
        "start": "From [Hz, or mm for A]",
        "stop": "To [Hz, or mm for A]",
        "n": "Cases",
        "duration_s": "Steady window per case [s]",
        "max_discard_s": "Longest start-up discarded [s]",
        "harmonic_balance": "Harmonic-balance curve first",
        **mo.FIELDS,
    }
    defaults = dict(zip(("start", "stop", "n"), RANGES["base_frequency_hz"]))
    widgets = {"variable": lambda p, **kw: pn.widgets.Select.from_param(p, options=VARIABLE_NAMES, **kw), **mo.WIDGETS}

    def parameters(self) -> dict:
        return dict(
            variable=param.Selector(default="base_frequency_hz", objects=list(RANGES), doc="Swept quantity"),
            harmonic_balance=param.Boolean(True, doc="The harmonic-balance curve first"),
            **self.motion_parameters(),
        )

    def opens(self, store) -> str:
        return store.variable

    def sources(self) -> dict:
        f = "base_frequency_hz"
        return {
            "src": ("source", sf.response_columns([], f)),
            "bad_src": ("bad", sf.response_diverged_columns([], f)),
            "hb_src": ("harmonic_balance", sf.hb_columns([], f)),
            "jump_src": ("jumps", sf.jump_columns([], [], f)),
        }

    def empty(self, attr: str, store) -> dict:
        v = store.variable
        return {
            "src": lambda: sf.response_columns([], v),
            "bad_src": lambda: sf.response_diverged_columns([], v),
            "hb_src": lambda: sf.hb_columns([], v),
            "jump_src": lambda: sf.jump_columns([], [], v),
        }[attr]()

    def setup(self, store) -> None:
        """A sweep over A starts from its own range (mm), over f_base from its (Hz)."""

        def ranged(event) -> None:
            store.param.update(**dict(zip(("start", "stop", "n"), RANGES[event.new])))

        store.param.watch(ranged, ["variable"])

    def scale(self, store) -> float:
        return 1e-3 if store.variable == "base_amplitude_m" else 1.0

    def points(self, store, e) -> None:
        ordered = sorted(store.rows, key=lambda r: r["value"])  # cases may finish out of order elsewhere
        variable = store.meta.get("variable", "base_frequency_hz")
        store.src.data = sf.response_columns(ordered, variable)
        store.bad_src.data = sf.response_diverged_columns(ordered, variable)

    def curve(self, store, e) -> None:
        store.curve_rows += e.rows
        variable = store.meta.get("variable", "base_frequency_hz")
        store.hb_src.data = sf.hb_columns(store.curve_rows, variable)
        store.jump_src.data = sf.jump_columns(e.jumps, store.curve_rows, variable)

    def figures(self, view) -> list:
        s = view.store
        figs = list(
            sf.response_plots(
                s.src, s.bad_src, "base_frequency_hz", hb_src=s.hb_src, jump_src=s.jump_src, sizing_mode="stretch_width"
            )
        )

        def relabel(event) -> None:
            label, _ = sf.VARIABLE_AXIS[event.new]
            for f in figs:
                f.xaxis.axis_label = label

        s.param.watch(relabel, ["variable"])
        view.tap(s.src)
        view.tap(s.bad_src)
        return figs
