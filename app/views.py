"""The dashboard's views: one ``pn.viewable.Viewer`` each, on the session store, drawn with the report's figure
functions (:mod:`rotor_core.report.figures`). Labels, units and steps come from :data:`rotor_core.params.FIELDS`,
the declaration the CLI's flags use too.
"""

from __future__ import annotations

import panel as pn
import param
from bokeh.models import Legend, LegendItem

from rotor_core.params import FIELDS, GROUPS
from rotor_core.report import figures

from .session import LIVE_PARAMS, DashboardSession

SLIDER_FORMAT = {
    "base_amplitude_m": "0.0[000]e+0",
    "unbalance_kgm": "0.0[0]e+0",
    "loss_factor": "0.00",
    "speed_rpm": "0",
    "base_frequency_hz": "0.0",
}
ADVANCED = [name for name in FIELDS if name not in LIVE_PARAMS]


def label(name: str) -> str:
    f = FIELDS[name]
    return f.label if f.unit == "-" else f"{f.label} [{_si_unit(name)}]"


def _si_unit(name: str) -> str:
    """The unit of the value the widget holds: SI here (the solver's), whatever the display unit."""
    f = FIELDS[name]
    return f.unit if f.scale == 1.0 else {"um": "m", "mm": "m", "GPa": "Pa", "%": "-", "us": "s"}.get(f.unit, f.unit)


def advanced_widgets(rotor) -> dict:
    """Number entry boxes for the advanced parameters (sliders over ranges like 1e6..1e12 are unusable);
    parameters that may be None (meaning 'derived', e.g. b_n from geometry) take a literal."""
    out = {}
    for name in ADVANCED:
        par = rotor.param[name]
        kw = {"name": label(name), "description": FIELDS[name].help(rotor, name)}
        if getattr(par, "allow_None", False):
            out[name] = dict(kw, type=pn.widgets.LiteralInput, serializer="json")
        elif isinstance(par, param.Integer):
            out[name] = dict(kw, type=pn.widgets.IntInput)
        else:
            out[name] = dict(kw, type=pn.widgets.FloatInput)
    return out


class ParameterPanel(pn.viewable.Viewer):
    """Sliders and selectors for the live parameters; advanced parameters grouped by component."""

    def __init__(self, session: DashboardSession, **params) -> None:
        super().__init__(**params)
        self.session = session
        self.widgets = {}
        for name in LIVE_PARAMS:
            par = session.rotor.param[name]
            kw = dict(name=label(name), sizing_mode="stretch_width", css_classes=[f"w-{name}"])
            if name in SLIDER_FORMAT:
                w = pn.widgets.FloatSlider.from_param(par, format=SLIDER_FORMAT[name], step=FIELDS[name].step, **kw)
            else:
                w = pn.widgets.Select.from_param(par, **kw)
            self.widgets[name] = w
        spec = advanced_widgets(session.rotor)
        self.advanced = pn.Card(
            *[
                pn.Card(
                    pn.Param(
                        session.rotor,
                        parameters=[n for n in ADVANCED if FIELDS[n].group == g],
                        show_name=False,
                        widgets=spec,
                    ),
                    title=g.capitalize(),
                    collapsed=True,
                )
                for g in GROUPS
                if any(FIELDS[n].group == g for n in ADVANCED)
            ],
            title="Advanced parameters (Run to apply)",
            collapsed=True,
            sizing_mode="stretch_width",
        )

    def __panel__(self):
        return pn.Column(*self.widgets.values())


class OrbitView(pn.viewable.Viewer):
    def __init__(self, session: DashboardSession, **params) -> None:
        super().__init__(**params)
        self.figure = figures.orbit_plot(
            session.orbit, "orbit at the middle node (about the static equilibrium)", 430, 400
        )

    def __panel__(self):
        return pn.pane.Bokeh(self.figure)


class WaveformView(pn.viewable.Viewer):
    def __init__(self, session: DashboardSession, **params) -> None:
        super().__init__(**params)
        self.figure = figures.waveform_plot(session.wave, "waveforms (scrolling)")

    def __panel__(self):
        return pn.pane.Bokeh(self.figure)


class SpectrumView(pn.viewable.Viewer):
    """Spectra of the latest window with f_vc and f_base marked (moved when a run starts)."""

    def __init__(self, session: DashboardSession, **params) -> None:
        super().__init__(**params)
        self.session = session
        self.figure = figures.spectrum_plot(session.spectrum, "amplitude spectrum of the last window (Hann)")
        self.spans = dict(
            zip(("f_vc_hz", "f_base_hz"), figures.frequency_marks(self.figure, [(0, "f_vc"), (0, "f_base")]))
        )
        for span in self.spans.values():
            span.visible = False
        session.param.watch(self._marks, ["marks"])

    def _marks(self, event) -> None:
        for key, span in self.spans.items():
            span.visible = bool(event.new.get(key))
            span.location = event.new.get(key) or 0.0

    def __panel__(self):
        return pn.pane.Bokeh(self.figure)


class ToneTable(pn.viewable.Viewer):
    """Panel's Tabulator on the session's combination-table rows (refreshed with each spectrum)."""

    def __init__(self, session: DashboardSession, **params) -> None:
        super().__init__(**params)
        import pandas as pd

        cols = [f for f, _, _ in figures.TABLE_FIELDS]
        titles = {f: t for f, t, _ in figures.TABLE_FIELDS}
        self.table = pn.widgets.Tabulator(
            pd.DataFrame(session.table_rows, columns=cols),
            show_index=False,
            disabled=True,
            height=260,
            width=600,
            layout="fit_data_table",
            css_classes=["w-table"],
            titles=titles,
        )
        session.param.watch(lambda e: setattr(self.table, "value", pd.DataFrame(e.new, columns=cols)), ["table_rows"])

    def __panel__(self):
        return self.table


class OverlayView(pn.viewable.Viewer):
    """Orbits kept for comparison, with a legend that follows the overlay source."""

    def __init__(self, session: DashboardSession, **params) -> None:
        super().__init__(**params)
        fig = figures.orbit_plot(figures.source(x=[], y=[]), "orbits kept for comparison", 430, 400)
        r = fig.multi_line("xs", "ys", source=session.overlays, color="color", line_width=1.2)
        legend = Legend(items=[], location="top_left", label_text_font_size="8pt")
        fig.add_layout(legend)

        def relabel(attr, old, new) -> None:
            legend.items = [LegendItem(label=lab, renderers=[r], index=i) for i, lab in enumerate(new.get("label", []))]

        session.overlays.on_change("data", relabel)
        self.figure = fig

    def __panel__(self):
        return pn.pane.Bokeh(self.figure)


def parameter_widgets(session: DashboardSession) -> dict:
    """The live parameters' widgets (kept for tests and callers that want them alone)."""
    return ParameterPanel(session).widgets
