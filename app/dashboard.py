"""What ``panel serve app/dashboard.py`` runs: one session's dashboard.

Each browser session gets its own parameters (rotor_core's RotorParams, so the sliders carry the solver's bounds
and units), its own worker process (simulations never run in the server's event loop), whose results are pushed into the
plots as they come (the worker handle's watcher thread). Closing the tab ends the worker.
"""

from __future__ import annotations

import os

import panel as pn
import panel.io.resources as pn_resources
from panel.io.state import set_curdoc

# The dashboard's modules are the installed package `rotor_dashboard` (app/ installed under a real name, see
# pyproject.toml): never imported through sys.path, so the spawned worker finds them however this is served.
from rotor_dashboard.bearing_panel import BearingPanel
from rotor_dashboard.heap import freeze_startup_heap
from rotor_dashboard.links import link_location
from rotor_dashboard.machines import MAX_MODEL_BYTES
from rotor_dashboard.results import strip_html
from rotor_dashboard.session import MAX_UPLOAD_BYTES, DashboardSession
from rotor_dashboard.studies import VIEWS
from rotor_dashboard.study_views import StudyView
from rotor_dashboard.text import markdown_values, plain, plain_markdown
from rotor_dashboard.views import (
    OrbitView,
    OverlayView,
    ParamBox,
    ParameterPanel,
    SpectrumView,
    ToneTable,
    WaveformView,
    copy_button,
    download_button,
)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

with open(os.path.join(ROOT, "assets", "dashboard.css")) as _fh:
    CSS = _fh.read()
pn.extension(
    "tabulator", "filedropper", raw_css=[CSS], throttled=True
)  # sliders report on release: one run per gesture

# Served by `panel serve`, this page loads every Panel asset from the server's own /static. Panel picks where a
# component's stylesheets come from through a process-global resource mode that its own rendering switches for a
# moment (panel.io.resources.set_resource_mode); a component re-rendered in that moment got cdn.holoviz.org URLs
# (seen in CI on a machine without internet: Tabulator, font-awesome, theme and alert stylesheets, 16 failed
# requests). The dashboard never uses a CDN, so the choice is pinned to the server here. Panel has no setting for
# this; it is the app's one patch of a library function (README, "Decisions"), and the browser suite fails on any
# request that leaves the server (browser_helpers.LOCAL_PREFIXES).
pn_resources.use_cdn = lambda: False


RING_CHOICES = {"Recommended: hysteretic ring (causal, passive)": "passive", "Paper's ring (skew, eq. 10)": "paper"}


