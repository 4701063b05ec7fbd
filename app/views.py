"""The dashboard's views: one ``pn.viewable.Viewer`` each, on the session store, drawn with the report's figure
functions (:mod:`rotor_core.report.figures`). Labels, units and steps come from :data:`rotor_core.params.FIELDS`,
the declaration the CLI's flags use too.
"""

from __future__ import annotations

import asyncio

import numpy as np
import panel as pn
import param
from bokeh.models import Legend, LegendItem, Range1d

from rotor_core.model.resolve import MODEL_KNOBS, PAPER
from rotor_core.params import FIELDS, GROUPS
from rotor_core.report import figures

from . import downloads
from .comparison import pin_figures
from .displayed import placeholder, want
from .session import LIVE_PARAMS, DashboardSession
from .text import plain_markdown

SLIDER_FORMAT = {
    "base_amplitude_m": "0.[0]",  # um
    "unbalance_kgm": "0.[0]",  # g mm
    "loss_factor": "0.00",
    "speed_rpm": "0",
    "base_frequency_hz": "0.0",
}
ADVANCED = [name for name in FIELDS if name not in LIVE_PARAMS]


def label(name: str) -> str:
    f = FIELDS[name]
    if f.unit == "-":
        return f.label
    return f"{f.label} [{f.unit if name in SLIDER_FORMAT else _si_unit(name)}]"  # a slider shows its display unit


def _si_unit(name: str) -> str:
    """The unit of the value the widget holds: SI here (the solver's), whatever the display unit."""
    f = FIELDS[name]
    return f.unit if f.scale == 1.0 else {"um": "m", "mm": "m", "GPa": "Pa", "%": "-", "us": "s"}.get(f.unit, f.unit)


class ParamBox:
    """An entry box for ``obj.<name>`` that never shows a value not in force.

    A typed value goes through ``accept(value)``, which returns None when the value is set or the reason it was
    refused; refused (or not a value at all), the box goes back to the value in force and ``refused(reason)`` says
    why in the page. A change made elsewhere (a preset, a link, a file) is followed. Without ``accept`` the value is
    set with ``param`` and its bounds are the check."""

    def __init__(self, obj, name: str, widget, accept=None, refused=None) -> None:
        self.obj, self.name, self.widget = obj, name, widget
        self.accept = accept or self._set
        self.refused = refused or (lambda reason: None)
        self._restoring = False
        self.restore()
        widget.param.watch(self._typed, ["value"])
        obj.param.watch(lambda e: self.restore(), [name])

    def to_value(self, shown):
        """The parameter's value a widget value means (ValueError: it means none)."""
        if shown is None:
            raise ValueError(f"{self.name}: a value is required")
        return shown

    def to_shown(self, value):
        return value

    def _set(self, value) -> str | None:
        try:
            self.obj.param.update({self.name: value})
        except ValueError as e:
            label = self.widget.label or self.name
            return f"{label}: {value:g} refused ({e}); {self.to_shown(getattr(self.obj, self.name)):g} stays in force"
        return None

    def _typed(self, event) -> None:
        if self._restoring:
            return
        try:
            reason = self.accept(self.to_value(event.new))
        except ValueError as e:
            reason = str(e)
        if reason:
            self.refused(reason)
            self.restore()

    def restore(self) -> None:
        """Show the value in force."""
        self._restoring = True
        try:
            self.widget.value = self.to_shown(getattr(self.obj, self.name))
        finally:
            self._restoring = False


