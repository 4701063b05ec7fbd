"""The study views: one :class:`StudyView` per study kind, on its :class:`~rotor_dashboard.studies.StudyStore`.
Each has its range inputs (in the view's units), Start / Stop, a status line and progress bar, the figures of
:mod:`rotor_core.report.study_figures` streaming from the store's sources, what it found in words, and its
exports (CSV, NPZ, offline HTML report). Tapping a frequency-response or bifurcation point opens that case in
the single-run view.
"""

from __future__ import annotations

import html

import panel as pn
import param

from rotor_core.report.compare import plots

from .comparison import pin_figures
from .displayed import placeholder
from .kinds import kind_view
from .session import DashboardSession
from .text import markdown_values, plain
from .views import ParamBox, copy_button, download_button

#: a field's input by its parameter's type (a kind's ``widgets`` comes first); any other is a number box
WIDGETS = {
    param.Boolean: pn.widgets.Checkbox.from_param,
    param.Selector: pn.widgets.Select.from_param,
    param.String: pn.widgets.TextInput.from_param,
}


def widget_for(par: param.Parameter):
    return next((w for kind, w in WIDGETS.items() if isinstance(par, kind)), None)


class StudyView(pn.viewable.Viewer):
    def __init__(self, session: DashboardSession, kind: str, **params) -> None:
        super().__init__(**params)
        self.session, self.kind = session, kind
        self.store = store = session.studies[kind]
        self.kind_view = view = kind_view(kind)
        inputs = []
        self.boxes = {}  # numeric inputs: they never show a value not in force (a refusal goes to the status)
        shown = {}  # field -> its input (shown only where the kind says it applies)
        for name, lab in view.fields.items():
            css = [f"w-{kind}-{name}"]
            par = store.param[name]
            widget = view.widgets.get(name) or widget_for(par)
            if widget is not None:
                inputs.append(widget(par, name=lab, css_classes=css))
            else:
                box = pn.widgets.IntInput if isinstance(par, param.Integer) else pn.widgets.FloatInput
                self.boxes[name] = ParamBox(
                    store, name, box(label=lab, css_classes=css), refused=lambda r: setattr(store, "status", r)
                )
                inputs.append(self.boxes[name].widget)
            shown[name] = inputs[-1]
        extra = view.extra_inputs(self)
        inputs += extra

        def applies(*events) -> None:  # only the inputs that apply (an environment's motion: its own)
            for name, widget in shown.items():
                widget.visible = view.applies(store, name)
            for widget in extra:
                widget.visible = view.applies(store, None)

        store.param.watch(applies, list(view.fields))
        applies()
        # rows that wrap: a row of fixed-width inputs wider than the window widened the whole page (2439 px at 1280)
        self.inputs = pn.FlexBox(*inputs, sizing_mode="stretch_width")
        start = pn.widgets.Button(label="Start", color="primary", css_classes=[f"w-{kind}-run"])
        stop = pn.widgets.Button(label="Stop", color="warning", css_classes=[f"w-{kind}-stop-button"])
        start.on_click(lambda e: session.start_study(kind))
        stop.on_click(lambda e: session.stop())
        progress = pn.indicators.Progress(
            value=store.param.progress, max=100, sizing_mode="stretch_width", css_classes=[f"w-{kind}-progress"]
        )
        status = pn.pane.Str(pn.bind(plain, store.param.status), css_classes=["rotor-status", f"w-{kind}-status"])
        summary = pn.pane.Markdown(
            pn.bind(markdown_values, store.param.summary),
            css_classes=[f"w-{kind}-summary"],
            sizing_mode="stretch_width",
        )
        snippet = pn.pane.HTML(  # HTML escaped once, not Markdown: a file's name could close a code fence
            pn.bind(
                lambda text: f"<p>Reproduce in Python:</p><pre>{html.escape(text)}</pre>" if text else "",
                store.param.snippet,
            ),
            css_classes=[f"w-{kind}-snippet"],
            sizing_mode="stretch_width",
        )
        command = pn.pane.HTML(  # the same rows from the shell (``rotor-core study KIND ... --json``)
            pn.bind(
                lambda text: f"<p>Reproduce from the shell:</p><pre>{html.escape(text)}</pre>" if text else "",
                store.param.command,
            ),
            css_classes=[f"w-{kind}-command"],
            sizing_mode="stretch_width",
        )
        copy = copy_button("Copy as command", f"w-{kind}-copy-command", store.param.command)
        copy.visible = store.param.command.rx.bool()
        pin = pn.widgets.Button(label="Pin as A", css_classes=[f"w-{kind}-pin"])
        pin.on_click(lambda e: store.pin())
        unpin = pn.widgets.Button(label="Clear A", css_classes=[f"w-{kind}-clear-pin"])
        unpin.on_click(lambda e: store.clear_pin())
        comparison = pn.pane.Markdown(  # composed of escaped values (comparison.differences_markdown)
            store.param.comparison_text,
            visible=store.param.comparison_text.rx.bool(),
            sizing_mode="stretch_width",
            css_classes=[f"w-{kind}-comparison"],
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
                    ("Comparison report (A and B, HTML)", "compare", f"rotor_{kind}_comparison.html"),
                )
            ),
            sizing_mode="stretch_width",
        )
        downloads.objects[-1].visible = pn.bind(lambda _: store.pinned is not None, store.param.pin_job)
        downloads.extend(
            download_button(label, css, write, name, fail) for label, css, write, name in view.downloads(store)
        )
        self.figures = view.figures(self)
        sources = [getattr(store, attr) for attr in view.sources()]
        plotted = [f for fig in self.figures for f in plots(fig)]
        store.param.watch(
            lambda e: pin_figures(plotted, store.pinned is not None, f"A: study {store.pinned_job}", sources),
            ["pin_job"],
        )
        self.layout = pn.Column(
            pn.pane.Markdown(f"#### {view.title}\n{view.help}", sizing_mode="stretch_width"),
            self.inputs,
            pn.Row(start, stop),
            pn.Row(status, progress, sizing_mode="stretch_width"),
            pn.Row(pin, unpin),
            comparison,
            *[placeholder(f, sizing_mode="stretch_width") for f in self.figures],  # once it has data
            *view.extra_panes(self),
            summary,
            snippet,
            command,
            copy,
            downloads,
            sizing_mode="stretch_width",
            css_classes=[f"w-view-{kind}"],
        )

    def tap(self, src, column: str = "si_value") -> None:
        """A point tapped in ``src`` opens that case (its ``column`` value) in the single-run view."""

        def cb(attr, old, new) -> None:
            if new and new[0] < len(src.data[column]):
                value = src.data[column][new[0]]
                src.selected.indices = []
                self.session.open_point(self.kind, value)

        src.selected.on_change("indices", cb)

    def __panel__(self):
        return self.layout