def build(session: DashboardSession) -> pn.viewable.Viewable:
    panel = ParameterPanel(session)
    run = pn.widgets.Button(label="Run", color="primary", css_classes=["w-run"])
    stop = pn.widgets.Button(label="Stop", color="warning", css_classes=["w-stop"])
    run.on_click(lambda e: session.run_now())
    stop.on_click(lambda e: session.stop())
    keep = pn.widgets.Button(label="Keep orbit", css_classes=["w-keep"])
    keep.on_click(lambda e: session.keep_orbit())
    fig10 = pn.widgets.Button(label="Run Fig. 10 set (f_vc/3, f_vc/2, 2 f_vc, 3 f_vc)", css_classes=["w-fig10"])
    fig10.on_click(lambda e: session.run_comparison_set())
    clear = pn.widgets.Button(label="Clear kept orbits")
    clear.on_click(lambda e: session.clear_overlays())
    # the model in one click: the recommended ring or the paper's (a preset switch keeps the operating point)
    ring = pn.widgets.RadioButtonGroup(
        options=list(RING_CHOICES),
        value=next((k for k, v in RING_CHOICES.items() if v == session.preset), list(RING_CHOICES)[0]),
        orientation="vertical",
        color="default",
        css_classes=["w-ring-choice"],
        sizing_mode="stretch_width",
    )
    ring.param.watch(lambda e: setattr(session, "preset", RING_CHOICES[e.new]), ["value"])
    # the machine: the paper's (the ring choice and the knobs below) or a built-in model (its file's rings)
    machine = pn.widgets.Select.from_param(
        session.param.machine, name="Machine", css_classes=["w-machine"], sizing_mode="stretch_width"
    )
    # a reference: follows the machine; the paper's ring choice, presets and Fig. 10 set are shown for it only
    paper_only = pn.bind(lambda m: m == "paper", session.param.machine)
    ring.disabled = pn.bind(lambda m: m != "paper", session.param.machine)
    ring.visible = fig10.visible = paper_only
    session.param.watch(
        lambda e: setattr(ring, "value", next((k for k, v in RING_CHOICES.items() if v == e.new), ring.value)),
        ["preset"],
    )
    run_seconds = ParamBox(
        session,
        "run_seconds",
        pn.widgets.FloatInput(label="Run seconds", step=0.5, css_classes=["w-run-seconds"]),
        refused=lambda reason: setattr(session, "status", reason),
    )
    controls = pn.Column(
        pn.widgets.Select.from_param(session.param.preset, visible=paper_only),
        pn.widgets.Select.from_param(session.param.orbit_node, css_classes=["w-orbit-node"]),
        run_seconds.widget,
        pn.widgets.Checkbox.from_param(session.param.auto_run),
    )
    progress = pn.indicators.Progress(
        value=session.param.progress, max=100, sizing_mode="stretch_width", css_classes=["w-progress"]
    )
    status = pn.pane.Str(pn.bind(plain, session.param.status), css_classes=["rotor-status", "w-status"])
    strip = pn.pane.HTML(  # every value escaped (rotor_dashboard.results.strip_html)
        pn.bind(strip_html, session.param.results_strip), sizing_mode="stretch_width", css_classes=["w-strip"]
    )
    measures = pn.pane.Markdown(
        pn.bind(plain_markdown, session.param.measures_text),
        visible=session.param.measures_text.rx.bool(),
        sizing_mode="stretch_width",
        css_classes=["w-measures"],
    )
    pin = pn.widgets.Button(label="Pin as A", css_classes=["w-pin-run"])
    pin.on_click(lambda e: session.pin_run())
    unpin = pn.widgets.Button(label="Clear A", css_classes=["w-clear-pin"])
    unpin.on_click(lambda e: session.clear_run_pin())
    comparison = pn.pane.Markdown(  # composed of escaped values (comparison.differences_markdown)
        session.param.comparison_text,
        visible=session.param.comparison_text.rx.bool(),
        sizing_mode="stretch_width",
        css_classes=["w-comparison"],
    )
    warning = pn.pane.Alert(
        pn.bind(plain_markdown, session.param.alert_text),
        alert_type="danger",
        visible=session.param.alert_text.rx.bool(),
        css_classes=["w-warning"],
    )
    modes = pn.pane.Markdown(
        pn.bind(markdown_values, session.param.modes_text), sizing_mode="stretch_width", css_classes=["w-modes"]
    )
    share = pn.pane.Markdown(
        pn.bind(
            lambda *_: _share_text(session),
            session.param.share_query,
            session.param.machine,
            session.param.orbit_node,
            session.param.job,  # a run started: every knob in force, the advanced ones too
        ),
        css_classes=["w-share"],
    )
    copy = copy_button(
        "Copy the run as a command",
        "w-copy-command",
        pn.bind(
            lambda *_: _command_text(session),
            session.param.share_query,
            session.param.machine,
            session.param.orbit_node,
            session.param.job,
            session.param.run_seconds,
        ),
    )
    fail = session.export_failed
    downloads = pn.FlexBox(
        download_button("Data (CSV)", "w-csv", lambda path: session.export("csv", path), "rotor_run.csv", fail),
        download_button("Data (NPZ)", "w-npz", lambda path: session.export("npz", path), "rotor_run.npz", fail),
        download_button("Parameters (JSON)", "w-params-json", session.export_params, "rotor_parameters.json", fail),
        download_button(
            "Report (HTML, offline)", "w-report", lambda path: session.export("report", path), "rotor_report.html", fail
        ),
        sizing_mode="stretch_width",
    )
    compare_report = download_button(
        "Comparison report (A and B, HTML)",
        "w-compare-report",
        lambda path: session.export("compare", path),
        "rotor_comparison.html",
        fail,
    )
    compare_report.visible = pn.bind(lambda _: session.pinned_run is not None, session.param.pin_job)
    downloads.append(compare_report)
    # FileDropper checks the size in the browser (a file above it is never sent: a 20 MB file through FileInput
    # dropped the page's websocket without a word) and uploads in chunks
    upload = pn.widgets.FileDropper(
        max_file_size=f"{MAX_UPLOAD_BYTES // 1000}KB",
        accepted_filetypes=[".json", "application/json"],
        css_classes=["w-params-upload"],
        sizing_mode="stretch_width",
    )
    upload.param.watch(lambda e: _load_upload(session, e.new), ["value"])
    model_upload = pn.widgets.FileDropper(
        max_file_size=f"{MAX_MODEL_BYTES // 1000}KB",  # any type: browsers give TOML no MIME type of its own
        css_classes=["w-model-upload"],
        sizing_mode="stretch_width",
    )
    model_upload.param.watch(lambda e: _load_model_upload(session, e.new), ["value"])
    model_download = download_button(
        "Model file (TOML)", "w-model-file", lambda path: _copy_model_file(session, path), "rotor_model.toml", fail
    )
    model_download.visible = pn.bind(lambda m: m != "paper", session.param.machine)
    # grouped as Machine, Operating point and Run, Run and Stop at the top, the upload boxes in cards opened by a
    # click (issue 38 item 7)
    model_card = pn.Card(
        pn.pane.Markdown(
            f"A model file or a ROSS `Rotor.save()` file (TOML, at most {MAX_MODEL_BYTES // 1000} kB; "
            "`docs/models.md`):"
        ),
        model_upload,
        title="Open a model file",
        collapsed=True,
        sizing_mode="stretch_width",
        css_classes=["w-model-card"],
    )
    params_card = pn.Card(
        pn.pane.Markdown(f"A JSON file saved from here (at most {MAX_UPLOAD_BYTES // 1000} kB):"),
        upload,
        title="Load parameters",
        collapsed=True,
        sizing_mode="stretch_width",
        css_classes=["w-params-card"],
    )
    sidebar = pn.Column(
        pn.Row(run, stop),
        pn.pane.Markdown("### Machine"),
        machine,
        model_card,
        model_download,
        BearingPanel(session),
        ring,
        pn.pane.Markdown("### Operating point"),
        panel,
        pn.pane.Markdown("### Run"),
        controls,
        share,
        copy,
        params_card,
        panel.advanced,
        width=340,
    )
    # shown and hidden by a column around the pane: a Bokeh pane's own ``visible`` set makes Panel copy its
    # figure's stylesheets, which the template's design has made objects, and refuse them (a TypeError)
    drawing_pane = pn.pane.Bokeh(_drawing(session.machine))
    drawing = pn.Column(drawing_pane, visible=session.machine != "paper", css_classes=["w-drawing"])

    def redraw(event) -> None:
        drawing_pane.object = _drawing(event.new)
        drawing.visible = event.new != "paper"

    session.param.watch(redraw, ["machine"])
    single = pn.Column(
        pn.Row(status, progress, sizing_mode="stretch_width"),
        strip,
        measures,
        pn.Row(pin, unpin),
        comparison,
        warning,
        drawing,
        modes,
        OrbitView(session),
        WaveformView(session),  # its own row: beside the orbits it had 185 px of a 1280 px window
        SpectrumView(session),
        # stacked, not side by side: the table (600 px) beside the kept orbits (430 px) is wider than the view at
        # a 1280 px window, and a Tabulator inside a wrapping FlexBox never finished rendering (no onload, no run)
        pn.pane.Markdown("**Combination-resonance table** (|m f_base + n f_vc + k f_rot|)"),
        ToneTable(session),
        pn.Row(keep, fig10, clear),
        OverlayView(session),
        downloads,
        sizing_mode="stretch_width",
        css_classes=["w-view-run"],
    )
    # a study view is built when its tab is first opened (the page opens on one view; the five study views were
    # two thirds of a page's build, 1.0 s of the server's loop per page, and eight pages opening at once held
    # /liveness for 8 s); its state lives in the session's StudyStore, so nothing is lost by building it late
    names = list(VIEWS)
    slots = {name: pn.Column(sizing_mode="stretch_width") for name, kind in VIEWS.items() if kind}

    def fill(name: str) -> None:
        if name in slots and not slots[name].objects:
            slots[name].objects = [StudyView(session, VIEWS[name])]

    fill(session.view)
    tabs = pn.Tabs(
        *[(name, slots.get(name, single)) for name in names],
        dynamic=False,  # (True re-made the single-run view on every return to it, with stylesheets from a CDN)
        sizing_mode="stretch_width",
        css_classes=["w-views"],
    )
    tabs.active = names.index(session.view)

    def shown(event) -> None:
        fill(names[event.new])
        session.view = names[event.new]

    tabs.param.watch(shown, ["active"])

    def show_view(event) -> None:  # from any caller (a tapped point's Bokeh callback has no Panel document set):
        with set_curdoc(session._doc):  # a view shown late takes its stylesheets from this server, not a CDN
            tabs.active = names.index(event.new)

    session.param.watch(show_view, ["view"])
    notice = pn.pane.Alert(
        pn.bind(plain_markdown, session.param.link_notice),
        alert_type="warning",
        visible=session.param.link_notice.rx.bool(),
        css_classes=["w-link-notice"],
        sizing_mode="stretch_width",
    )
    main = pn.Column(
        notice,
        tabs,
        sizing_mode="stretch_width",
    )
    return pn.Row(sidebar, main, sizing_mode="stretch_width")