class AdvancedInput(ParamBox):
    """One advanced parameter's entry box, in its display unit (FIELDS: um, mm, %, ...; the solver stays SI).

    A typed value goes through :meth:`DashboardSession.set_value`; if the model cannot run with it, the box
    goes back to the value in force and the reason shows in the panel's message (``session.input_error``)."""

    def __init__(self, session: DashboardSession, name: str) -> None:
        self.session = session
        f = FIELDS[name]
        par = session.rotor.param[name]
        self.scale = f.scale
        title = f.label if f.unit == "-" else f"{f.label} [{f.unit}]"
        kw = dict(label=title, description=f.help(session.rotor, name), css_classes=[f"w-{name}"])
        kw["sizing_mode"] = "stretch_width"
        if isinstance(par, param.Selector):
            widget = pn.widgets.Select(options=list(par.objects), **kw)
        elif getattr(par, "allow_None", False):
            kw["placeholder"] = "empty: derived"
            widget = pn.widgets.TextInput(**kw)
        elif isinstance(par, param.Integer):
            widget = pn.widgets.IntInput(step=int(f.step or 1), **kw)
        else:
            widget = pn.widgets.FloatInput(step=f.step, **kw)

        def refused(reason: str) -> None:
            session.input_error = reason

        super().__init__(session.rotor, name, widget, lambda v: session.set_value(name, v), refused)

    def to_shown(self, si):
        if isinstance(self.widget, pn.widgets.TextInput):
            return "" if si is None else f"{si * self.scale:.10g}"
        if isinstance(self.widget, (pn.widgets.Select, pn.widgets.IntInput)):
            return si
        return None if si is None else si * self.scale

    def to_value(self, v):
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


class ScaledSlider:
    """A slider in a parameter's display unit (FIELDS: um for motion, g mm for unbalance) bound both ways to its
    SI value: a release sets the parameter (value / scale), a change made elsewhere (a link, a preset, a file)
    moves the slider; a value that maps back to the one in force is not set again (0.0002 m shows as 200 um,
    and 200 um is 0.0002 m, not 0.00020000000000000004)."""

    def __init__(self, obj, field: str, fmt, **kw) -> None:
        f = FIELDS[field]
        par = obj.param[field]
        lo, hi = par.softbounds or par.bounds
        self.obj, self.name, self.scale = obj, field, f.scale
        self._moving = False
        self.widget = pn.widgets.FloatSlider(
            start=lo * f.scale, end=hi * f.scale, step=f.step, value=self._shown(), format=fmt, **kw
        )
        self.widget.param.watch(self._released, ["value"])
        obj.param.watch(lambda e: self._follow(), [field])

    def _shown(self) -> float:
        return float(f"{getattr(self.obj, self.name) * self.scale:.12g}")

    def _released(self, event) -> None:
        if self._moving:
            return
        si = float(f"{event.new / self.scale:.12g}")
        if si != getattr(self.obj, self.name):
            setattr(self.obj, self.name, si)

    def _follow(self) -> None:
        self._moving = True
        try:
            self.widget.value = self._shown()
        finally:
            self._moving = False


