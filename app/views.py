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


class AdvancedInput:
    """One advanced parameter's entry box, in its display unit (FIELDS: um, mm, %, ...; the solver stays SI).

    A typed value goes through :meth:`DashboardSession.set_value`; if the model cannot run with it, the box
    goes back to the value in force and the reason shows in the panel's message (``session.input_error``)."""

    def __init__(self, session: DashboardSession, name: str) -> None:
        self.session, self.name = session, name
        f = FIELDS[name]
        par = session.rotor.param[name]
        self.scale = f.scale
        title = f.label if f.unit == "-" else f"{f.label} [{f.unit}]"
        kw = dict(label=title, description=f.help(session.rotor, name), css_classes=[f"w-{name}"])
        kw["sizing_mode"] = "stretch_width"
        if isinstance(par, param.Selector):
            self.widget = pn.widgets.Select(options=list(par.objects), value=getattr(session.rotor, name), **kw)
        elif getattr(par, "allow_None", False):
            kw["placeholder"] = "empty: derived"
            self.widget = pn.widgets.TextInput(value=self._text(getattr(session.rotor, name)), **kw)
        elif isinstance(par, param.Integer):
            self.widget = pn.widgets.IntInput(value=getattr(session.rotor, name), step=int(f.step or 1), **kw)
        else:
            self.widget = pn.widgets.FloatInput(value=self._shown(getattr(session.rotor, name)), step=f.step, **kw)
        self._restoring = False
        self.widget.param.watch(self._typed, ["value"])
        session.rotor.param.watch(self._changed, [name])

    def _shown(self, si):
        return None if si is None else si * self.scale

    def _text(self, si) -> str:
        return "" if si is None else f"{si * self.scale:.10g}"

    def _from_widget(self, v):
        """The SI value a widget value means, or a reason it means none."""
        par = self.session.rotor.param[self.name]
        if isinstance(self.widget, pn.widgets.TextInput):
            text = (v or "").strip()
            if text == "" or text.lower() == "none":
                return None
            try:
                v = float(text)
            except ValueError:
                raise ValueError(f"{self.name}: must be a number or empty, got {text!r}") from None
        if v is None:
            raise ValueError(f"{self.name}: a value is required")
        if isinstance(par, param.Selector):
            return v
        if isinstance(par, param.Integer):
            if float(v) != int(v):
                raise ValueError(f"{self.name}: takes whole numbers, got {v}")
            return int(v)
        return float(v) / self.scale

    def _typed(self, event) -> None:
        if self._restoring:
            return
        try:
            reason = self.session.set_value(self.name, self._from_widget(event.new))
        except ValueError as e:
            reason = self.session.input_error = str(e)
        if reason:
            self.restore()

    def restore(self) -> None:
        """Show the value in force again."""
        si = getattr(self.session.rotor, self.name)
        self._restoring = True
        try:
            if isinstance(self.widget, pn.widgets.TextInput):
                self.widget.value = self._text(si)
            elif isinstance(self.widget, (pn.widgets.Select, pn.widgets.IntInput)):
                self.widget.value = si
            else:
                self.widget.value = self._shown(si)
        finally:
            self._restoring = False

    def _changed(self, event) -> None:  # set elsewhere (a preset): follow it
        self.restore()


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
        self.inputs = {name: AdvancedInput(session, name) for name in ADVANCED}
        self.input_alert = pn.pane.Alert(
            session.param.input_error, alert_type="warning", visible=False, css_classes=["w-input-error"]
        )
        session.param.watch(lambda e: setattr(self.input_alert, "visible", bool(e.new)), ["input_error"])
        self.advanced = pn.Card(
            self.input_alert,
            *[
                pn.Card(
                    *[self.inputs[n].widget for n in ADVANCED if FIELDS[n].group == g],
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