#: the page's header
TITLE = "Rotor on ball bearings and damping rings under base excitation"


def page(layout: pn.Row) -> pn.template.BootstrapTemplate:
    """``build``'s sidebar and views in Panel's Bootstrap template: a header with the title and a busy indicator, the
    sidebar collapsible from it. (Bootstrap rather than the Fast templates: served by `panel serve` it asked for
    nothing beyond this server, measured in headless Chromium, and it adds no design system of its own.)"""
    sidebar, main = layout
    return pn.template.BootstrapTemplate(
        title=TITLE, sidebar=[sidebar], main=[main], sidebar_width=370, header_background="#1f4e79"
    )


def _drawing(machine: str):
    """The machine's drawing (shaft sections to scale, disks, couplings, bearings), None for the paper's."""
    if machine == "paper":
        return None
    from rotor_core.model.resolve import resolve_model
    from rotor_core.report.figures import rotor_drawing

    return rotor_drawing(resolve_model(machine), width=900, height=230)


def _load_model_upload(session: DashboardSession, files: dict) -> None:
    """The dropped model file ({name: bytes or text}, one at most) as the session's machine."""
    for name, data in files.items():
        session.load_model_file(data.encode() if isinstance(data, str) else data, name)


def _copy_model_file(session: DashboardSession, path: str) -> None:
    """The machine's model file, as the download (an edit's file extends the file it edits, by its name)."""
    import shutil

    source = session.machine_file()
    if source is None:
        raise LookupError("the paper's machine is described by its parameters: download those (JSON)")
    shutil.copyfile(source, path)