class ParameterPanel(pn.viewable.Viewer):
    """Sliders and selectors for the live parameters; advanced parameters grouped by component."""

    def __init__(self, session: DashboardSession, **params) -> None:
        super().__init__(**params)
        self.session = session
        self.widgets = {}
        for name in LIVE_PARAMS:
            par = session.rotor.param[name]
            kw = dict(name=label(name), sizing_mode="stretch_width", css_classes=[f"w-{name}"])
            if name in SLIDER_FORMAT and FIELDS[name].scale != 1.0:  # shown in its display unit
                w = ScaledSlider(session.rotor, name, SLIDER_FORMAT[name], **kw).widget
            elif name in SLIDER_FORMAT:
                fmt = SLIDER_FORMAT[name]
                fmt = fmt() if callable(fmt) else fmt
                w = pn.widgets.FloatSlider.from_param(par, format=fmt, step=FIELDS[name].step, **kw)
            else:
                w = pn.widgets.Select.from_param(par, **kw)
            self.widgets[name] = w
        self.inputs = {name: AdvancedInput(session, name) for name in ADVANCED}
        self.input_alert = pn.pane.Alert(
            pn.bind(plain_markdown, session.param.input_error),
            alert_type="warning",
            visible=session.param.input_error.rx.bool(),
            css_classes=["w-input-error"],
        )
        self.advanced = pn.Card(
            self.input_alert,
            title="Advanced parameters (Run to apply)",
            collapsed=True,
            sizing_mode="stretch_width",
        )
        # the groups' boxes go into the page when the card is first opened: 147 of a page's 541 models, made
        # then, not for every page (each page's models are built on the server's loop and drawn by the browser)
        self.advanced.param.watch(self._open_advanced, ["collapsed"])

        session.param.watch(lambda e: self._machine_knobs(), ["machine"])
        self._machine_knobs()

    def _open_advanced(self, event) -> None:
        if event.new or len(self.advanced.objects) > 1:
            return
        self.advanced.extend(
            pn.Card(
                *[self.inputs[n].widget for n in ADVANCED if FIELDS[n].group == g],
                title=g.capitalize(),
                collapsed=True,
            )
            for g in GROUPS
            if any(FIELDS[n].group == g for n in ADVANCED)
        )

    def _machine_knobs(self) -> None:
        """The paper's knobs (ring, loss factor, the shaft, bearing, ring and support boxes) describe the paper's
        machine: with a model they are off and hidden (its file gives them; the page shows only the knobs the
        model in force has)."""
        off = self.session.machine != PAPER
        for name, w in self.widgets.items():
            if name in MODEL_KNOBS:
                w.param.update(disabled=off, visible=not off)
        for name, box in self.inputs.items():
            if name in MODEL_KNOBS:
                box.widget.param.update(disabled=off, visible=not off)

    def __panel__(self):
        return pn.Column(*self.widgets.values())


class OrbitView(pn.viewable.Viewer):
    """The chosen node's orbit after the start-up transient, relative to its housing, equal-aspect, with the
    Poincare section (one point per base period) beside it."""

    def __init__(self, session: DashboardSession, **params) -> None:
        super().__init__(**params)
        self.session = session
        self.figure = figures.orbit_plot(session.orbit, self._title(), 420, 400, equal_aspect=True)
        self.figure.scatter("x", "y", source=session.poincare, size=5, color=figures.COLORS[1], legend_label="Poincare")
        # at a bearing node: the radial clearance around the concentric position (empty elsewhere)
        self.figure.circle(
            "x",
            "y",
            radius="r",
            source=session.clearance,
            fill_alpha=0,
            line_color="#777",
            line_dash="dashed",
            legend_label="clearance",
        )
        self.figure.legend.location = "top_left"
        self.figure.legend.label_text_font_size = "8pt"
        # the section's axes set here, square about its points: with data ranges (and match_aspect) BokehJS lost
        # them at each change of tab (NaN, a console warning each time) though its points were unchanged
        self.poincare = figures.orbit_plot(
            figures.source(x=[], y=[]), "Poincare section", 300, 300, x_range=Range1d(-1, 1), y_range=Range1d(-1, 1)
        )
        figures.subtitle(self.poincare, "one point per base period")  # the title fits its 300 px
        self.poincare.renderers = []
        self.poincare.scatter("x", "y", source=session.poincare, size=6, color=figures.COLORS[1])
        session.poincare.on_change("data", lambda attr, old, new: self._square(new))
        self._row = pn.Row(placeholder(self.figure), placeholder(self.poincare))  # each once it has data
        session.param.watch(
            lambda e: setattr(self.figure.title, "text", self._title()), ["orbit_node", "job", "machine"]
        )
        session.param.watch(
            lambda e: pin_figures(
                [self.figure], session.pinned_run is not None, session.pinned_label(), [session.orbit]
            ),
            ["pin_job"],
        )

    def _title(self) -> str:
        from rotor_core.live import housing_text

        node = self.session.orbit_node
        try:
            housing = housing_text(self.session.node_index(), self.session.rotor)
        except (KeyError, StopIteration):  # a machine switch not yet through: its node choices come next
            return f"orbit at {node} (um)"
        against = f"relative to {housing}" if housing else "absolute (no supports)"
        return f"{node}, {against}"  # about static equilibrium [um]: the axes say the unit, the help the origin

    def _square(self, data: dict) -> None:
        """The section's ranges: one span for both axes, about the points' centre, 10 % beyond the farthest."""
        x, y = np.asarray(data.get("x", []), float), np.asarray(data.get("y", []), float)
        keep = np.isfinite(x) & np.isfinite(y)
        if not keep.any():
            return
        x, y = x[keep], y[keep]
        cx, cy = (x.max() + x.min()) / 2, (y.max() + y.min()) / 2
        half = 0.55 * max(np.ptp(x), np.ptp(y)) or 1.0  # one point: +-1 um about it
        for rng, c in ((self.poincare.x_range, cx), (self.poincare.y_range, cy)):  # the reset tool's too
            rng.update(start=c - half, end=c + half, reset_start=c - half, reset_end=c + half)

    def __panel__(self):
        return self._row


