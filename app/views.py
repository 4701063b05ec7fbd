"""The dashboard's views: widgets from rotor_core's param class, and Bokeh plots on the session's sources."""
from __future__ import annotations

import panel as pn
import param
from bokeh.models import HoverTool, Legend, Span
from bokeh.plotting import figure

from .session import LIVE_PARAMS, DashboardSession

ADVANCED = ["n_elements", "clearance_m", "contact_stiffness", "bearing_damping", "b_n", "n_balls",
            "ring_stiffness", "ring_reference_hz", "rigid_mount_stiffness", "support_mass_kg", "support_stiffness_x",
            "support_stiffness_y", "support_damping_x", "support_damping_y", "outer_ring_mass_kg",
            "inner_ring_mass_kg", "rayleigh_xi1", "rayleigh_xi2", "unbalance_node", "cage_angle0_deg",
            "gravity_m_s2", "steps_per_period", "dt_s", "newmark_beta", "newmark_gamma", "divergence_limit_m"]
SLIDER_FORMAT = {"base_amplitude_m": "0.0[000]e+0", "unbalance_kgm": "0.0[0]e+0", "loss_factor": "0.00",
                 "speed_rpm": "0", "base_frequency_hz": "0.0"}
LABELS = {"speed_rpm": "Shaft speed [rpm]", "loss_factor": "Ring loss factor eta [-]",
          "base_frequency_hz": "Base excitation frequency f_base [Hz]",
          "base_amplitude_m": "Base excitation amplitude A [m]", "base_direction": "Base excitation direction",
          "unbalance_kgm": "Unbalance U [kg m]", "ring_model": "Damping ring model"}
SLIDER_STEP = {"speed_rpm": 50.0, "base_frequency_hz": 1.0, "base_amplitude_m": 1e-5, "unbalance_kgm": 1e-6,
               "loss_factor": 0.01}


def advanced_widgets(rotor) -> dict:
    """Number entry boxes for the advanced parameters (sliders over ranges like 1e6..1e12 are unusable);
    parameters that may be None (meaning 'derived', e.g. b_n from geometry) take a literal."""
    out = {}
    for name in ADVANCED:
        par = rotor.param[name]
        if getattr(par, "allow_None", False):
            out[name] = {"type": pn.widgets.LiteralInput, "serializer": "json"}
        elif isinstance(par, param.Integer):
            out[name] = {"type": pn.widgets.IntInput}
        else:
            out[name] = {"type": pn.widgets.FloatInput}
    return out


def parameter_widgets(session: DashboardSession):
    """Sliders and selectors bound to the session's RotorParams: same bounds, units and docs as the solver."""
    p = session.rotor
    widgets = {}
    for name in LIVE_PARAMS:
        par = p.param[name]
        kw = dict(name=LABELS.get(name, name), sizing_mode="stretch_width")
        if name in SLIDER_FORMAT:
            w = pn.widgets.FloatSlider.from_param(par, format=SLIDER_FORMAT[name], step=SLIDER_STEP[name], **kw)
        else:
            w = pn.widgets.Select.from_param(par, **kw)
        w.css_classes = [f"w-{name}"]
        widgets[name] = w
    return widgets


def orbit_view(session: DashboardSession):
    fig = figure(title="orbit at the middle node (about the static equilibrium)", width=430, height=400,
                 x_axis_label="x [um]", y_axis_label="y [um]", match_aspect=False,
                 tools="pan,wheel_zoom,box_zoom,reset,save")
    fig.line("x", "y", source=session.orbit, line_width=1, color="#1f77b4")
    return fig


def waveform_view(session: DashboardSession):
    fig = figure(title="waveforms (scrolling)", width=560, height=250, x_axis_label="t [s]",
                 y_axis_label="displacement [um]", tools="pan,wheel_zoom,box_zoom,reset,save")
    fig.line("t", "x", source=session.wave, color="#1f77b4", legend_label="x")
    fig.line("t", "y", source=session.wave, color="#d62728", legend_label="y")
    fig.legend.location = "top_left"
    return fig


def spectrum_view(session: DashboardSession):
    fig = figure(title="amplitude spectrum of the last window (Hann)", width=560, height=260, y_axis_type="log",
                 x_axis_label="frequency [Hz]", y_axis_label="amplitude [m]",
                 tools="pan,wheel_zoom,box_zoom,reset,save")
    fig.line("f", "a_x", source=session.spectrum, color="#1f77b4", legend_label="x")
    fig.line("f", "a_y", source=session.spectrum, color="#d62728", legend_label="y")
    fig.add_tools(HoverTool(tooltips=[("f [Hz]", "@f{0.0}"), ("x [m]", "@a_x{0.00e0}"), ("y [m]", "@a_y{0.00e0}")]))
    vc = Span(location=0, dimension="height", line_dash="dashed", line_color="#555", name="f_vc_mark", visible=False)
    base = Span(location=0, dimension="height", line_dash="dotted", line_color="#2ca02c", name="f_base_mark",
                visible=False)
    fig.add_layout(vc)
    fig.add_layout(base)
    fig.legend.location = "top_right"

    def update_marks(*_):
        for span, key in ((vc, "f_vc_hz"), (base, "f_base_hz")):
            span.visible = bool(session.marks[key])
            span.location = session.marks[key] or 0.0
    session.param.watch(update_marks, ["status"])
    return fig


TABLE_COLUMNS = ["direction", "freq_hz", "amplitude_m", "relation", "order"]


def combination_table_view(session: DashboardSession):
    """Panel's Tabulator on the session's table rows (refreshed with each spectrum)."""
    import pandas as pd

    def frame(rows):
        return pd.DataFrame(rows, columns=TABLE_COLUMNS)
    table = pn.widgets.Tabulator(frame(session.table_rows), show_index=False, disabled=True, height=260,
                                 width=560, layout="fit_data_table", css_classes=["w-table"],
                                 titles={"direction": "dir", "freq_hz": "f [Hz]", "amplitude_m": "amplitude [m]"})
    session.param.watch(lambda e: setattr(table, "value", frame(e.new)), ["table_rows"])
    return table


def overlay_view(session: DashboardSession):
    fig = figure(title="orbits kept for comparison", width=430, height=400, x_axis_label="x [um]",
                 y_axis_label="y [um]", tools="pan,wheel_zoom,box_zoom,reset,save")
    r = fig.multi_line("xs", "ys", source=session.overlays, color="color", line_width=1.2)
    legend = Legend(items=[], location="top_left", label_text_font_size="8pt")
    fig.add_layout(legend)
    from bokeh.models import LegendItem

    def relabel(attr, old, new):
        legend.items = [LegendItem(label=lab, renderers=[r], index=i) for i, lab in enumerate(new.get("label", []))]
    session.overlays.on_change("data", relabel)
    return fig