def _load_upload(session: DashboardSession, files: dict) -> None:
    """The dropped file ({name: bytes or text}, one at most) into the session's parameters."""
    for data in files.values():
        session.load_params(data.encode() if isinstance(data, str) else data)


def _command_text(session: DashboardSession) -> str:
    """The single run as its ``rotor-core simulate`` line ("" while a machine switch is not yet through)."""
    try:
        return session.command_line()
    except (KeyError, ValueError):
        return ""


def _share_text(session: DashboardSession) -> str:
    query = session.share_query
    try:  # the single run from the command line (its words are shell-quoted: no markup in them)
        line = f"\n\nThe single run from the command line: `{session.command_line()}`"
    except (KeyError, ValueError):  # a machine switch not yet through (its node choices come next)
        line = ""
    if session.machine_shareable():
        return f"[Link to this view]({query}) (the operating point, model and run length; copy it to share){line}"
    machine = plain_markdown(session.machine_name())
    return (
        f"[Link to this operating point]({query}): it cannot carry {machine}, an uploaded or edited model kept "
        "on this server only (it opens the paper's machine); send its model file (the Model file download) with it"
        + line
    )


def browser_attached(doc) -> callable:
    """() -> bool: a browser's websocket is open on this document's session (Bokeh keeps a session, and its
    callbacks, for --unused-session-lifetime after the tab closes; the worker should not wait that long)."""
    context = doc.session_context

    def attached() -> bool:
        server_session = getattr(context, "session", None)  # BokehSessionContext.session
        return server_session is None or server_session.connection_count > 0

    return attached


def pin_local_assets(doc) -> None:
    """Panel resolves a component's stylesheet against the document's template variable ``dist_url`` (Bokeh's
    ``Document.template_variables``) and falls back to its CDN when that is not set yet. The page request sets it,
    but under load a model update can come first (seen: one session in 55 in the browser suite asked
    cdn.holoviz.org for every stylesheet). Set here, at session creation, to the value the page request gives
    for `panel serve`: the server's own /static."""
    local = f"{pn.state.rel_path}/{pn_resources.LOCAL_DIST}" if pn.state.rel_path else pn_resources.LOCAL_DIST
    doc.template_variables.setdefault("dist_url", local)


def serve_session():
    pin_local_assets(pn.state.curdoc)
    # the worker starts when a browser connects (onload), not on the page request: a bare GET starts no process
    session = DashboardSession(start_worker=False, connected=browser_attached(pn.state.curdoc))
    session.attach_document(pn.state.curdoc)  # calls from Panel's thread pool (--num-threads) go to the loop
    session.auto_run = False  # a shared link's values are applied at once, then the first run starts
    session.apply_query(dict(pn.state.session_args or {}))
    session.auto_run = True
    session.status = f"starting the first run: {session.machine_name()} at the operating point shown"
    # never empty: the first run starts as soon as a browser connects (a bare GET starts nothing)
    pn.state.onload(session.start_first)
    layout = build(session)
    location = link_location(getattr(pn.state.curdoc.session_context, "request", None))
    if location is not None:  # the address bar follows the view (a reload keeps it)
        session.show_in_address_bar(location)
        pn.state.onload(session.show_location)  # the browser reports its own URL on load: put the checked one back
    # the worker's messages are pushed (WorkerHandle.watch); this is for the watches: closed page, memory, stall
    pn.state.add_periodic_callback(session.poll, period=500)
    pn.state.on_session_destroyed(lambda ctx: session.close())
    return layout, location


if pn.state.served:
    freeze_startup_heap()  # before the first session's objects exist: full collections then skip the imports
    layout, location = serve_session()
    page(layout).servable(title="rotor_core dashboard", location=location if location is not None else True)