class WaveformView(pn.viewable.Viewer):
    def __init__(self, session: DashboardSession, **params) -> None:
        super().__init__(**params)
        self.figure = figures.waveform_plot(session.wave, "waveforms (scrolling)", sizing_mode="stretch_width")
        self._pane = placeholder(self.figure, sizing_mode="stretch_width")

    def __panel__(self):
        return self._pane


class SpectrumView(pn.viewable.Viewer):
    """Spectra over the whole steady record so far (resolution in the title), f_vc and f_base marked, the
    strongest explained peaks labelled with their relation; log or linear amplitude."""

    def __init__(self, session: DashboardSession, **params) -> None:
        super().__init__(**params)
        from bokeh.models import LabelSet

        self.session = session
        self.figures = {}
        self.marks = {}
        for scale in ("log", "linear"):
            fig = figures.spectrum_plot(
                session.spectrum, self._title(), log=scale == "log", sizing_mode="stretch_width", height=300
            )
            fig.add_layout(
                LabelSet(
                    x="f",
                    y="a",
                    text="text",
                    source=session.peak_labels,
                    text_font_size="8pt",
                    angle=0.6,
                    x_offset=3,
                    y_offset=3,
                    text_color="#333",
                )
            )
            pairs = figures.frequency_marks(fig, [(0, "f_vc"), (0, "f_base")], with_labels=True)
            self.marks[scale] = dict(zip(("f_vc_hz", "f_base_hz"), pairs))
            self.figures[scale] = fig
        for pairs in self.marks.values():
            for span, text in pairs.values():
                span.visible = text.visible = False
        self.scale = pn.widgets.RadioButtonGroup(
            options=["log", "linear"], value="log", css_classes=["w-spectrum-scale"], color="light"
        )
        for k, f in self.figures.items():
            want(f, k == "log")
        self.panes = {  # a column each, shown and hidden: not the Bokeh pane's own visible (dashboard's drawing)
            k: pn.Column(placeholder(f, sizing_mode="stretch_width"), visible=k == "log", sizing_mode="stretch_width")
            for k, f in self.figures.items()
        }
        self.scale.param.watch(self._scale, ["value"])
        session.param.watch(
            lambda e: pin_figures(
                list(self.figures.values()),
                session.pinned_run is not None,
                session.pinned_label(),
                [session.spectrum],
            ),
            ["pin_job"],
        )
        session.param.watch(self._marks, ["marks"])
        session.param.watch(self._retitle, ["table_rows"])

    def _title(self) -> str:
        res = self.session.spectrum_resolution_hz
        return "amplitude spectrum of the steady record (Hann)" + (f", resolution {res:.2g} Hz" if res else "")

    def _retitle(self, event) -> None:
        for fig in self.figures.values():
            fig.title.text = self._title()

    def _scale(self, event) -> None:
        for k, pane in self.panes.items():
            # the figure itself too: a Bokeh pane built hidden still drew its figure (both spectra were shown)
            pane.visible = k == event.new
            want(self.figures[k], k == event.new)

    def _marks(self, event) -> None:
        for pairs in self.marks.values():
            for key, (span, text) in pairs.items():
                f = event.new.get(key)
                span.visible = text.visible = bool(f)
                span.location = text.x = f or 0.0

    def __panel__(self):
        return pn.Column(self.scale, *self.panes.values(), sizing_mode="stretch_width")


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

        # shown once it holds an orbit (an empty figure says nothing), and drawn from then on (app.displayed)
        self.pane = pn.Column(placeholder(fig), visible=bool(session.overlays.data["xs"]))  # (as the spectra's)

        def relabel(attr, old, new) -> None:
            legend.items = [LegendItem(label=lab, renderers=[r], index=i) for i, lab in enumerate(new.get("label", []))]
            self.pane.visible = bool(new.get("xs"))

        session.overlays.on_change("data", relabel)
        self.figure = fig

    def __panel__(self):
        return self.pane


def parameter_widgets(session: DashboardSession) -> dict:
    """The live parameters' widgets (kept for tests and callers that want them alone)."""
    return ParameterPanel(session).widgets


# the browser fetches a published file: an <a download> clicked from script (the URL's #n makes each click new)
_FETCH_JS = """
if (cb_obj.value) {
  const a = document.createElement('a');
  a.href = cb_obj.value.split('#')[0];
  a.download = '';
  document.body.appendChild(a);
  a.click();
  a.remove();
}
"""


# the text of a hidden box to the clipboard: the Clipboard API where the page is a secure context (localhost,
# https), else a selected textarea and the copy command (a page served on a LAN address over http)
_COPY_JS = """
const text = src.value;
if (navigator.clipboard && window.isSecureContext) {
  navigator.clipboard.writeText(text);
} else {
  const a = document.createElement('textarea');
  a.value = text;
  document.body.appendChild(a);
  a.select();
  document.execCommand('copy');
  a.remove();
}
"""


def copy_button(label: str, css: str, text) -> pn.Column:
    """A button that copies ``text`` (a string, or a parameter or bound function giving one) to the
    clipboard in the browser, with no round trip to the server."""
    box = pn.widgets.TextInput(value=text, visible=False, css_classes=[f"{css}-text"])
    button = pn.widgets.Button(label=label, css_classes=[css], color="light")
    button.js_on_click(args=dict(src=box), code=_COPY_JS)
    return pn.Column(button, box, margin=0)


def download_button(label: str, css: str, write, filename: str, on_error) -> pn.Column:
    """A button that has its file written off the server's loop (``write(path)``, on a thread), publishes it
    (:mod:`rotor_dashboard.downloads`) and starts the browser's download of it; ``on_error(what, why)`` says in
    the page why a file could not be made."""
    button = pn.widgets.Button(label=label, css_classes=[css])
    link = pn.widgets.TextInput(value="", visible=False, css_classes=[f"{css}-link"])
    link.jscallback(value=_FETCH_JS)
    clicks = [0]

    async def click(event) -> None:
        if not downloads.served():
            on_error(filename, "this server was started without --plugins rotor_dashboard.downloads")
            return
        button.disabled, button.label = True, f"{label}: making..."
        try:
            url = await asyncio.to_thread(downloads.publish, filename, write)
        except LookupError as e:  # nothing to export yet
            on_error(filename, str(e))
            return
        except Exception as e:  # a full disk, a failed report: said in the page
            on_error(filename, f"{type(e).__name__}: {e}")
            return
        finally:
            button.disabled, button.label = False, label
        clicks[0] += 1
        link.value = f"{url}#{clicks[0]}"

    button.on_click(click)
    return pn.Column(button, link, margin=0)
